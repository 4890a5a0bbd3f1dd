"""Figures of runs and comparisons, above :mod:`auvsmc.sim` (the presentation layer).

Owns the shared figure style (``style``: sizes, palette, axis labels, legends, writing figures
with their provenance), what every run figure shares (``layout``), the standard figure of one
run (``panels``, :meth:`auvsmc.SimulationResult.plot`), the rudder panels (``rudders``) and the
comparison figure set (``figures``, ``auvsmc compare``). It knows no controller: the paper's
names and colours are :mod:`auvsmc.paper.style`.

:mod:`auvsmc.sim` does not import this package; :meth:`~auvsmc.SimulationResult.plot` loads it
by name when called, so that simulating never imports matplotlib.

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> from auvsmc.plots import run_figure
>>> fig = run_figure(simulate(paper_scenario(duration=1), controller("blc"), seed=0))
>>> [ax.get_label() for ax in fig.axes]
['outputs', 'errors', 'rudders', 'sliding']
"""

from auvsmc.plots.figures import COMPARISON_FIGURES, comparison_figures, outputs_figure
from auvsmc.plots.layout import FigureLayout
from auvsmc.plots.panels import PANELS, run_figure
from auvsmc.plots.rudders import rudder_figure
from auvsmc.plots.style import (
    PALETTE,
    STYLES,
    controller_colors,
    figure_style,
    parse_formats,
    save_figure,
)

__all__ = [
    "COMPARISON_FIGURES",
    "PALETTE",
    "PANELS",
    "STYLES",
    "FigureLayout",
    "comparison_figures",
    "controller_colors",
    "figure_style",
    "outputs_figure",
    "parse_formats",
    "rudder_figure",
    "run_figure",
    "save_figure",
]
