"""The named inputs and stop codes of the closed-loop kernel (:mod:`auvsmc.sim.kernel`).

:func:`auvsmc.sim.kernel.closed_loop` takes five structures instead of a long list of
positional arrays: the controller (:class:`LawInputs`), the controller's nominal model and the
start (:class:`NominalInputs`), everything tabulated in time (:class:`TimeInputs`), the rudder
limits and stop criteria (:class:`LimitInputs`) and the output arrays (:class:`Outputs`).
They are named tuples, which numba compiles to plain structs (an attribute costs nothing in
the loop) and whose types it can cache on disk. :class:`StageLaw`, :class:`Servo` and
:class:`SampleSetup` are what one sample step needs of the controller, the servos and the run,
built inside the kernel.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.laws import Params
from auvsmc.model.drag import NO_DRAG, DragTuple

__all__ = [
    "STATUS_CODES",
    "STATUS_DIVERGED",
    "STATUS_OK",
    "STATUS_SINGULAR_COS",
    "STATUS_SINGULAR_SIGN",
    "LawInputs",
    "LimitInputs",
    "NominalInputs",
    "Outputs",
    "SampleSetup",
    "Servo",
    "StageLaw",
    "TimeInputs",
]

#: The run reached its end.
STATUS_OK = 0
#: Stopped: ``|cos psi_m| < singular_tol`` at the sample (B_n of eq. (18) singular).
STATUS_SINGULAR_COS = 1
#: Stopped: a state not finite or beyond the divergence bound after the sample.
STATUS_DIVERGED = 2
#: Stopped: ``cos psi_m`` changed sign since the previous sample (psi_m crossed +-pi/2).
STATUS_SINGULAR_SIGN = 3
#: Status code of the kernel -> status name of the result (both singular checks are public as
#: ``singular``; the code tells the message which one fired).
STATUS_CODES = {
    STATUS_OK: "ok",
    STATUS_SINGULAR_COS: "singular",
    STATUS_SINGULAR_SIGN: "singular",
    STATUS_DIVERGED: "diverged",
}


class LawInputs(NamedTuple):
    """The controller of a run, as the kernel reads it."""

    #: Reaching-law id (:data:`auvsmc.control.laws.LAW_ASMC` ...; ``LAW_NONE`` for a plug-in).
    law: int
    #: Law parameters, :data:`auvsmc.control.laws.N_PARAMS` floats (zero-padded).
    params: NDArray[np.float64]
    #: Initial controller state (at most :data:`auvsmc.control.laws.N_STATE` entries).
    state0: NDArray[np.float64]
    #: :data:`~auvsmc.control.laws.ADAPT_EULER` or :data:`~auvsmc.control.laws.ADAPT_CONTINUOUS`.
    adapt_mode: int
    #: Surface slopes ``[lam1, lam2]`` of eq. (19).
    lam: NDArray[np.float64]


class NominalInputs(NamedTuple):
    """The controller's nominal plant model (eq. (18)) and the plant's initial state."""

    #: Nominal coefficients ``a11 ... b22`` (the controller's model, eq. (18); its surge speed
    #: is the time tables' u(t) at each sample).
    coef_nominal: NDArray[np.float64]
    #: Initial state ``[v, r, psi, x_n, y]``.
    x0: NDArray[np.float64]
    #: The true plant's cross-flow drag and the controller's view of it, packed
    #: (:meth:`auvsmc.model.drag.CrossFlowDrag.packed`; :data:`~auvsmc.model.drag.NO_DRAG`:
    #: none, the paper's model).
    drag: DragTuple | None
    #: Per input, a thruster's fold speed² (:func:`auvsmc.model.plant.at_surge_speed`;
    #: :data:`~auvsmc.model.plant.NO_FOLD`: two rudders, or a constant surge speed).
    thruster_fold: tuple[float, float]


class TimeInputs(NamedTuple):
    """Everything that varies in time, tabulated before the run."""

    #: True-plant coefficients, disturbance and current at every RK4 node
    #: (:func:`auvsmc.model.inputs.time_tables`).
    table: NDArray[np.float64]
    #: The reference and its derivatives at every RK4 node.
    ref_table: NDArray[np.float64]
    #: Additive measurement noise on ``[v, r, psi, x_n, y]`` at every ``t_k``, shape (N+1, 5).
    noise: NDArray[np.float64]
    #: Controller sample time Ts.
    ts: float
    #: RK4 steps per sample.
    n_sub: int


class LimitInputs(NamedTuple):
    """The rudders' actuator model (:mod:`auvsmc.model.actuators`) and the stop criteria."""

    #: Rudder magnitude limit per rudder (``inf``: none).
    delta_max: NDArray[np.float64]
    #: Rudder rate limit per rudder (``inf``: none).
    rate_max: NDArray[np.float64]
    #: ``|cos psi_m|`` below which the run stops as singular.
    singular_tol: float
    #: State magnitude beyond which the run stops as diverged.
    divergence_bound: float
    #: Servo time constant per rudder (0: ideal rudder).
    time_constant: NDArray[np.float64]
    #: Transport delay per rudder, whole samples (int64).
    delay: NDArray[np.int64]
    #: Dead band per rudder (rad).
    dead_band: NDArray[np.float64]
    #: Quantum per rudder (rad; 0: none).
    quantum: NDArray[np.float64]


