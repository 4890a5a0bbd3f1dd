"""Figures of the paper reproduction (Figs. 2-10): outputs, rudders and adaptive gains.

Figures are built as :class:`matplotlib.figure.Figure` objects directly, so this module needs
no pyplot and never switches the user's backend; :func:`save_figure` writes them to disk.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> from auvsmc.plotting import FIGURES, paper_figures
>>> names = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")
>>> results = {n: simulate(paper_scenario(), controller(n), seed=0) for n in names}
>>> figures = paper_figures(results)
>>> sorted(figures) == sorted(FIGURES)
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController, controller
from auvsmc.io import write_atomic
from auvsmc.sim.result import SimulationResult

__all__ = [
    "COMPARISON_FIGURES",
    "FIGURES",
    "comparison_figures",
    "controller_colors",
    "paper_figures",
    "save_figure",
]

#: Figure id -> one-line caption (the paper's Figs. 2-10; every run with parameter variation,
#: the step disturbance and measurement noise).
FIGURES: dict[str, str] = {
    "fig02": "Heading psi and sway position y vs desired: proposed ASMC and Bartoszewicz case 1",
    "fig03": "Heading psi and sway position y vs desired: boundary-layer SMC (BLC)",
    "fig04": "Rudder angles delta_b and delta_s: proposed ASMC",
    "fig05": "Rudder angles delta_b and delta_s: Bartoszewicz reaching law, case 1",
    "fig06": "Rudder angles delta_b and delta_s: boundary-layer SMC (BLC)",
    "fig07": "Heading psi and sway position y vs desired: proposed ASMC and Bartoszewicz case 2",
    "fig08": "Rudder angles delta_b and delta_s: Bartoszewicz reaching law, case 2",
    "fig09": "Adaptive gains Khat_1, Khat_2 of the proposed ASMC vs the fixed gains of the others",
    "fig10": "Bow rudder delta_b of ASMC, Bartoszewicz case 1 and BLC with disturbance and noise",
}

# Names and colours of the paper's controllers (keys of ``results``).
_LABELS = {
    "asmc": "proposed ASMC",
    "blc": "BLC",
    "bartoszewicz-1": "Bartoszewicz case 1",
    "bartoszewicz-2": "Bartoszewicz case 2",
}
_COLORS = {
    "asmc": "tab:blue",
    "blc": "tab:green",
    "bartoszewicz-1": "tab:orange",
    "bartoszewicz-2": "tab:red",
}
# Colours for other labels (variants in a comparison), in order.
_EXTRA_COLORS = (
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
    "tab:gray",
    "navy",
    "darkgoldenrod",
    "teal",
    "crimson",
)
# Axis labels of the plotted signals.
_AXIS_LABELS = {
    "psi": "ψ (rad)",
    "y": "y (normalized)",
    "delta_b": "δ_b (rad)",
    "delta_s": "δ_s (rad)",
    "k_hat": r"$\hat{K}_1$, $\hat{K}_2$ (normalized)",
    "s_1": "$s_1$ (normalized)",
    "s_2": "$s_2$ (rad per unit time)",
    "k_hat_1": r"$\hat{K}_1$ (normalized)",
    "k_hat_2": r"$\hat{K}_2$ (normalized)",
}
_TIME_LABEL = "t (normalized)"
_DESIRED = {"psi": "psi_d", "y": "y_d"}
_DESIRED_LABEL = "desired (ψ_d, y_d)"

_DPI = 150
_WIDE = (11.0, 6.5)  # outputs with a zoom column
_TWO_ROWS = (8.0, 6.0)  # two stacked panels
_THREE_ROWS = (8.0, 7.5)  # three stacked panels
_ONE_PANEL = (8.0, 5.0)
_LW_OUTPUT = 1.3  # tracked outputs
_LW_CHATTER = 0.6  # rudders: fine, so that chattering is visible
_ZOOM = 5.0  # zoom window [0, _ZOOM] of the output figures


@dataclass(frozen=True)
class _Spec:
    """One paper figure: its kind, the controllers it draws and its title."""

    kind: str  # "outputs", "rudders", "delta_b" or "gains"
    names: tuple[str, ...]
    title: str


_SPECS: dict[str, _Spec] = {
    "fig02": _Spec(
        "outputs",
        ("asmc", "bartoszewicz-1"),
        "Fig. 2 — ψ and y: proposed ASMC vs Bartoszewicz case 1",
    ),
    "fig03": _Spec("outputs", ("blc",), "Fig. 3 — ψ and y: boundary-layer SMC (BLC)"),
    "fig04": _Spec("rudders", ("asmc",), "Fig. 4 — rudders δ_b and δ_s: proposed ASMC"),
    "fig05": _Spec(
        "rudders", ("bartoszewicz-1",), "Fig. 5 — rudders δ_b and δ_s: Bartoszewicz case 1"
    ),
    "fig06": _Spec("rudders", ("blc",), "Fig. 6 — rudders δ_b and δ_s: boundary-layer SMC (BLC)"),
    "fig07": _Spec(
        "outputs",
        ("asmc", "bartoszewicz-2"),
        "Fig. 7 — ψ and y: proposed ASMC vs Bartoszewicz case 2",
    ),
    "fig08": _Spec(
        "rudders", ("bartoszewicz-2",), "Fig. 8 — rudders δ_b and δ_s: Bartoszewicz case 2"
    ),
    "fig09": _Spec(
        "gains",
        ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"),
        "Fig. 9 — adaptive gains K̂₁, K̂₂ of the proposed ASMC",
    ),
    "fig10": _Spec(
        "delta_b",
        ("asmc", "bartoszewicz-1", "blc"),
        "Fig. 10 — bow rudder δ_b: proposed ASMC, Bartoszewicz case 1, BLC",
    ),
}


# --- small helpers ---------------------------------------------------------------------------


def controller_colors(names: Sequence[str]) -> dict[str, str]:
    """A colour per controller label: the paper's controllers keep theirs, other labels take
    the unused ones in order."""
    spare = iter(c for c in _EXTRA_COLORS if c not in _COLORS.values())
    return {n: _COLORS[n] if n in _COLORS else next(spare, "0.3") for n in names}


def _label(name: str, res: SimulationResult) -> str:
    """Legend label of a run; a failed run says how and when it stopped."""
    label = _LABELS.get(name, name)
    if not res.ok:
        when = res.failure_time if res.failure_time is not None else res.duration
        label += f" ({res.status} at t = {when:.4g})"
    return label


def _conditions(res: SimulationResult) -> str:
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


def _time_span(runs: Sequence[SimulationResult]) -> float:
    """End of the time axis: the scenarios' duration (so a failed run shows as cut short)."""
    ends = [r.scenario.duration if r.scenario is not None else r.duration for r in runs]
    ends = [e for e in ends if math.isfinite(e) and e > 0]
    return max(ends, default=1.0)


