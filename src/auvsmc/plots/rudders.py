"""Rudder figures: one panel per (controller, rudder), fine lines so that chattering shows, the
applied rudder first where a run models actuators, and a y range per law when laws differ by
orders of magnitude.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> runs = {n: simulate(paper_scenario(duration=1), controller(n), seed=0) for n in ("asmc", "blc")}
>>> bow = runs["asmc"].spec.inputs[1]
>>> fig = rudder_figure(runs, [("asmc", bow), ("blc", bow)], "δ_b", sharey=False)
>>> len(fig.axes)
2
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from auvsmc.plots.layout import (
    ACTUATOR_NOTE,
    RUDDER_NOTE,
    applied_signal,
    comparable,
    fit_to_applied,
    mark_failure,
    new_figure,
    run_label,
    time_span,
    unlimited_rudders,
)
from auvsmc.plots.style import (
    LW_CHATTER,
    TWO_ROWS,
    axis_label,
    controller_colors,
    figure_legend,
    finish_axes,
)
from auvsmc.sim.result import SimulationResult

__all__ = ["COMMAND_STYLE", "rudder_figure", "rudders_panel"]

#: The command where the applied rudder is drawn too: thin and grey, under it.
COMMAND_STYLE = {"color": "0.55", "linewidth": 0.5, "alpha": 0.8, "zorder": 1}


def _rudder_panel(
    ax: Axes, res: SimulationResult, signal: str, color: str | None, label: str
) -> tuple[Line2D, Line2D | None]:
    """One run's rudder ``signal`` on ``ax``: the applied rudder (if modelled) in ``color`` over
    its command in grey, or the one signal of an ideal rudder. Returns both lines."""
    applied = applied_signal(res, signal)
    (line,) = ax.plot(
        res.t, res[applied or signal], color=color, linewidth=LW_CHATTER, label=label, zorder=2
    )
    command = None
    if applied is not None:
        (command,) = ax.plot(res.t, res[signal], label="command", **COMMAND_STYLE)  # type: ignore[arg-type]
        fit_to_applied(ax, [res[applied]], [res[signal]])
    mark_failure(ax, res)
    return line, command


def rudders_panel(ax: Axes, res: SimulationResult, signals: Sequence[str]) -> None:
    """The ``rudders`` panel of :func:`~auvsmc.plots.panels.run_figure`: every rudder of
    ``signals`` in its own colour; where actuators are modelled, the applied rudder first
    (``delta_s applied``) and its command under it, thin and faint in the same colour
    (``delta_s command``)."""
    applied = {n: applied_signal(res, n) for n in signals if n in res.signals}
    modelled = any(applied.values())
    for name, act in applied.items():
        (line,) = ax.plot(
            res.t,
            res[act or name],
            label=f"{name} applied" if modelled else name,
            linewidth=LW_CHATTER,
        )
        if act is not None:
            style = {**COMMAND_STYLE, "color": line.get_color(), "alpha": 0.35}
            ax.plot(res.t, res[name], label=f"{name} command", **style)  # type: ignore[arg-type]
    if modelled:
        commands = [res[n] for n, a in applied.items() if a is not None]
        fit_to_applied(ax, [res[a or n] for n, a in applied.items()], commands)
    if applied:
        ax.legend(loc="upper right", fontsize="small", ncols=min(len(ax.get_lines()), 4))
    if unlimited_rudders([res]):
        ax.set_title(RUDDER_NOTE, fontsize="small", loc="left")


def rudder_figure(
    results: Mapping[str, SimulationResult],
    rows: Sequence[tuple[str, str]],
    title: str,
    colors: Mapping[str, str] | None = None,
    *,
    labels: Mapping[str, str] | None = None,
    sharey: bool | None = None,
) -> Figure:
    """One stacked panel per ``(controller, signal)`` row, fine lines to show chattering.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Runs keyed by controller label.
    rows : sequence of (str, str)
        ``(controller, rudder signal)`` per panel, top to bottom, e.g. ``("asmc", spec.inputs[1])``.
    title : str
        Figure title (the test conditions and the rudder notes are added below it).
    colors, labels : mapping of str to str, optional
        Colour and legend name per controller (default:
        :func:`~auvsmc.plots.style.controller_colors` in order, and the label itself).
    sharey : bool, optional
        Share one y axis between the panels. Default: when every row is the same signal and
        no row's peak exceeds another's :data:`~auvsmc.plots.layout.RANGE_RATIO` times, so
        that comparable amplitudes compare at a glance and one divergent law does not flatten
        the others.

    Returns
    -------
    matplotlib.figure.Figure
        Where a run models its rudders as actuators (its applied position differs from the
        command), its panel shows the applied rudder (rad) in colour and the command in grey,
        labelled ``command``; the y range follows the applied rudder when the command runs
        away. With ideal rudders the two are one line.
    """
    runs = [results[name] for name, _ in rows]
    if colors is None:
        colors = controller_colors(list(dict.fromkeys(name for name, _ in rows)))
    figsize = TWO_ROWS if len(rows) <= 2 else (8.0, 1.9 * len(rows) + 1.8)
    modelled = any(applied_signal(results[n], s) is not None for n, s in rows)
    if unlimited_rudders(runs):
        title += "\n" + RUDDER_NOTE
    if modelled:
        title += "\n" + ACTUATOR_NOTE
    fig = new_figure(figsize, title, runs)
    same_signal = len({signal for _, signal in rows}) == 1
    if sharey is None:
        shown = [results[n][applied_signal(results[n], s) or s] for n, s in rows]
        sharey = same_signal and comparable(shown)
    axes = fig.subplots(len(rows), 1, sharex=True, sharey=sharey, squeeze=False)[:, 0]
    handles: dict[str, Line2D] = {}
    command: Line2D | None = None
    for i, (ax, (name, signal)) in enumerate(zip(axes, rows, strict=True)):
        res = results[name]
        label = run_label(name, res, labels)
        line, cmd = _rudder_panel(ax, res, signal, colors.get(name), label)
        handles.setdefault(name, line)
        command = command or cmd
        ax.set_xlim(0.0, time_span(runs))
        last = i == len(rows) - 1
        finish_axes(ax, axis_label(signal, res.spec), xlabel=last, time_label=res.spec.time_label)
        if same_signal:
            ax.set_title(label, fontsize="medium", loc="left")
    figure_legend(fig, [*handles.values(), *([command] if command is not None else [])])
    return fig
