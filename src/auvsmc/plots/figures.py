"""Figures of runs: the output, sliding-variable, gain and path panels, and the comparison
figure set (the rudder panels are :mod:`auvsmc.plots.rudders`).

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> from auvsmc.plots import COMPARISON_FIGURES, comparison_figures
>>> runs = {n: simulate(paper_scenario(duration=1), controller(n), seed=0) for n in ("asmc", "blc")}
>>> sorted(comparison_figures(runs)) == sorted(COMPARISON_FIGURES)
True
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from auvsmc.plots.layout import (
    FigureLayout,
    mark_failure,
    new_figure,
    run_label,
    signal_window,
    time_span,
)
from auvsmc.plots.rudders import rudder_figure
from auvsmc.plots.style import (
    AXIS_LABELS,
    LW_CHATTER,
    LW_OUTPUT,
    ONE_PANEL,
    TWO_ROWS,
    WIDE,
    ZOOM,
    controller_colors,
    figure_legend,
    finish_axes,
)
from auvsmc.sim.result import SimulationResult

__all__ = [
    "COMPARISON_FIGURES",
    "comparison_figures",
    "outputs_figure",
    "rudder_figure",
]


DESIRED = {"psi": "psi_d", "y": "y_d"}
DESIRED_LABEL = "desired (ψ_d, y_d)"


def _plot_run(
    ax: Axes,
    name: str,
    res: SimulationResult,
    signal: str,
    color: str | None,
    handles: dict[str, Line2D],
    labels: Mapping[str, str] | None = None,
) -> None:
    # One run's signal as a fine line; the first line of each run is its legend handle.
    (line,) = ax.plot(
        res.t, res[signal], color=color, linewidth=LW_CHATTER, label=run_label(name, res, labels)
    )
    handles.setdefault(name, line)
    mark_failure(ax, res)


# --- the three kinds of panels ---------------------------------------------------------------


def outputs_panel(
    ax: Axes,
    signal: str,
    results: Mapping[str, SimulationResult],
    names: Sequence[str],
    t_end: float | None,
    colors: Mapping[str, str],
    labels: Mapping[str, str] | None = None,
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
            label=run_label(name, res, labels),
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
    colors: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
) -> Figure:
    """ψ (top) and y (bottom) vs desired over the whole run; with ``zoom``, a right column
    repeats them on ``0 <= t <= zoom``. ``colors`` and ``labels`` name and colour each
    controller (default: :func:`~auvsmc.plots.style.controller_colors` in order, and the
    label itself)."""
    runs = [results[n] for n in spec.names]
    colors = colors if colors is not None else controller_colors(spec.names)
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
        handles = outputs_panel(axes[row, 0], signal, results, spec.names, None, colors, labels)
        axes[row, 0].set_xlim(0.0, span)
        finish_axes(axes[row, 0], AXIS_LABELS[signal], xlabel=row == 1)
        if zoom:
            outputs_panel(axes[row, 1], signal, results, spec.names, zoom, colors, labels)
            axes[row, 1].set_xlim(0.0, zoom)
            finish_axes(axes[row, 1], None, xlabel=row == 1)
    if zoom:
        axes[0, 1].set_title(f"zoom: 0 ≤ t ≤ {zoom:g}", fontsize="medium")
        axes[0, 0].set_title("whole run", fontsize="medium")
    figure_legend(fig, handles)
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
    labels: Mapping[str, str] | None,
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
            _plot_run(ax, name, res, signal, colors.get(name), handles, labels)
        ax.set_xlim(0.0, time_span(runs))
        finish_axes(ax, AXIS_LABELS[signal], xlabel=i == len(signals) - 1)
    figure_legend(fig, list(handles.values()))
    return fig


def _path_figure(
    results: Mapping[str, SimulationResult],
    colors: Mapping[str, str],
    labels: Mapping[str, str] | None,
) -> Figure:
    """The vehicle's path y(x_n) of each run, and the desired y_d along the first run's x_n."""
    runs = list(results.values())
    fig = new_figure(ONE_PANEL, "Path in the horizontal plane", runs)
    ax = fig.subplots()
    handles = []
    for name, res in results.items():
        (line,) = ax.plot(
            res["x_n"],
            res["y"],
            color=colors.get(name),
            linewidth=LW_OUTPUT,
            label=run_label(name, res, labels),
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


def comparison_figures(
    results: Mapping[str, SimulationResult],
    *,
    colors: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
) -> dict[str, Figure]:
    """Figures comparing any set of runs (``auvsmc compare``), keyed as in
    :data:`COMPARISON_FIGURES`; ``gains`` only if a run has adaptive gains.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Runs keyed by controller label.
    colors : mapping of str to str, optional
        Colours some labels keep (e.g. :data:`auvsmc.paper.style.PAPER_COLORS`); the others
        take :data:`~auvsmc.plots.style.PALETTE`'s in order.
    labels : mapping of str to str, optional
        Legend names of some labels (e.g. :data:`auvsmc.paper.style.PAPER_LABELS`).

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The rudder figures give each law its own y range, so that a divergent law does not
        flatten the others, and show the applied rudder first where actuators are modelled
        (:func:`~auvsmc.plots.rudders.rudder_figure`).
    """
    if not results:
        raise ValueError("results: give at least one run")
    names = tuple(results)
    palette = controller_colors(names, colors)
    figures = {
        "outputs": outputs_figure(
            results,
            FigureLayout("outputs", names, "ψ and y vs desired"),
            colors=palette,
            labels=labels,
        ),
    }
    for signal, title in (("delta_s", "Stern rudder δ_s"), ("delta_b", "Bow rudder δ_b")):
        rows = [(n, signal) for n in names]
        figures[signal] = rudder_figure(results, rows, title, palette, labels=labels, sharey=False)
    figures["sliding"] = _overlay_figure(
        results, ("s_1", "s_2"), "Sliding variables", palette, labels
    )
    adaptive = {n: r for n, r in results.items() if "k_hat_1" in r.signals}
    if adaptive:
        figures["gains"] = _overlay_figure(
            adaptive, ("k_hat_1", "k_hat_2"), "Adaptive gains", palette, labels
        )
    figures["path"] = _path_figure(results, palette, labels)
    return figures
