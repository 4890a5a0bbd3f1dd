"""Figures of runs: the output, rudder and path panels, and the comparison figure set.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> from auvsmc.sim.figures import COMPARISON_FIGURES, comparison_figures
>>> runs = {n: simulate(paper_scenario(duration=1), controller(n), seed=0) for n in ("asmc", "blc")}
>>> sorted(comparison_figures(runs)) == sorted(COMPARISON_FIGURES)
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from auvsmc.plotting import (
    AXIS_LABELS,
    DPI,
    LW_CHATTER,
    LW_OUTPUT,
    ONE_PANEL,
    PAPER_COLORS,
    TWO_ROWS,
    WIDE,
    ZOOM,
    controller_colors,
    figure_legend,
    finish_axes,
    sized,
)
from auvsmc.sim.result import SimulationResult

__all__ = [
    "COMPARISON_FIGURES",
    "comparison_figures",
    "outputs_figure",
    "rudder_figure",
    "run_label",
]


@dataclass(frozen=True)
class FigureLayout:
    """One figure: its kind, the controllers it draws and its title."""

    kind: str  # "outputs", "rudders", "delta_b" or "gains"
    names: tuple[str, ...]
    title: str


# Legend names of the paper's controllers (other labels are shown as they are).
LABELS = {
    "asmc": "proposed ASMC",
    "blc": "BLC",
    "bartoszewicz-1": "Bartoszewicz case 1",
    "bartoszewicz-2": "Bartoszewicz case 2",
}
DESIRED = {"psi": "psi_d", "y": "y_d"}
DESIRED_LABEL = "desired (ψ_d, y_d)"


def run_label(name: str, res: SimulationResult) -> str:
    """Legend label of a run; a failed run says how and when it stopped."""
    label = LABELS.get(name, name)
    if not res.ok:
        when = res.failure_time if res.failure_time is not None else res.duration
        label += f" ({res.status} at t = {when:.4g})"
    return label


def conditions_text(res: SimulationResult) -> str:
    """Test conditions of a run's scenario, e.g. ``parameter variation + disturbance + noise``."""
    sc = res.scenario
    if sc is None:
        return ""
    parts = [
        text
        for on, text in (
            (sc.variation is not None, "parameter variation"),
            (bool(sc.disturbances), "disturbance"),
            (sc.current is not None, "ocean current"),
            (sc.noise is not None, "noise"),
        )
        if on
    ]
    return " + ".join(parts) or "nominal plant, no disturbance, no noise"


#: Said once on every figure of unlimited rudders (the paper's): their angles are values of the
#: normalized model (eqs. (3)-(7)), not physical deflections, so ±15 "rad" is no error.
RUDDER_NOTE = "rudders as in the paper: normalized and unlimited (not physical angles)"


def unlimited_rudders(runs: Sequence[SimulationResult]) -> bool:
    """``True`` if every run's scenario leaves both rudders without angle and rate limits."""
    for res in runs:
        if res.scenario is None:
            continue
        limits = res.scenario.rudders
        if any(math.isfinite(x) for x in (*limits.max_angle, *limits.max_rate)):
            return False
    return True


def time_span(runs: Sequence[SimulationResult]) -> float:
    """End of the time axis: the scenarios' duration (so a failed run shows as cut short)."""
    ends = [r.scenario.duration if r.scenario is not None else r.duration for r in runs]
    ends = [e for e in ends if math.isfinite(e) and e > 0]
    return max(ends, default=1.0)


def new_figure(
    figsize: tuple[float, float], title: str, runs: Sequence[SimulationResult]
) -> Figure:
    """An empty figure with constrained layout and a title naming the conditions."""
    fig = Figure(figsize=sized(figsize), dpi=DPI, layout="constrained")
    conditions = sorted({c for c in map(conditions_text, runs) if c})
    if conditions:
        title += "\n(" + " / ".join(conditions) + ")"
    fig.suptitle(title)
    return fig


def mark_failure(ax: Axes, res: SimulationResult) -> None:
    """A dotted vertical line where a failed run stopped."""
    if not res.ok and len(res):
        ax.axvline(res.duration, color="0.4", linestyle=":", linewidth=1.0)


