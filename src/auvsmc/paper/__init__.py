"""The paper: the reproduction of its runs, figures 2-10 and claims C1-C7 (SPEC §7-§8).

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.paper.claims import Claim, evaluate_claims
    from auvsmc.paper.figures import FIGURES, paper_figures
    from auvsmc.paper.reproduce import Reproduction

__all__ = [
    "FIGURES",
    "Claim",
    "Reproduction",
    "evaluate_claims",
    "paper_figures",
]

_EXPORTS = {
    "Reproduction": "auvsmc.paper.reproduce",
    "FIGURES": "auvsmc.paper.figures",
    "paper_figures": "auvsmc.paper.figures",
    "Claim": "auvsmc.paper.claims",
    "evaluate_claims": "auvsmc.paper.claims",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
