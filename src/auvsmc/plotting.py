"""Shared figure style: colours per controller, axis labels, sizes, and writing figures.

Figures are built as :class:`matplotlib.figure.Figure` objects directly, so auvsmc needs no
pyplot and never switches the user's backend. The figures themselves live with what they draw:
runs and comparisons in :mod:`auvsmc.sim.figures`, the paper's Figs. 2-10 in
:mod:`auvsmc.paper.figures`, study reports in :mod:`auvsmc.studies.report`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from auvsmc.io import write_atomic

__all__ = ["AXIS_LABELS", "DPI", "controller_colors", "figure_legend", "finish_axes", "save_figure"]

# Colours of the paper's controllers.
PAPER_COLORS = {
    "asmc": "tab:blue",
    "blc": "tab:green",
    "bartoszewicz-1": "tab:orange",
    "bartoszewicz-2": "tab:red",
}
# Colours for other labels (variants in a comparison), in order.
EXTRA_COLORS = (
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
AXIS_LABELS = {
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
TIME_LABEL = "t (normalized)"

DPI = 150
WIDE = (11.0, 6.5)  # outputs with a zoom column
TWO_ROWS = (8.0, 6.0)  # two stacked panels
THREE_ROWS = (8.0, 7.5)  # three stacked panels
ONE_PANEL = (8.0, 5.0)
LW_OUTPUT = 1.3  # tracked outputs
LW_CHATTER = 0.6  # rudders: fine, so that chattering is visible
ZOOM = 5.0  # zoom window [0, ZOOM] of the output figures


def controller_colors(names: Sequence[str]) -> dict[str, str]:
    """A colour per controller label: the paper's controllers keep theirs, other labels take
    the unused ones in order."""
    spare = iter(c for c in EXTRA_COLORS if c not in PAPER_COLORS.values())
    return {n: PAPER_COLORS[n] if n in PAPER_COLORS else next(spare, "0.3") for n in names}


def finish_axes(ax: Axes, ylabel: str | None, xlabel: bool) -> None:
    """Grid, y label and (on the bottom row) the time label."""
    ax.grid(True, linewidth=0.4, alpha=0.5)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel(TIME_LABEL)
    ax.xaxis.set_major_locator(MaxNLocator(nbins="auto", steps=[1, 2, 5, 10]))


def figure_legend(fig: Figure, handles: Sequence[Line2D], ncols: int | None = None) -> None:
    """One legend for the whole figure, below the panels, so that it hides no data."""
    fig.legend(
        handles=list(handles),
        loc="outside lower center",
        ncols=ncols or min(len(handles), 4),
        frameon=False,
    )


def save_figure(
    fig: Figure,
    directory: Path,
    stem: str,
    formats: Sequence[str] = ("png", "svg"),
    *,
    dpi: int = DPI,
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