def _plot_run(
    ax: Axes,
    name: str,
    res: SimulationResult,
    signal: str,
    color: str | None,
    handles: dict[str, Line2D],
) -> None:
    # One run's signal as a fine line; the first line of each run is its legend handle.
    (line,) = ax.plot(
        res.t, res[signal], color=color, linewidth=LW_CHATTER, label=run_label(name, res)
    )
    handles.setdefault(name, line)
    mark_failure(ax, res)


def signal_window(
    res: SimulationResult, name: str, t_end: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Time and signal ``name`` of a run, up to ``t_end`` (all samples if ``None``)."""
    t, x = res.t, res[name]
    if t_end is None:
        return t, x
    n = int(np.searchsorted(t, t_end, side="right"))
    return t[:n], x[:n]


# --- the three kinds of panels ---------------------------------------------------------------


def outputs_panel(
    ax: Axes,
    signal: str,
    results: Mapping[str, SimulationResult],
    names: Sequence[str],
    t_end: float | None,
    colors: Mapping[str, str] = PAPER_COLORS,
) -> list[Line2D]:
    """Draw ``signal`` of each run and its desired value (dashed, on top) on ``ax``.

    The first name is drawn last among the runs (the proposed controller on top of the
    comparison); the desired trajectory is drawn above all of them.
    """
    handles: list[Line2D] = []
    for z, name in enumerate(reversed(names)):
        res = results[name]
        t, x = signal_window(res, signal, t_end)
        (line,) = ax.plot(
            t,
            x,
            color=colors.get(name),
            linewidth=LW_OUTPUT,
            label=run_label(name, res),
            zorder=2 + z,
        )
        handles.insert(0, line)
        mark_failure(ax, res)
    longest = max((results[n] for n in names), key=len)
    t, xd = signal_window(longest, DESIRED[signal], t_end)
    (desired,) = ax.plot(
        t, xd, color="black", linestyle="--", linewidth=1.1, label=DESIRED_LABEL, zorder=10
    )
    return [desired, *handles]


def outputs_figure(
    results: Mapping[str, SimulationResult],
    spec: FigureLayout,
    zoom: float | None = ZOOM,
    colors: Mapping[str, str] = PAPER_COLORS,
) -> Figure:
    """ψ (top) and y (bottom) vs desired over the whole run; with ``zoom``, a right column
    repeats them on ``0 <= t <= zoom``."""
    runs = [results[n] for n in spec.names]
    fig = new_figure(WIDE if zoom else TWO_ROWS, spec.title, runs)
    ncols = 2 if zoom else 1
    axes = fig.subplots(
        2,
        ncols,
        squeeze=False,
        sharex="col",
        gridspec_kw={"width_ratios": [2, 1]} if zoom else None,
    )
    span = time_span(runs)
    handles: list[Line2D] = []
    for row, signal in enumerate(("psi", "y")):
        handles = outputs_panel(axes[row, 0], signal, results, spec.names, None, colors)
        axes[row, 0].set_xlim(0.0, span)
        finish_axes(axes[row, 0], AXIS_LABELS[signal], xlabel=row == 1)
        if zoom:
            outputs_panel(axes[row, 1], signal, results, spec.names, zoom, colors)
            axes[row, 1].set_xlim(0.0, zoom)
            finish_axes(axes[row, 1], None, xlabel=row == 1)
    if zoom:
        axes[0, 1].set_title(f"zoom: 0 ≤ t ≤ {zoom:g}", fontsize="medium")
        axes[0, 0].set_title("whole run", fontsize="medium")
    figure_legend(fig, handles)
    return fig


def rudder_figure(
    results: Mapping[str, SimulationResult],
    rows: Sequence[tuple[str, str]],
    title: str,
    colors: Mapping[str, str] = PAPER_COLORS,
) -> Figure:
    """One stacked panel per ``(controller, signal)`` row, fine lines to show chattering.

    Rows of the same signal share the y axis, so that their amplitudes compare at a glance.
    """
    runs = [results[name] for name, _ in rows]
    figsize = TWO_ROWS if len(rows) <= 2 else (8.0, 1.9 * len(rows) + 1.8)
    if unlimited_rudders(runs):
        title += "\n" + RUDDER_NOTE
    fig = new_figure(figsize, title, runs)
    same_signal = len({signal for _, signal in rows}) == 1
    axes = fig.subplots(len(rows), 1, sharex=True, sharey=same_signal, squeeze=False)[:, 0]
    handles: dict[str, Line2D] = {}
    for i, (ax, (name, signal)) in enumerate(zip(axes, rows, strict=True)):
        res = results[name]
        _plot_run(ax, name, res, signal, colors.get(name), handles)
        ax.set_xlim(0.0, time_span(runs))
        finish_axes(ax, AXIS_LABELS[signal], xlabel=i == len(rows) - 1)
        if same_signal:
            ax.set_title(run_label(name, res), fontsize="medium", loc="left")
    figure_legend(fig, list(handles.values()))
    return fig


COMPARISON_FIGURES: dict[str, str] = {
    "outputs": "Heading psi and sway position y vs desired, every controller",
    "delta_s": "Stern rudder delta_s, one panel per controller",
    "delta_b": "Bow rudder delta_b, one panel per controller",
    "sliding": "Sliding variables s_1, s_2",
    "gains": "Adaptive gains Khat_1, Khat_2 (controllers that have them)",
    "path": "Path in the horizontal plane: y against x_n, and the desired y_d",
}


def _overlay_figure(
    results: Mapping[str, SimulationResult],
    signals: Sequence[str],
    title: str,
    colors: Mapping[str, str],
) -> Figure:
    """One panel per signal, every run overlaid (fine lines)."""
    runs = list(results.values())
    fig = new_figure(TWO_ROWS, title, runs)
    axes = fig.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0]
    handles: dict[str, Line2D] = {}
    for i, (ax, signal) in enumerate(zip(axes, signals, strict=True)):
        for name, res in results.items():
            if signal not in res.signals:
                continue
            _plot_run(ax, name, res, signal, colors.get(name), handles)
        ax.set_xlim(0.0, time_span(runs))
        finish_axes(ax, AXIS_LABELS[signal], xlabel=i == len(signals) - 1)
    figure_legend(fig, list(handles.values()))
    return fig


def _path_figure(
    results: Mapping[str, SimulationResult], title: str, colors: Mapping[str, str]
) -> Figure:
    """The vehicle's path y(x_n) of each run, and the desired y_d along the first run's x_n."""
    runs = list(results.values())
    fig = new_figure(ONE_PANEL, title, runs)
    ax = fig.subplots()
    handles = []
    for name, res in results.items():
        (line,) = ax.plot(
            res["x_n"],
            res["y"],
            color=colors.get(name),
            linewidth=LW_OUTPUT,
            label=run_label(name, res),
        )
        handles.append(line)
    longest = max(runs, key=len)
    (desired,) = ax.plot(
        longest["x_n"],
        longest["y_d"],
        color="black",
        linestyle="--",
        linewidth=1.1,
        label="desired y_d",
        zorder=10,
    )
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_xlabel("x_n (normalized)")
    ax.set_ylabel(AXIS_LABELS["y"])
    figure_legend(fig, [desired, *handles])
    return fig


def comparison_figures(results: Mapping[str, SimulationResult]) -> dict[str, Figure]:
    """Figures comparing any set of runs (``auvsmc compare``), keyed as in
    :data:`COMPARISON_FIGURES`; ``gains`` only if a run has adaptive gains.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Runs keyed by controller label (registry names get the paper's colours).
    """
    if not results:
        raise ValueError("results: give at least one run")
    names = tuple(results)
    colors = controller_colors(names)
    figures = {
        "outputs": outputs_figure(
            results, FigureLayout("outputs", names, "ψ and y vs desired"), colors=colors
        ),
        "delta_s": rudder_figure(
            results, [(n, "delta_s") for n in names], "Stern rudder δ_s", colors
        ),
        "delta_b": rudder_figure(
            results, [(n, "delta_b") for n in names], "Bow rudder δ_b", colors
        ),
        "sliding": _overlay_figure(results, ("s_1", "s_2"), "Sliding variables", colors),
    }
    adaptive = {n: r for n, r in results.items() if "k_hat_1" in r.signals}
    if adaptive:
        figures["gains"] = _overlay_figure(
            adaptive, ("k_hat_1", "k_hat_2"), "Adaptive gains", colors
        )
    figures["path"] = _path_figure(results, "Path in the horizontal plane", colors)
    return figures