class Outputs(NamedTuple):
    """The signals the kernel writes, N+1 rows each."""

    #: True state ``[v, r, psi, x_n, y]`` at ``t_k``.
    x: NDArray[np.float64]
    #: Sliding variables ``[s1, s2]``.
    s: NDArray[np.float64]
    #: What the zero-order hold holds, ``[delta_s, delta_b]``: for an ideal rudder the applied
    #: rudder (after saturation and rate limit, as before the servo model), for a servo the
    #: law's command, the servo's input (NaN at a singular sample). The result's ``delta_s``,
    #: ``delta_b`` signals.
    held: NDArray[np.float64]
    #: Controller state (one column per entry).
    state: NDArray[np.float64]
    #: Disturbance accelerations ``[d_v, d_r]`` on the plant.
    d: NDArray[np.float64]
    #: Rudder positions at ``t_k`` (the applied rudder; the servo position). Not written with
    #: only saturation and rate limit (they are then ``held``).
    delta_act: NDArray[np.float64]
    #: 1 where a limit acts on the rudder at ``t_k`` (input saturated or rate limited), else 0.
    #: Not written for ideal, unlimited rudders (all 0).
    saturated: NDArray[np.float64]
    #: Scratch: the quantised, dead-banded commands, read back ``delay`` samples later.
    queue: NDArray[np.float64]


class StageLaw(NamedTuple):
    """What a sample step needs of the controller (built inside the kernel)."""

    #: Reaching-law id.
    law: int
    #: Law parameters as a tuple (registers, not an array).
    p: Params
    #: Controller-state entries integrated with the plant (0: none, Euler or static).
    n_int: int
    #: Surface slopes ``(lam1, lam2)``.
    lam: tuple[float, float]


class Servo(NamedTuple):
    """The rudders' servos as a sample step needs them (built inside the kernel)."""

    #: A servo on the stern / bow rudder (time constant > 0); else the rudder is ideal.
    on_s: bool
    on_b: bool
    #: Time constants.
    t_s: float
    t_b: float
    #: Rate limits of the servo positions.
    rate_s: float
    rate_b: float


class SampleSetup(NamedTuple):
    """What every sample step of a run shares (built inside the kernel)."""

    #: The time tables, the sample time and the RK4 steps per sample.
    times: TimeInputs
    #: The RK4 step ``Ts / n_sub``.
    h: float
    #: The rudders' servos (the surge speed u(t) is a column of the time tables).
    servo: Servo
    #: The plant's packed drag (:class:`NominalInputs`; None: no drag, compiled to nothing).
    drag: DragTuple | None = NO_DRAG
