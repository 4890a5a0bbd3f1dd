"""How the paper's figures name and colour its four controllers.

The generic figures of :mod:`auvsmc.plots` know no controller; the paper's Figs. 2-10
(:mod:`auvsmc.paper.figures`) pass these to them.

Examples
--------
>>> from auvsmc.plots.style import controller_colors
>>> controller_colors(["asmc", "my-law"], known=PAPER_COLORS)
{'asmc': 'tab:blue', 'my-law': 'tab:purple'}
"""

from __future__ import annotations

__all__ = ["PAPER_COLORS", "PAPER_LABELS"]

#: Legend name and colour of each of the paper's controllers, by registry name.
_PAPER: dict[str, tuple[str, str]] = {
    "asmc": ("proposed ASMC", "tab:blue"),
    "blc": ("BLC", "tab:green"),
    "bartoszewicz-1": ("Bartoszewicz case 1", "tab:orange"),
    "bartoszewicz-2": ("Bartoszewicz case 2", "tab:red"),
}
#: Legend names of the paper's controllers, by registry name.
PAPER_LABELS: dict[str, str] = {name: label for name, (label, _) in _PAPER.items()}
#: Colours of the paper's controllers, by registry name.
PAPER_COLORS: dict[str, str] = {name: color for name, (_, color) in _PAPER.items()}
