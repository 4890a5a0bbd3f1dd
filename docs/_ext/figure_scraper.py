"""The gallery's image scraper for auvsmc's figures, which live outside pyplot.

auvsmc builds its figures as :class:`matplotlib.figure.Figure` objects without pyplot (it never
touches the user's backend), so sphinx-gallery's matplotlib scraper, which asks pyplot for its
open figures, does not see them. This scraper saves every Figure that a code block bound to a
name of the example (``fig = res.plot()``), as a notebook would display it, then hands pyplot's
own figures to the matplotlib scraper.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure
from sphinx_gallery.scrapers import figure_rst, matplotlib_scraper

#: The attribute that marks a figure as shown (a figure is shown once, by the block that made it).
_SHOWN = "_auvsmc_gallery_shown"


def auvsmc_figures(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Save the new Figures of the example's namespace, then pyplot's; their reST."""
    images: list[str] = []
    for value in list(block_vars["example_globals"].values()):
        if (
            isinstance(value, Figure)
            and value.canvas.manager is None
            and not getattr(value, _SHOWN, False)
        ):
            path = next(block_vars["image_path_iterator"])
            value.savefig(path, dpi=100)
            setattr(value, _SHOWN, True)
            images.append(path)
    rst = figure_rst(images, gallery_conf["src_dir"]) if images else ""
    return rst + matplotlib_scraper(block, block_vars, gallery_conf)
