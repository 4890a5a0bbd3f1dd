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

from auvsmc.plots.layout import mark_failure, new_figure, run_label, time_span
from auvsmc.plots.rudders import rudders_panel
from auvsmc.plots.style import AXIS_LABELS, LW_CHATTER, LW_OUTPUT, finish_axes
from auvsmc.sim.result import SimulationResult

__all__ = ["PANELS", "disturbance_windows", "run_figure", "state_signals"]

#: The panels of :func:`run_figure`, in order: panel name -> (signals, y label).
PANELS: dict[str, tuple[tuple[str, ...], str]] = {
    "outputs": (("y", "y_d", "psi", "psi_d"), "y (normalized), ψ (rad)"),
    "errors": (("e_y", "e_psi"), "e_y (normalized), e_ψ (rad)"),
    "rudders": (("delta_s", "delta_b"), "δ_s, δ_b (rad)"),
    "sliding": (("s_1", "s_2"), "s_1, s_2"),
    "state": ((), "controller state"),
}
# Signals every run has (SPEC §5, the disturbance inputs and the actuators of SPEC §9): the
# rest is controller state.
_COMMON = frozenset(
    "t v r psi x_n y y_m psi_m y_d psi_d e_y e_psi s_1 s_2 delta_s delta_b d_v d_r "
    "delta_s_act delta_b_act saturated_s saturated_b".split()
)
_STYLE: dict[str, dict[str, Any]] = {
    "y": {"color": "tab:blue"},
    "psi": {"color": "tab:red"},
    "y_d": {"color": "tab:blue", "linestyle": "--", "linewidth": 1.0},
    "psi_d": {"color": "tab:red", "linestyle": "--", "linewidth": 1.0},
}


def state_signals(res: SimulationResult) -> list[str]:
    """The controller-state signals of a run (e.g. ``k_hat_1``, ``k_hat_2``), in order."""
    if res.controller is not None:
        return [n for n in res.controller.state_names if n in res.signals]
    return [n for n in res.signals if n not in _COMMON]


def disturbance_windows(res: SimulationResult) -> list[tuple[float, float]]:
    """The time windows in which a disturbance acts: the scenario's ``start <= t < stop``, or
    (for a run read back from a file, without its scenario) where ``d_v`` or ``d_r`` is not 0."""
    end = res.duration
    if res.scenario is not None:
        return [(d.start, min(d.stop, end)) for d in res.scenario.disturbances if d.start < end]
    if "d_v" not in res.signals or not len(res):
        return []
    active = (res["d_v"] != 0) | (res.signals.get("d_r", np.zeros(len(res))) != 0)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], active.astype(np.int8), [0]))))
    t = res.t
    pairs = zip(edges[::2], edges[1::2], strict=True)  # rising, falling edge
    return [(float(t[a]), float(t[min(b, len(t) - 1)])) for a, b in pairs]


def _draw(ax: Axes, res: SimulationResult, signals: Sequence[str], fine: bool) -> None:
    drawn = [name for name in signals if name in res.signals]
    for name in drawn:
        style = {"linewidth": LW_CHATTER if fine else LW_OUTPUT, **_STYLE.get(name, {})}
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
    names = list(panels) if panels is not None else list(PANELS)
    unknown = [p for p in names if p not in PANELS]
    if unknown:
        raise ValueError(f"panels: unknown {', '.join(unknown)}; allowed: {', '.join(PANELS)}")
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
        signals, ylabel = PANELS[panel]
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
        finish_axes(ax, ylabel, xlabel=i == len(names) - 1)
    if windows:
        axes[0].set_title("shaded: disturbance active", fontsize="small", loc="left")
    return fig
