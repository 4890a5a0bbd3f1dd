"""The paper's Figs. 2-10: outputs, rudders and adaptive gains of the four controllers.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> from auvsmc.paper.figures import FIGURES, paper_figures
>>> names = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")
>>> results = {n: simulate(paper_scenario(), controller(n), seed=0) for n in names}
>>> figures = paper_figures(results)
>>> sorted(figures) == sorted(FIGURES)
True
"""

from __future__ import annotations

from collections.abc import Mapping

from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from auvsmc.control.controllers import SlidingModeController, controller
from auvsmc.errors import InputError
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.paper.style import PAPER_COLORS, PAPER_LABELS
from auvsmc.plots.figures import outputs_figure
from auvsmc.plots.layout import FigureLayout, mark_failure, new_figure, run_label, time_span
from auvsmc.plots.rudders import rudder_figure
from auvsmc.plots.style import AXIS_LABELS, ONE_PANEL, figure_legend, finish_axes
from auvsmc.sim.result import SimulationResult

__all__ = ["FIGURES", "paper_figures"]

#: The paper's rudders: stern and bow (its figures put the bow rudder first).
STERN, BOW = PAPER_SPEC.inputs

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


LAYOUTS: dict[str, FigureLayout] = {
    "fig02": FigureLayout(
        "outputs",
        ("asmc", "bartoszewicz-1"),
        "Fig. 2 — ψ and y: proposed ASMC vs Bartoszewicz case 1",
    ),
    "fig03": FigureLayout("outputs", ("blc",), "Fig. 3 — ψ and y: boundary-layer SMC (BLC)"),
    "fig04": FigureLayout("rudders", ("asmc",), "Fig. 4 — rudders δ_b and δ_s: proposed ASMC"),
    "fig05": FigureLayout(
        "rudders", ("bartoszewicz-1",), "Fig. 5 — rudders δ_b and δ_s: Bartoszewicz case 1"
    ),
    "fig06": FigureLayout(
        "rudders", ("blc",), "Fig. 6 — rudders δ_b and δ_s: boundary-layer SMC (BLC)"
    ),
    "fig07": FigureLayout(
        "outputs",
        ("asmc", "bartoszewicz-2"),
        "Fig. 7 — ψ and y: proposed ASMC vs Bartoszewicz case 2",
    ),
    "fig08": FigureLayout(
        "rudders", ("bartoszewicz-2",), "Fig. 8 — rudders δ_b and δ_s: Bartoszewicz case 2"
    ),
    "fig09": FigureLayout(
        "gains",
        ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"),
        "Fig. 9 — adaptive gains K̂₁, K̂₂ of the proposed ASMC",
    ),
    "fig10": FigureLayout(
        BOW,
        ("asmc", "bartoszewicz-1", "blc"),
        "Fig. 10 — bow rudder δ_b: proposed ASMC, Bartoszewicz case 1, BLC",
    ),
}


# --- small helpers ---------------------------------------------------------------------------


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
            levels.append((name, float(value), f"{PAPER_LABELS[name]}: {tex} = {value:g}"))
    return levels


def _gains_figure(results: Mapping[str, SimulationResult], spec: FigureLayout) -> Figure:
    """Khat_1, Khat_2 of the proposed controller against the others' fixed gains."""
    res = results["asmc"]
    fig = new_figure(ONE_PANEL, spec.title, [res])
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
                label=f"{tex} ({run_label('asmc', res, PAPER_LABELS)})",
                zorder=5,
            )
            handles.append(line)
    for name, value, text in _gain_levels(results):
        handles.append(
            ax.axhline(
                value,
                color=PAPER_COLORS.get(name, "0.35"),
                linewidth=1.1,
                linestyle=(0, (6, 2, 1, 2)),
                label=text,
                zorder=1,
            )
        )
    mark_failure(ax, res)
    ax.set_xlim(0.0, time_span([res]))
    ax.set_ylim(bottom=0.0)
    finish_axes(ax, AXIS_LABELS["k_hat"], xlabel=True)
    figure_legend(fig, handles, ncols=2)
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
        :func:`auvsmc.plots.style.save_figure`.

    Raises
    ------
    ValueError
        If a controller is missing from ``results`` (the message names it and its figures).
    """
    missing = [n for n in PAPER_LABELS if n not in results]
    if missing:
        need = {n: [f for f, s in LAYOUTS.items() if n in s.names] for n in missing}
        raise InputError(
            "results: missing controller "
            + "; ".join(f"{n!r} (needed by {', '.join(figs)})" for n, figs in need.items())
            + f"; given: {', '.join(map(repr, results)) or 'none'}"
        )
    figures: dict[str, Figure] = {}
    for fig_id, spec in LAYOUTS.items():
        if spec.kind == "outputs":
            figures[fig_id] = outputs_figure(
                results, spec, colors=PAPER_COLORS, labels=PAPER_LABELS
            )
        elif spec.kind == "rudders":
            (name,) = spec.names
            figures[fig_id] = rudder_figure(
                results,
                [(name, BOW), (name, STERN)],
                spec.title,
                PAPER_COLORS,
                labels=PAPER_LABELS,
            )
        elif spec.kind == BOW:
            # One y axis while the three laws' rudders are comparable (the paper's figure);
            # each its own if one diverges (rudder_figure's default).
            figures[fig_id] = rudder_figure(
                results,
                [(name, BOW) for name in spec.names],
                spec.title,
                PAPER_COLORS,
                labels=PAPER_LABELS,
            )
        else:
            figures[fig_id] = _gains_figure(results, spec)
    return figures
