"""The standard figure of one run (:meth:`SimulationResult.plot`, ``auvsmc plot``): stacked,
named panels of the outputs with their references, the errors, the rudders, the sliding
variables and the controller state, with the disturbance windows shaded.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> fig = simulate(paper_scenario(duration=1), controller("asmc"), seed=0).plot()
>>> [ax.get_label() for ax in fig.axes]
['outputs', 'errors', 'rudders', 'sliding', 'state']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from auvsmc.errors import InputError
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.plots.layout import mark_failure, new_figure, run_label, time_span
from auvsmc.plots.rudders import rudders_panel
from auvsmc.plots.style import AXIS_LABELS, LW_CHATTER, LW_OUTPUT, finish_axes
from auvsmc.sim.result import SimulationResult

__all__ = ["PANELS", "disturbance_windows", "panels_of", "run_figure", "state_signals"]


def panels_of(spec: ModelSpec) -> dict[str, tuple[tuple[str, ...], str]]:
    """The panels of :func:`run_figure` for a family, in order: panel name -> (signals,
    y label), named by its spec."""

    def units(names: Sequence[str]) -> str:
        return ", ".join(spec.label(n) for n in names)

    return {
        "outputs": (
            tuple(n for o in spec.outputs for n in (o, spec.desired(o))),
            units(spec.outputs),
        ),
        "errors": (
            spec.errors,
            ", ".join(f"e_{spec.symbols.get(o, o)} ({spec.unit(o)})" for o in spec.outputs),
        ),
        "rudders": (spec.inputs, units(spec.inputs)),
        "sliding": (spec.surfaces, ", ".join(spec.surfaces)),
        "state": ((), "controller state"),
    }


#: The panels of the paper family's runs.
PANELS = panels_of(PAPER_SPEC)
# Colours of the tracked outputs (their desired values dashed, in the same colour).
_OUTPUT_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple")


def _style(spec: ModelSpec, name: str) -> dict[str, Any]:
    for output, color in zip(spec.outputs, _OUTPUT_COLORS, strict=False):
        if name == output:
            return {"color": color}
        if name == spec.desired(output):
            return {"color": color, "linestyle": "--", "linewidth": 1.0}
    return {}


def state_signals(res: SimulationResult) -> list[str]:
    """The controller-state signals of a run (e.g. ``k_hat_1``, ``k_hat_2``), in order."""
    if res.controller is not None:
        return [n for n in res.controller.state_names if n in res.signals]
    common = set(res.spec.signal_names())  # the family's signals; the rest is controller state
    return [n for n in res.signals if n not in common]


def disturbance_windows(res: SimulationResult) -> list[tuple[float, float]]:
    """The time windows in which a disturbance acts: the scenario's ``start <= t < stop``, or
    (for a run read back from a file, without its scenario) where a disturbance signal of the
    family (the paper's ``d_v``, ``d_r``) is not 0."""
    end = res.duration
    if res.scenario is not None:
        parts = getattr(res.scenario, "disturbances", ())
        return [(d.start, min(d.stop, end)) for d in parts if d.start < end]
    logged = [res[n] for n in res.spec.disturbances if n in res.signals]
    if not logged or not len(res):
        return []
    active = np.any([x != 0 for x in logged], axis=0)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], active.astype(np.int8), [0]))))
    t = res.t
    pairs = zip(edges[::2], edges[1::2], strict=True)  # rising, falling edge
    return [(float(t[a]), float(t[min(b, len(t) - 1)])) for a, b in pairs]


def _draw(ax: Axes, res: SimulationResult, signals: Sequence[str], fine: bool) -> None:
    drawn = [name for name in signals if name in res.signals]
    for name in drawn:
        style = {"linewidth": LW_CHATTER if fine else LW_OUTPUT, **_style(res.spec, name)}
        ax.plot(res.t, res[name], label=name, **style)
    if drawn:
        ax.legend(loc="upper right", fontsize="small", ncols=min(len(drawn), 4))


def run_figure(res: SimulationResult, panels: Sequence[str] | None = None) -> Figure:
    """The standard figure of one run: one named panel per entry of :data:`PANELS`.

    Parameters
    ----------
    res : SimulationResult
        The run (a failed run is drawn up to where it stopped, marked by a dotted line).
    panels : sequence of str, optional
        Panel names to draw, in order (default: all; ``state`` only if the controller has
        state). Each axes is labelled with its panel name (``ax.get_label()``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    known = panels_of(res.spec)
    names = list(panels) if panels is not None else list(known)
    unknown = [p for p in names if p not in known]
    if unknown:
        raise InputError(f"panels: unknown {', '.join(unknown)}; allowed: {', '.join(known)}")
    states = state_signals(res)
    if panels is None and not states:
        names.remove("state")
    name = res.controller.display_name if res.controller is not None else "run"
    title = f"{run_label(name, res)}: one run"
    fig = new_figure((8.0, 1.6 * len(names) + 1.6), title, [res])
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    windows = disturbance_windows(res)
    for i, (ax, panel) in enumerate(zip(axes, names, strict=True)):
        ax.set_label(panel)
        signals, ylabel = known[panel]
        if panel == "state":
            signals = tuple(states)
            ylabel = AXIS_LABELS.get("k_hat", ylabel) if "k_hat_1" in states else ylabel
        for start, stop in windows:
            ax.axvspan(start, stop, color="0.88", zorder=0, linewidth=0)
        if panel == "rudders":
            rudders_panel(ax, res, signals)
        else:
            _draw(ax, res, signals, fine=panel == "sliding")
        mark_failure(ax, res)
        span = time_span([res])
        ax.set_xlim(0.0, span if math.isfinite(span) else 1.0)
        finish_axes(ax, ylabel, xlabel=i == len(names) - 1, time_label=res.spec.time_label)
    if windows:
        axes[0].set_title("shaded: disturbance active", fontsize="small", loc="left")
    return fig
