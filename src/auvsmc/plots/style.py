"""Shared figure style: colours per controller, axis labels, sizes, legends, writing figures.

Figures are built as :class:`matplotlib.figure.Figure` objects directly, so auvsmc needs no
pyplot and never switches the user's backend. This module knows no controller: colours come
from :data:`PALETTE` in order, and a caller that has its own (the paper's, in
:mod:`auvsmc.paper.style`) passes them to :func:`controller_colors`. The figures live with what
they draw: runs and comparisons in :mod:`auvsmc.plots.figures` and :mod:`auvsmc.plots.panels`,
the paper's Figs. 2-10 in :mod:`auvsmc.paper.figures`, study reports in
:mod:`auvsmc.studies.report`.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import Any

import matplotlib as mpl
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from auvsmc.errors import InputError
from auvsmc.io import write_atomic
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec

__all__ = [
    "AXIS_LABELS",
    "DPI",
    "LAW_COLORS",
    "PALETTE",
    "STATE_LABELS",
    "STYLES",
    "axis_label",
    "controller_colors",
    "figure_legend",
    "figure_style",
    "finish_axes",
    "parse_formats",
    "save_figure",
    "sized",
]

#: Colours of the controllers of a figure, in the order they are handed out (matplotlib's ten,
#: then four darker ones).
PALETTE = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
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
#: Colours the built-in laws keep in every figure (by registry name), so that a law looks the
#: same in a comparison, a study report and the paper's figures.
LAW_COLORS = {
    "asmc": "tab:blue",
    "blc": "tab:green",
    "bartoszewicz-1": "tab:orange",
    "bartoszewicz-2": "tab:red",
}
#: Axis labels of the controllers' states (the vehicle's signals are labelled by its spec).
STATE_LABELS = {
    "k_hat": r"$\hat{K}_1$, $\hat{K}_2$ (normalized)",
    "k_hat_1": r"$\hat{K}_1$ (normalized)",
    "k_hat_2": r"$\hat{K}_2$ (normalized)",
}
#: Axis labels of the paper family's signals and of the controllers' states.
AXIS_LABELS = {**PAPER_SPEC.labels, **STATE_LABELS}
TIME_LABEL = PAPER_SPEC.time_label

DPI = 150
WIDE = (11.0, 6.5)  # outputs with a zoom column
TWO_ROWS = (8.0, 6.0)  # two stacked panels
THREE_ROWS = (8.0, 7.5)  # three stacked panels
ONE_PANEL = (8.0, 5.0)
LW_OUTPUT = 1.3  # tracked outputs
LW_CHATTER = 0.6  # rudders: fine, so that chattering is visible
ZOOM = 5.0  # zoom window [0, ZOOM] of the output figures


#: Figure styles: ``screen`` (the default: matplotlib's fonts, 8 in wide) and ``paper`` (a
#: manuscript's single column, 3.5 in wide, serif fonts, 8 pt).
STYLES: dict[str, tuple[float, dict[str, Any]]] = {
    "screen": (8.0, {}),
    "paper": (
        3.5,
        {
            "font.family": "serif",
            "font.serif": ["DejaVu Serif"],
            "mathtext.fontset": "dejavuserif",
            "font.size": 8.0,
            "axes.titlesize": 8.0,
            "axes.labelsize": 8.0,
            "legend.fontsize": 7.0,
            "xtick.labelsize": 7.0,
            "ytick.labelsize": 7.0,
            "figure.titlesize": 9.0,
            "lines.linewidth": 1.0,
        },
    ),
}
_WIDTH: ContextVar[float] = ContextVar("figure_width", default=STYLES["screen"][0])


@contextmanager
def figure_style(name: str = "screen") -> Iterator[None]:
    """Build (and save) the figures of the block in style ``name`` of :data:`STYLES`.

    Examples
    --------
    >>> with figure_style("paper"):
    ...     sized((8.0, 6.0))
    (3.5, 2.625)
    """
    if name not in STYLES:
        raise InputError(f"style: must be one of {', '.join(STYLES)}, got {name!r}")
    width, rc = STYLES[name]
    token = _WIDTH.set(width)
    try:
        with mpl.rc_context(rc):  # type: ignore[arg-type]
            yield
    finally:
        _WIDTH.reset(token)


def sized(figsize: tuple[float, float]) -> tuple[float, float]:
    """A screen size (8 in wide) scaled to the current style's width, same aspect ratio."""
    scale = _WIDTH.get() / STYLES["screen"][0]
    return (figsize[0] * scale, figsize[1] * scale)


