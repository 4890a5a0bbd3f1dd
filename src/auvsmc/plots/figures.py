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

from auvsmc.errors import InputError
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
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
    LW_CHATTER,
    LW_OUTPUT,
    ONE_PANEL,
    TWO_ROWS,
    WIDE,
    ZOOM,
    axis_label,
    controller_colors,
    figure_legend,
    finish_axes,
)
from auvsmc.sim.result import SimulationResult

__all__ = [
    "COMPARISON_FIGURES",
    "comparison_figure_names",
    "comparison_figures",
    "outputs_figure",
    "rudder_figure",
]


def _desired_label(spec: ModelSpec) -> str:
    # The legend entry of the dashed desired outputs, headings first as in the paper.
    names = ", ".join(spec.desired(o) for o in _rows(spec))
    for o in spec.outputs:  # the display symbols: ψ_d
        names = names.replace(spec.desired(o), f"{spec.symbols.get(o, o)}_d")
    return f"desired ({names})"


def _rows(spec: ModelSpec) -> tuple[str, ...]:
    # The outputs figure's rows: the spec's outputs, last first (the paper's psi above y).
    return tuple(reversed(spec.outputs))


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
    t, xd = signal_window(longest, longest.spec.desired(signal), t_end)
    label = _desired_label(longest.spec)
    (desired,) = ax.plot(
        t, xd, color="black", linestyle="--", linewidth=1.1, label=label, zorder=10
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
        len(runs[0].spec.outputs),
        ncols,
        squeeze=False,
        sharex="col",
        gridspec_kw={"width_ratios": [2, 1]} if zoom else None,
    )
    span = time_span(runs)
    handles: list[Line2D] = []
    model = runs[0].spec
    rows = _rows(model)
    for row, signal in enumerate(rows):
        last = row == len(rows) - 1
        handles = outputs_panel(axes[row, 0], signal, results, spec.names, None, colors, labels)
        axes[row, 0].set_xlim(0.0, span)
        finish_axes(axes[row, 0], axis_label(signal, model), last, model.time_label)
        if zoom:
            outputs_panel(axes[row, 1], signal, results, spec.names, zoom, colors, labels)
            axes[row, 1].set_xlim(0.0, zoom)
            finish_axes(axes[row, 1], None, last, model.time_label)
    if zoom:
        axes[0, 1].set_title(f"zoom: 0 ≤ t ≤ {zoom:g}", fontsize="medium")
        axes[0, 0].set_title("whole run", fontsize="medium")
    figure_legend(fig, handles)
    return fig


def comparison_figure_names(spec: ModelSpec) -> dict[str, str]:
    """The figures of :func:`comparison_figures` for a family: file stem -> what it shows."""
    names = {"outputs": f"{', '.join(spec.outputs)} vs desired, every controller"}
    for signal in spec.inputs:
        names[signal] = f"{spec.titles.get(signal, signal)}, one panel per controller"
    names["sliding"] = f"Sliding variables {', '.join(spec.surfaces)}"
    names["gains"] = "Adaptive gains (controllers that have them)"
    if spec.path is not None:
        north, east = spec.path
        names["path"] = f"Path in the horizontal plane: {east} against {north}, and desired"
    if "cross_track" in spec.units:  # a guided family (SPEC §11)
        names["cross_track"] = "Cross-track error to the active leg, every controller"
    return names


#: The comparison figures of the paper family's runs.
COMPARISON_FIGURES = comparison_figure_names(PAPER_SPEC)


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
        model = runs[0].spec
        last = i == len(signals) - 1
        finish_axes(ax, axis_label(signal, model), last, model.time_label)
    figure_legend(fig, list(handles.values()))
    return fig


def _path_figure(
    results: Mapping[str, SimulationResult],
    colors: Mapping[str, str],
    labels: Mapping[str, str] | None,
) -> Figure:
    """The vehicle's path (the paper's y against x_n) of each run, and the desired cross-track
    position along the longest run's along-track one."""
    runs = list(results.values())
    model = runs[0].spec
    assert model.path is not None  # the caller draws a path only for a family that has one
    north, east = model.path
    fig = new_figure(ONE_PANEL, "Path in the horizontal plane", runs)
    ax = fig.subplots()
    handles = []
    for name, res in results.items():
        (line,) = ax.plot(
            res[north],
            res[east],
            color=colors.get(name),
            linewidth=LW_OUTPUT,
            label=run_label(name, res, labels),
        )
        handles.append(line)
    longest = max(runs, key=len)
    guidance = getattr(longest.scenario, "guidance", None)
    if model.desired(east) in longest.signals:  # a desired cross-track position over time
        along, across, what = longest[north], longest[model.desired(east)], model.desired(east)
    else:  # a guided family: its waypoints (SPEC §11)
        assert guidance is not None, "a path figure needs a desired position or waypoints"
        points = guidance.waypoint_array()
        along, across, what = points[:, 0], points[:, 1], "waypoints"
    (desired,) = ax.plot(
        along,
        across,
        color="black",
        linestyle="--",
        marker="o" if what == "waypoints" else None,
        markersize=3,
        linewidth=1.1,
        label=f"desired {what}" if what != "waypoints" else what,
        zorder=10,
    )
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_xlabel(model.label(north))
    ax.set_ylabel(model.label(east))
    figure_legend(fig, [desired, *handles])
    return fig


def comparison_figures(
    results: Mapping[str, SimulationResult],
    *,
    colors: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
) -> dict[str, Figure]:
    """Figures comparing any set of runs of one family (``auvsmc compare``), keyed as in
    :data:`COMPARISON_FIGURES` (one rudder figure per input of the family's spec); ``gains``
    only if a run has adaptive gains, ``path`` only if the family has a path.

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
        raise InputError("results: give at least one run")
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
    model = next(iter(results.values())).spec
    for signal in model.inputs:
        rows = [(n, signal) for n in names]
        title = model.titles.get(signal, model.label(signal))
        figures[signal] = rudder_figure(results, rows, title, palette, labels=labels, sharey=False)
    figures["sliding"] = _overlay_figure(
        results, model.surfaces, "Sliding variables", palette, labels
    )
    gains = tuple(f"k_hat_{i}" for i in range(1, len(model.surfaces) + 1))
    adaptive = {n: r for n, r in results.items() if gains[0] in r.signals}
    if adaptive:
        figures["gains"] = _overlay_figure(adaptive, gains, "Adaptive gains", palette, labels)
    if model.path is not None:
        figures["path"] = _path_figure(results, palette, labels)
    if "cross_track" in model.units:
        figures["cross_track"] = _overlay_figure(
            results, ("cross_track",), "Cross-track error", palette, labels
        )
    return figures
