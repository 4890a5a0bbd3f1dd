"""The public names of :mod:`auvsmc.paper` (what its ``__init__`` imports on first use; the
type checkers' view of the package)."""

from .claims import Claim as Claim
from .claims import evaluate_claims as evaluate_claims
from .figures import FIGURES as FIGURES
from .figures import paper_figures as paper_figures
from .reproduce import Reproduction as Reproduction
