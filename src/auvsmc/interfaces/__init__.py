"""Interfaces to other loops and libraries: a real-time controller, python-control systems and
a Gymnasium environment, each built on the simulation's own controller step.

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers. python-control and Gymnasium are optional: import their modules explicitly.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.interfaces.envs import ControllerPolicy, HorizontalPlaneTrackingEnv
    from auvsmc.interfaces.pycontrol import closed_loop_system, plant_jacobian, plant_system
    from auvsmc.interfaces.realtime import (
        NonFiniteControlError,
        RealTimeController,
        SingularControlError,
    )

__all__ = [
    "ControllerPolicy",
    "HorizontalPlaneTrackingEnv",
    "NonFiniteControlError",
    "RealTimeController",
    "SingularControlError",
    "closed_loop_system",
    "plant_jacobian",
    "plant_system",
]

_EXPORTS = {
    "NonFiniteControlError": "auvsmc.interfaces.realtime",
    "RealTimeController": "auvsmc.interfaces.realtime",
    "SingularControlError": "auvsmc.interfaces.realtime",
    "ControllerPolicy": "auvsmc.interfaces.envs",
    "HorizontalPlaneTrackingEnv": "auvsmc.interfaces.envs",
    "closed_loop_system": "auvsmc.interfaces.pycontrol",
    "plant_jacobian": "auvsmc.interfaces.pycontrol",
    "plant_system": "auvsmc.interfaces.pycontrol",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
