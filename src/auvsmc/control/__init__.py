"""The controllers (SPEC §2-§3): sliding surfaces, equivalent control and reaching laws.

Owns the sliding variables and the equivalent control of eqs. (13)-(23), the compiled reaching
laws with their parameter layouts and state rates, and the validated controller models with the
registry of named controllers.

May import: :mod:`auvsmc.model` (the plant's coefficient type and names) and the top-level
helpers; never the simulation, files, studies or interfaces.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.control.controllers import (
        CONTROLLERS,
        PAPER_CONTROLLERS,
        AdaptiveSMC,
        BartoszewiczSMC,
        BoundaryLayerSMC,
        ConstantProportionalSMC,
        ConstantRateSMC,
        ExponentialSMC,
        PowerRateSMC,
        SlidingModeController,
        SuperTwistingSMC,
        controller,
        controller_names,
        law_class,
    )
    from auvsmc.control.plugins import ImportNotAllowedError, allowing_imports, import_law
    from auvsmc.errors import SamplingWarning

__all__ = [
    "CONTROLLERS",
    "PAPER_CONTROLLERS",
    "AdaptiveSMC",
    "BartoszewiczSMC",
    "BoundaryLayerSMC",
    "ConstantProportionalSMC",
    "ConstantRateSMC",
    "ExponentialSMC",
    "ImportNotAllowedError",
    "PowerRateSMC",
    "SamplingWarning",
    "SlidingModeController",
    "SuperTwistingSMC",
    "allowing_imports",
    "controller",
    "controller_names",
    "import_law",
    "law_class",
]

_EXPORTS = {
    "CONTROLLERS": "auvsmc.control.controllers",
    "PAPER_CONTROLLERS": "auvsmc.control.controllers",
    "AdaptiveSMC": "auvsmc.control.controllers",
    "BartoszewiczSMC": "auvsmc.control.controllers",
    "BoundaryLayerSMC": "auvsmc.control.controllers",
    "ConstantProportionalSMC": "auvsmc.control.controllers",
    "ConstantRateSMC": "auvsmc.control.controllers",
    "ExponentialSMC": "auvsmc.control.controllers",
    "PowerRateSMC": "auvsmc.control.controllers",
    "SamplingWarning": "auvsmc.errors",
    "SlidingModeController": "auvsmc.control.controllers",
    "SuperTwistingSMC": "auvsmc.control.controllers",
    "controller": "auvsmc.control.controllers",
    "controller_names": "auvsmc.control.controllers",
    "law_class": "auvsmc.control.controllers",
    "ImportNotAllowedError": "auvsmc.control.plugins",
    "allowing_imports": "auvsmc.control.plugins",
    "import_law": "auvsmc.control.plugins",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
