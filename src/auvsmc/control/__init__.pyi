"""The public names of :mod:`auvsmc.control` (what its ``__init__`` imports on first use; the
type checkers' view of the package)."""

from .controllers import CONTROLLERS as CONTROLLERS
from .controllers import PAPER_CONTROLLERS as PAPER_CONTROLLERS
from .controllers import AdaptiveSMC as AdaptiveSMC
from .controllers import BartoszewiczSMC as BartoszewiczSMC
from .controllers import BoundaryLayerSMC as BoundaryLayerSMC
from .controllers import ConstantProportionalSMC as ConstantProportionalSMC
from .controllers import ConstantRateSMC as ConstantRateSMC
from .controllers import ExponentialSMC as ExponentialSMC
from .controllers import PowerRateSMC as PowerRateSMC
from .controllers import SlidingModeController as SlidingModeController
from .controllers import SuperTwistingSMC as SuperTwistingSMC
from .controllers import controller as controller
from .controllers import controller_names as controller_names
from .controllers import law_class as law_class
from .plugins import ImportNotAllowedError as ImportNotAllowedError
from .plugins import allowing_imports as allowing_imports
from .plugins import import_law as import_law
