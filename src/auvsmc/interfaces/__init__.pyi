"""The public names of :mod:`auvsmc.interfaces` (what its ``__init__`` imports on first use; the
type checkers' view of the package)."""

from .envs import ControllerPolicy as ControllerPolicy
from .envs import HorizontalPlaneTrackingEnv as HorizontalPlaneTrackingEnv
from .pycontrol import closed_loop_system as closed_loop_system
from .pycontrol import plant_jacobian as plant_jacobian
from .pycontrol import plant_system as plant_system
from .pycontrol_torpedo import straight_running as straight_running
from .pycontrol_torpedo import torpedo_jacobian as torpedo_jacobian
from .pycontrol_torpedo import torpedo_linearization as torpedo_linearization
from .pycontrol_torpedo import torpedo_plant_system as torpedo_plant_system
from .realtime import NonFiniteControlError as NonFiniteControlError
from .realtime import RealTimeController as RealTimeController
from .realtime import SingularControlError as SingularControlError
from .realtime_heading import HeadingRealTimeController as HeadingRealTimeController