def _new_figure(
    figsize: tuple[float, float], title: str, runs: Sequence[SimulationResult]
) -> Figure:
    """An empty figure with constrained layout and a title naming the conditions."""
    fig = Figure(figsize=figsize, dpi=_DPI, layout="constrained")
    conditions = sorted({c for c in map(_conditions, runs) if c})
    if conditions:
        title += "\n(" + " / ".join(conditions) + ")"
    fig.suptitle(title, fontsize=12)
    return fig


def _finish_axes(ax: Axes, ylabel: str | None, xlabel: bool) -> None:
    """Grid, y label and (on the bottom row) the time label."""
    ax.grid(True, linewidth=0.4, alpha=0.5)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel(_TIME_LABEL)
    ax.xaxis.set_major_locator(MaxNLocator(nbins="auto", steps=[1, 2, 5, 10]))


def _mark_failure(ax: Axes, res: SimulationResult) -> None:
    """A dotted vertical line where a failed run stopped."""
    if not res.ok and len(res):
        ax.axvline(res.duration, color="0.4", linestyle=":", linewidth=1.0)


def _figure_legend(fig: Figure, handles: Sequence[Line2D], ncols: int | None = None) -> None:
    """One legend for the whole figure, below the panels, so that it hides no data."""
    fig.legend(
        handles=list(handles),
        loc="outside lower center",
        ncols=ncols or min(len(handles), 4),
        frameon=False,
    )