def parse_formats(text: str) -> list[str]:
    """``png,svg,pdf`` as a list of formats; :class:`ValueError` names what cannot be written.

    Examples
    --------
    >>> parse_formats("png, PDF")
    ['png', 'pdf']
    """
    formats = [f.strip().lower().lstrip(".") for f in text.split(",") if f.strip()]
    supported = Figure().canvas.get_supported_filetypes()
    bad = [f for f in formats if f not in supported]
    if bad or not formats:
        raise InputError(
            f"--format: cannot write {', '.join(map(repr, bad)) or 'nothing'}; "
            f"give a comma-separated list of {', '.join(sorted(supported))}"
        )
    return formats


def _metadata(ext: str, record: Mapping[str, Any]) -> dict[str, Any]:
    """The provenance ``record`` as the metadata keys format ``ext`` accepts."""
    import json

    creator = f"auvsmc {record.get('auvsmc')} (commit {record.get('git_commit')})"
    text = json.dumps(dict(record), default=str)
    if ext == "png":
        return {"Software": creator, "Description": text}
    if ext == "svg":
        return {"Creator": creator, "Description": text}
    if ext == "pdf":
        return {"Creator": creator, "Subject": text}
    return {}


def controller_colors(
    names: Sequence[str], known: Mapping[str, str] | None = None
) -> dict[str, str]:
    """A colour per controller label.

    Parameters
    ----------
    names : sequence of str
        The labels, in the order of the figure.
    known : mapping of str to str, optional
        Colours some labels keep besides the built-in laws' (:data:`LAW_COLORS`); the other
        labels take the colours of :data:`PALETTE` that no kept colour uses, in order, and
        grey once those run out.

    Examples
    --------
    >>> controller_colors(["blc", "a", "b"], known={"b": "tab:pink"})
    {'blc': 'tab:green', 'a': 'tab:purple', 'b': 'tab:pink'}
    """
    known = {**LAW_COLORS, **(known or {})}
    spare = iter(c for c in PALETTE if c not in known.values())
    return {n: known[n] if n in known else next(spare, "0.3") for n in names}


def axis_label(signal: str, spec: ModelSpec = PAPER_SPEC) -> str:
    """The y label of a signal: a controller state's, else the family's spec's."""
    return STATE_LABELS.get(signal) or spec.label(signal)


def finish_axes(ax: Axes, ylabel: str | None, xlabel: bool, time_label: str = TIME_LABEL) -> None:
    """Grid, y label and (on the bottom row) the time label (default the paper family's)."""
    ax.grid(True, linewidth=0.4, alpha=0.5)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel(time_label)
    ax.xaxis.set_major_locator(MaxNLocator(nbins="auto", steps=[1, 2, 5, 10]))


def figure_legend(fig: Figure, handles: Sequence[Artist], ncols: int | None = None) -> None:
    """One legend for the whole figure, below the panels, so that it hides no data.

    It takes ``ncols`` columns (default: up to 4) or fewer, as many as fit the figure's width:
    constrained layout makes room below the panels but cannot narrow a legend, so a wide one
    (long labels, or the 3.5 in ``paper`` style) would be cut off at both sides.
    """
    ncols = ncols or min(len(handles), 4)
    while True:
        legend = fig.legend(
            handles=list(handles), loc="outside lower center", ncols=ncols, frameon=False
        )
        if ncols == 1 or legend.get_window_extent().width <= fig.bbox.width:
            return
        legend.remove()
        ncols -= 1


def save_figure(
    fig: Figure,
    directory: Path,
    stem: str,
    formats: Sequence[str] = ("png", "svg"),
    *,
    dpi: int = DPI,
    provenance: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Write ``fig`` as ``directory/stem.<format>`` for each format.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (e.g. one of :func:`auvsmc.paper.figures.paper_figures`).
    directory : pathlib.Path
        Output folder, created if needed.
    stem : str
        File name without extension, e.g. ``fig02``.
    formats : sequence of str
        File formats (extensions) matplotlib can write, e.g. ``png``, ``svg``, ``pdf``.
    dpi : int
        Resolution of raster formats (150).
    provenance : mapping, optional
        A :func:`auvsmc.provenance.provenance` record, written to the files' metadata (PNG
        ``Description``, SVG ``Description``, PDF ``Subject``; the creator names the auvsmc
        version and commit).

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
        raise InputError(
            f"formats: cannot write {', '.join(map(repr, bad))}; "
            f"supported: {', '.join(sorted(supported))}"
        )
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for ext in exts:
        meta = _metadata(ext, provenance) if provenance else None

        def draw(tmp: Path, ext: str = ext, meta: dict[str, Any] | None = meta) -> None:
            fig.savefig(tmp, format=ext, dpi=dpi, metadata=meta)

        paths.append(write_atomic(directory / f"{stem}.{ext}", draw))
    return paths