def _window(
    res: SimulationResult, name: str, t_end: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Time and signal ``name`` of a run, up to ``t_end`` (all samples if ``None``)."""
    t, x = res.t, res[name]
    if t_end is None:
        return t, x
    n = int(np.searchsorted(t, t_end, side="right"))
    return t[:n], x[:n]


# --- the three kinds of panels ---------------------------------------------------------------


def _outputs_panel(
    ax: Axes,
    signal: str,
    results: Mapping[str, SimulationResult],
    names: Sequence[str],
    t_end: float | None,
    colors: Mapping[str, str] = _COLORS,
) -> list[Line2D]:
    """Draw ``signal`` of each run and its desired value (dashed, on top) on ``ax``.

    The first name is drawn last among the runs (the proposed controller on top of the
    comparison); the desired trajectory is drawn above all of them.
    """
    handles: list[Line2D] = []
    for z, name in enumerate(reversed(names)):
        res = results[name]
        t, x = _window(res, signal, t_end)
        (line,) = ax.plot(
            t,
            x,
            color=colors.get(name),
            linewidth=_LW_OUTPUT,
            label=_label(name, res),
            zorder=2 + z,
        )
        handles.insert(0, line)
        _mark_failure(ax, res)
    longest = max((results[n] for n in names), key=len)
    t, xd = _window(longest, _DESIRED[signal], t_end)
    (desired,) = ax.plot(
        t, xd, color="black", linestyle="--", linewidth=1.1, label=_DESIRED_LABEL, zorder=10
    )
    return [desired, *handles]


def _outputs_figure(
    results: Mapping[str, SimulationResult],
    spec: _Spec,
    zoom: float | None = _ZOOM,
    colors: Mapping[str, str] = _COLORS,
) -> Figure:
    """ψ (top) and y (bottom) vs desired over the whole run; with ``zoom``, a right column
    repeats them on ``0 <= t <= zoom``."""
    runs = [results[n] for n in spec.names]
    fig = _new_figure(_WIDE if zoom else _TWO_ROWS, spec.title, runs)
    ncols = 2 if zoom else 1
    axes = fig.subplots(
        2,
        ncols,
        squeeze=False,
        sharex="col",
        gridspec_kw={"width_ratios": [2, 1]} if zoom else None,
    )
    span = _time_span(runs)
    handles: list[Line2D] = []
    for row, signal in enumerate(("psi", "y")):
        handles = _outputs_panel(axes[row, 0], signal, results, spec.names, None, colors)
        axes[row, 0].set_xlim(0.0, span)
        _finish_axes(axes[row, 0], _AXIS_LABELS[signal], xlabel=row == 1)
        if zoom:
            _outputs_panel(axes[row, 1], signal, results, spec.names, zoom, colors)
            axes[row, 1].set_xlim(0.0, zoom)
            _finish_axes(axes[row, 1], None, xlabel=row == 1)
    if zoom:
        axes[0, 1].set_title(f"zoom: 0 ≤ t ≤ {zoom:g}", fontsize=10)
        axes[0, 0].set_title("whole run", fontsize=10)
    _figure_legend(fig, handles)
    return fig


def _rudder_figure(
    results: Mapping[str, SimulationResult],
    rows: Sequence[tuple[str, str]],
    title: str,
    colors: Mapping[str, str] = _COLORS,
) -> Figure:
    """One stacked panel per ``(controller, signal)`` row, fine lines to show chattering.

    Rows of the same signal share the y axis, so that their amplitudes compare at a glance.
    """
    runs = [results[name] for name, _ in rows]
    figsize = _TWO_ROWS if len(rows) <= 2 else (8.0, 1.9 * len(rows) + 1.8)
    fig = _new_figure(figsize, title, runs)
    same_signal = len({signal for _, signal in rows}) == 1
    axes = fig.subplots(len(rows), 1, sharex=True, sharey=same_signal, squeeze=False)[:, 0]
    handles: dict[str, Line2D] = {}
    for i, (ax, (name, signal)) in enumerate(zip(axes, rows, strict=True)):
        res = results[name]
        (line,) = ax.plot(
            res.t,
            res[signal],
            color=colors.get(name),
            linewidth=_LW_CHATTER,
            label=_label(name, res),
        )
        handles.setdefault(name, line)
        _mark_failure(ax, res)
        ax.set_xlim(0.0, _time_span(runs))
        _finish_axes(ax, _AXIS_LABELS[signal], xlabel=i == len(rows) - 1)
        if same_signal:
            ax.set_title(_label(name, res), fontsize=10, loc="left")
    _figure_legend(fig, list(handles.values()))
    return fig


def _gain_levels(results: Mapping[str, SimulationResult]) -> list[tuple[str, float, str]]:
    """Fixed gains of the comparison controllers: BLC ``k`` and Bartoszewicz ``k1``, as
    ``(controller, value, label)``."""
    levels: list[tuple[str, float, str]] = []
    for name, attr, tex in (
        ("blc", "k", "$k$"),
        ("bartoszewicz-1", "k1", "$k_1$"),
        ("bartoszewicz-2", "k1", "$k_1$"),
    ):
        res = results.get(name)
        ctrl: SlidingModeController | None = res.controller if res is not None else None
        if ctrl is None:
            ctrl = controller(name)
        values = getattr(ctrl, attr, None)
        if values is None:
            continue
        for value in sorted(set(values)):
            levels.append((name, float(value), f"{_LABELS[name]}: {tex} = {value:g}"))
    return levels


def _gains_figure(results: Mapping[str, SimulationResult], spec: _Spec) -> Figure:
    """Khat_1, Khat_2 of the proposed controller against the others' fixed gains."""
    res = results["asmc"]
    fig = _new_figure(_ONE_PANEL, spec.title, [res])
    ax = fig.subplots()
    handles: list[Line2D] = []
    for signal, color, tex in (
        ("k_hat_1", "tab:blue", r"$\hat{K}_1$"),
        ("k_hat_2", "tab:purple", r"$\hat{K}_2$"),
    ):
        if signal in res.signals:
            (line,) = ax.plot(
                res.t,
                res[signal],
                color=color,
                linewidth=1.6,
                label=f"{tex} ({_label('asmc', res)})",
                zorder=5,
            )
            handles.append(line)
    for name, value, text in _gain_levels(results):
        handles.append(
            ax.axhline(
                value,
                color=_COLORS.get(name, "0.35"),
                linewidth=1.1,
                linestyle=(0, (6, 2, 1, 2)),
                label=text,
                zorder=1,
            )
        )
    _mark_failure(ax, res)
    ax.set_xlim(0.0, _time_span([res]))
    ax.set_ylim(bottom=0.0)
    _finish_axes(ax, _AXIS_LABELS["k_hat"], xlabel=True)
    _figure_legend(fig, handles, ncols=2)
    return fig


# --- public API ------------------------------------------------------------------------------


def paper_figures(results: Mapping[str, SimulationResult]) -> dict[str, Figure]:
    """Build the paper's Figs. 2-10 from the runs of the four controllers.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Runs keyed by controller name: ``asmc``, ``blc``, ``bartoszewicz-1`` and
        ``bartoszewicz-2`` (the paper uses parameter variation, disturbance and noise for
        all). Other keys are ignored. A failed run is drawn up to where it stopped, marked by
        a dotted vertical line and its status in the legend.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        Keyed ``fig02`` ... ``fig10`` as in :data:`FIGURES`; write them with
        :func:`save_figure`.

    Raises
    ------
    ValueError
        If a controller is missing from ``results`` (the message names it and its figures).
    """
    missing = [n for n in _LABELS if n not in results]
    if missing:
        need = {n: [f for f, s in _SPECS.items() if n in s.names] for n in missing}
        raise ValueError(
            "results: missing controller "
            + "; ".join(f"{n!r} (needed by {', '.join(figs)})" for n, figs in need.items())
            + f"; given: {', '.join(map(repr, results)) or 'none'}"
        )
    figures: dict[str, Figure] = {}
    for fig_id, spec in _SPECS.items():
        if spec.kind == "outputs":
            figures[fig_id] = _outputs_figure(results, spec)
        elif spec.kind == "rudders":
            (name,) = spec.names
            figures[fig_id] = _rudder_figure(
                results, [(name, "delta_b"), (name, "delta_s")], spec.title
            )
        elif spec.kind == "delta_b":
            figures[fig_id] = _rudder_figure(
                results, [(name, "delta_b") for name in spec.names], spec.title
            )
        else:
            figures[fig_id] = _gains_figure(results, spec)
    return figures


#: Figures of a comparison (``auvsmc compare``): id -> caption.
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
    fig = _new_figure(_TWO_ROWS, title, runs)
    axes = fig.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0]
    handles: dict[str, Line2D] = {}
    for i, (ax, signal) in enumerate(zip(axes, signals, strict=True)):
        for name, res in results.items():
            if signal not in res.signals:
                continue
            (line,) = ax.plot(
                res.t,
                res[signal],
                color=colors.get(name),
                linewidth=_LW_CHATTER,
                label=_label(name, res),
            )
            handles.setdefault(name, line)
            _mark_failure(ax, res)
        ax.set_xlim(0.0, _time_span(runs))
        _finish_axes(ax, _AXIS_LABELS[signal], xlabel=i == len(signals) - 1)
    _figure_legend(fig, list(handles.values()))
    return fig


def _path_figure(
    results: Mapping[str, SimulationResult], title: str, colors: Mapping[str, str]
) -> Figure:
    """The vehicle's path y(x_n) of each run, and the desired y_d along the first run's x_n."""
    runs = list(results.values())
    fig = _new_figure(_ONE_PANEL, title, runs)
    ax = fig.subplots()
    handles = []
    for name, res in results.items():
        (line,) = ax.plot(
            res["x_n"],
            res["y"],
            color=colors.get(name),
            linewidth=_LW_OUTPUT,
            label=_label(name, res),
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
    ax.set_ylabel(_AXIS_LABELS["y"])
    _figure_legend(fig, [desired, *handles])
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
        "outputs": _outputs_figure(
            results, _Spec("outputs", names, "ψ and y vs desired"), colors=colors
        ),
        "delta_s": _rudder_figure(
            results, [(n, "delta_s") for n in names], "Stern rudder δ_s", colors
        ),
        "delta_b": _rudder_figure(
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


def save_figure(
    fig: Figure,
    directory: Path,
    stem: str,
    formats: Sequence[str] = ("png", "svg"),
    *,
    dpi: int = _DPI,
) -> list[Path]:
    """Write ``fig`` as ``directory/stem.<format>`` for each format.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (e.g. one of :func:`paper_figures`).
    directory : pathlib.Path
        Output folder, created if needed.
    stem : str
        File name without extension, e.g. ``fig02``.
    formats : sequence of str
        File formats (extensions) matplotlib can write, e.g. ``png``, ``svg``, ``pdf``.
    dpi : int
        Resolution of raster formats (150).

    Returns
    -------
    list of pathlib.Path
        The written files, in the order of ``formats``.

    Raises
    ------
    ValueError
        For a format matplotlib cannot write (before writing anything).
    """
    supported = fig.canvas.get_supported_filetypes()
    exts = [f.lower().lstrip(".") for f in formats]
    bad = [f for f in exts if f not in supported]
    if bad:
        raise ValueError(
            f"formats: cannot write {', '.join(map(repr, bad))}; "
            f"supported: {', '.join(sorted(supported))}"
        )
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for ext in exts:

        def draw(tmp: Path, ext: str = ext) -> None:
            fig.savefig(tmp, format=ext, dpi=dpi)

        paths.append(write_atomic(directory / f"{stem}.{ext}", draw))
    return paths
