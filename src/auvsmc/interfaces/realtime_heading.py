"""The torpedo family's heading controller one sample at a time, for an outside fixed-rate loop.

:class:`HeadingRealTimeController` is the controller side of the torpedo loop
(``auvsmc.sim.torpedo_kernel.torpedo_loop``, SPEC §11) on measurements that come from
outside (a vehicle, another simulator): at each sample the guidance on the active leg
(:func:`~auvsmc.control.guidance.guidance_step`) and its leg switch, the heading law or the
scenario's baseline autopilot (``auvsmc.sim.torpedo_family.autopilot_command``), the
one-rudder actuator chain (:func:`~auvsmc.sim.rudders.one_rudder`), then the forward-Euler
updates of the controller's, the guidance's and the reference model's states
(:func:`~auvsmc.control.guidance.reference_model_step`), in the loop's order and with the
loop's own functions and packing (``auvsmc.sim.torpedo_inputs.loop_inputs``). Fed a
simulation's own states it returns that simulation's ``delta`` (tested to 1e-9).

This module owns the controller's memory between samples (:data:`MEMORY` floats updated in
place by the compiled :func:`heading_realtime_step`), the argument checks, and the errors.
Units are SI: s, m, rad, m/s. The rudder angle is in the preset's sign convention (that of
the plant and of ``simulate``'s ``delta``: a positive angle turns REMUS 100 to starboard, the
NPS AUV II to port).

Examples
--------
>>> from auvsmc import controller
>>> from auvsmc.model.torpedo_scenario import TorpedoScenario
>>> sc = TorpedoScenario(speed=1.5, guidance={"waypoints": [[0, 0], [200, 0]]})
>>> rt = HeadingRealTimeController.from_scenario(controller("blc", lam=0.5, k=0.1), sc)
>>> at = (1.5, 0.0, 0.0, 0.0, 5.0, 0.0)  # 5 m east of a north-going leg, heading north
>>> delta = [rt.step(k * sc.ts, at) for k in range(50)]
>>> delta[0], delta[-1] < 0.0  # the reference model starts at rest, then: turn to port
(0.0, True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.guidance import path_complete
from auvsmc.control.heading import AutopilotState
from auvsmc.errors import InputError, InputTypeError, NonFiniteControlError, SingularControlError
from auvsmc.interfaces.arguments import check_finite, is_number
from auvsmc.model.actuators import servo_rate
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.rudders import one_rudder
from auvsmc.sim.torpedo_family import TORPEDO_SPEC
from auvsmc.sim.torpedo_inputs import loop_inputs
from auvsmc.sim.torpedo_kernel import (
    AUTOPILOT_SMC,
    Baselines,
    Guidance,
    HeadingLaw,
    autopilot_command,
    guide,
    next_reference,
)

__all__ = [
    "MEASUREMENT",
    "MEMORY",
    "HeadingRealTimeController",
    "HeadingStepInputs",
    "heading_realtime_step",
]

#: What :meth:`HeadingRealTimeController.step` measures, in order (m/s, m/s, rad/s, m, m, rad).
MEASUREMENT = TORPEDO_SPEC.states

# The controller's memory between samples: the law's state c0 and the integral surface's z;
# the guidance's leg and state; the reference model (psi_d, r_d, r_d'); a baseline's state
# (integral, its own reference model); the rudder held last (an ideal rudder's rate limit
# starts there); the sample count (the delay line's row); and the last surface, command (in
# the preset's convention, before the actuator) and guidance heading.
(C0, Z, LEG, G_STATE, PSI_D, R_D, A_D, E_INT, AP_PSI_D, AP_R_D, AP_A_D, PREVIOUS, K, S, CMD,
 PSI_REF) = range(16)  # fmt: skip
#: Length of the memory array.
MEMORY = 16

STATUS_OK, STATUS_SINGULAR, STATUS_NOT_FINITE = 0, 1, -1


class HeadingStepInputs(NamedTuple):
    """What the step needs of the scenario and controller: fixed between samples."""

    law: HeadingLaw
    baselines: Baselines
    guidance: Guidance
    limits: LimitInputs
    #: Sample time (s).
    ts: float


@jit
def heading_realtime_step(
    inputs: HeadingStepInputs,
    measurement: NDArray[np.float64],
    memory: NDArray[np.float64],
    queue: NDArray[np.float64],
) -> int:
    """One sample of the torpedo loop's controller side; ``memory`` and ``queue`` are updated
    in place only when the step succeeds (the last surface and guidance heading always).

    Parameters
    ----------
    inputs : HeadingStepInputs
        The packed controller, guidance and rudder.
    measurement : ndarray, shape (6,)
        Measured ``u, v, r, x_n, y_e, psi`` (m/s, m/s, rad/s, m, m, rad).
    memory : ndarray, shape (MEMORY,)
        The controller's memory (module layout).
    queue : ndarray
        The rudder's delay line (rows x 1).

    Returns
    -------
    int
        0 (ok), 1 (the command is NaN: the nominal input gain is not positive) or -1 (the
        command, the held rudder or a next state is not finite).
    """
    law, baselines, guidance, limits, ts = inputs
    v, r, psi = measurement[1], measurement[2], measurement[5]
    north, east = measurement[3], measurement[4]
    leg = int(memory[LEG])
    psi_target, g_rate, next_leg = guide(guidance, leg, north, east, memory[G_STATE])
    ref = (memory[PSI_D], memory[R_D], memory[A_D])
    ap = AutopilotState(memory[E_INT], memory[AP_PSI_D], memory[AP_R_D], memory[AP_A_D])
    s, cmd, rate0, z_rate, next_ap = autopilot_command(
        law, baselines, (v, r, psi), ref, psi_target, (memory[Z], memory[C0], ap), ts
    )
    memory[S] = s
    memory[PSI_REF] = psi_target
    if math.isnan(cmd):  # before the saturation, which would hide it
        return STATUS_SINGULAR
    command = law.sign * cmd
    k = int(memory[K])
    held, _, _ = one_rudder(command, k, queue, 0, limits, memory[PREVIOUS], 0.0, ts)
    c0 = memory[C0] + ts * rate0
    z = memory[Z] + ts * z_rate
    g_state = memory[G_STATE] + ts * g_rate
    nxt = next_reference(guidance, ref, psi_target, ts)
    finite = (
        math.isfinite(command)
        and math.isfinite(held)
        and math.isfinite(c0)
        and math.isfinite(z)
        and math.isfinite(g_state)
        and math.isfinite(nxt[0] + nxt[1] + nxt[2])
        and math.isfinite(next_ap.e_int + next_ap.psi_d + next_ap.r_d + next_ap.a_d)
    )
    if not finite:
        return STATUS_NOT_FINITE
    memory[C0], memory[Z], memory[G_STATE] = c0, z, g_state
    memory[LEG] = next_leg
    memory[PSI_D], memory[R_D], memory[A_D] = nxt
    memory[E_INT], memory[AP_PSI_D] = next_ap.e_int, next_ap.psi_d
    memory[AP_R_D], memory[AP_A_D] = next_ap.r_d, next_ap.a_d
    memory[PREVIOUS] = held
    memory[CMD] = command
    memory[K] = k + 1
    return STATUS_OK


def _ideal_rudder() -> LimitInputs:
    # No limit, rate limit, servo, delay, dead band or quantum: the command is what is held.
    one = np.ones(1)
    zero = np.zeros(1)
    return LimitInputs(
        one * math.inf, one * math.inf, 0.0, math.inf, zero, np.zeros(1, np.int64), zero, zero
    )


class HeadingRealTimeController:
    """The torpedo family's guidance and heading controller, stepped by an outside loop.

    Build it with :meth:`from_scenario`. Each :meth:`step` takes the measured state and returns
    the rudder to hold until the next sample.

    Parameters
    ----------
    controller : SlidingModeController
        The reaching law of ``heading.autopilot = "smc"`` (its first channel: ``lam``, gains,
        slope), as in :func:`auvsmc.simulate`; with a baseline autopilot it is not used.
    scenario : TorpedoScenario
        What the controller takes of a run: the sample time, the guidance (waypoints, law,
        lookahead, switching radius) and reference model, the heading settings (autopilot,
        surface, nominal model of the preset at its speed), the rudder's actuator model and
        the start heading (where the reference model starts).
    rudder : bool
        True: the scenario's rudder chain (quantum, dead band, delay, saturation, then an
        ideal rudder's rate limit; a servo's input is returned, the servo itself being the
        outside loop's: :meth:`servo_rate`). False: an ideal rudder, for a loop that applies
        the actuator model itself (e.g. the Gymnasium environment).

    Raises
    ------
    TypeError
        If ``controller`` or ``scenario`` is not of its type.

    Notes
    -----
    Every :meth:`step` returns a finite rudder or raises; a step that raises leaves the
    controller as it was (except :attr:`sliding_variable` and :attr:`heading_command`, the
    last evaluated), so a loop that catches the error can hold its last rudder and go on.
    The compiled step is compiled on first use and then loaded from numba's cache:
    :meth:`warmup` before a loop with a deadline. A plain-Python plug-in law runs the same
    step in the interpreter.
    """

    def __init__(
        self, controller: SlidingModeController, scenario: TorpedoScenario, rudder: bool = True
    ) -> None:
        if not isinstance(controller, SlidingModeController):
            raise InputTypeError(
                f"controller: expected a SlidingModeController, got {type(controller).__name__}"
            )
        if not isinstance(scenario, TorpedoScenario):
            raise InputTypeError(
                f"scenario: expected a TorpedoScenario, got {type(scenario).__name__}"
            )
        self.controller = controller
        self.scenario = scenario
        #: The sample time (s).
        self.ts = float(scenario.ts)
        law, baselines, guidance, _, limits = loop_inputs(scenario, controller)
        if not rudder:
            limits = _ideal_rudder()
        self._inputs = HeadingStepInputs(law, baselines, guidance, limits, self.ts)
        self._rudder = bool(rudder)
        self._n_state = law.state0.shape[0]
        self._memory = np.zeros(MEMORY)
        self._measurement = np.empty(6)
        self._queue = np.zeros((int(limits.delay[0]) + 1, 1))
        self._kernel: Any = (
            interpreted(heading_realtime_step, law_terms=controller.plugin_law_terms)
            if controller.has_own_law
            else heading_realtime_step
        )
        self.reset()

    @classmethod
    def from_scenario(
        cls, controller: SlidingModeController, scenario: TorpedoScenario, rudder: bool = True
    ) -> HeadingRealTimeController:
        """The controller of ``simulate(scenario, controller)`` for an outside loop (the class
        docstring's parameters)."""
        return cls(controller, scenario, rudder=rudder)

    def reset(self, heading: float | None = None, state: Sequence[float] | None = None) -> None:
        """Start again: first leg, guidance state 0, the reference models at rest at
        ``heading`` (rad; default the scenario's ``start.psi``, as the simulation), the law's
        state at its initial value (or ``state``, one entry), the rudder at 0, the delay line
        empty.

        Raises
        ------
        ValueError
            If ``heading`` or ``state`` is not finite (the controller is then left as it was).
        """
        if heading is None:
            psi0 = float(self.scenario.start.psi)
        else:
            check_finite("heading", (heading,), ("psi",))
            psi0 = float(heading)
        names = tuple(self.controller.state_names[: self._n_state])
        if state is None:
            c0 = float(self._inputs.law.state0[0]) if self._n_state > 0 else 0.0
        else:
            check_finite("state", state, names)
            c0 = float(state[0]) if self._n_state > 0 else 0.0
        self._memory[:] = 0.0
        self._memory[C0] = c0
        self._memory[PSI_D] = self._memory[AP_PSI_D] = psi0
        self._queue[:] = 0.0
        self._last_t: float | None = None

    def warmup(self) -> None:
        """Load (or compile) the compiled step now; the controller is left as it was."""
        measurement = np.zeros(6)
        measurement[0] = self.scenario.vessel.speed
        self._kernel(self._inputs, measurement, self._memory.copy(), self._queue.copy())

    @property
    def leg(self) -> int:
        """The active leg for the next step (0: first waypoint to the second)."""
        return int(self._memory[LEG])

    @property
    def complete(self) -> bool:
        """True once the active leg is the extension beyond the last waypoint."""
        return bool(path_complete(self._inputs.guidance.waypoints, self.leg))

    @property
    def reference(self) -> tuple[float, float, float]:
        """The reference model's ``(psi_d, r_d, r_d')`` for the next step (rad, rad/s,
        rad/s^2): the scenario's, or the baseline autopilot's own."""
        if self._inputs.law.autopilot == AUTOPILOT_SMC:
            i, j, k = PSI_D, R_D, A_D
        else:
            i, j, k = AP_PSI_D, AP_R_D, AP_A_D
        return float(self._memory[i]), float(self._memory[j]), float(self._memory[k])

    @property
    def state(self) -> tuple[float, ...]:
        """The law's state for the next step (e.g. K-hat_1; empty for a law without one)."""
        return tuple(float(x) for x in self._memory[C0 : C0 + self._n_state])

    @property
    def sliding_variable(self) -> float:
        """The heading surface of the last step (rad/s)."""
        return float(self._memory[S])

    @property
    def heading_command(self) -> float:
        """The guidance's commanded heading of the last step (rad, in ``(-pi, pi]``)."""
        return float(self._memory[PSI_REF])

    @property
    def command(self) -> float:
        """The law's rudder command of the last step before the actuator (rad, the preset's
        sign convention)."""
        return float(self._memory[CMD])

    def servo_rate(self, servo_input: float, position: float) -> float:
        """The servo's equation ``delta_a' = clip((u - delta_a) / T, +-max_rate)`` (rad/s; 0
        for an ideal rudder or ``rudder=False``), for a loop that integrates the servo."""
        tau = float(self._inputs.limits.time_constant[0])
        if tau <= 0.0:
            return 0.0
        return float(servo_rate(servo_input, position, tau, float(self._inputs.limits.rate_max[0])))

    def step(self, t: float, measurement: Sequence[float]) -> float:
        """One sample: the rudder (rad) to hold until the next one.

        For an ideal rudder the angle; for a rudder with a servo the servo's input (the
        outside loop integrates the servo: :meth:`servo_rate`).

        Parameters
        ----------
        t : float
            Time of the sample (s; for the caller's bookkeeping: the controller counts
            samples of ``ts``, e.g. for the rudder's delay).
        measurement : sequence of 6 float
            Measured ``u, v, r, x_n, y_e, psi`` (m/s, m/s, rad/s, m, m, rad). The law reads
            ``v`` (sway-yaw nominal model), ``r`` and ``psi``, the guidance ``x_n, y_e``;
            ``u`` is checked but not used (the nominal model is at the scenario's speed).

        Raises
        ------
        ValueError
            If ``t`` is not finite or goes backwards, or a measurement entry is missing or
            not finite (the message names it); :class:`~auvsmc.errors.NonFiniteControlError`
            if the command or a next state is not finite (a finite measurement beyond what
            the law can act on).
        SingularControlError
            If the command is NaN: the nominal model's input gain is not positive.
        """
        if not (is_number(t) and math.isfinite(t)) or (
            self._last_t is not None and t < self._last_t
        ):
            raise InputError(
                f"t: must be finite and not before the last step (t = {self._last_t}), got {t!r}"
            )
        check_finite("measurement", measurement, MEASUREMENT)
        self._measurement[:] = measurement
        code = self._kernel(self._inputs, self._measurement, self._memory, self._queue)
        if code == STATUS_SINGULAR:
            raise SingularControlError(
                f"t = {t:g}: the nominal model's input gain is not positive (heading.nominal = "
                f"{self.scenario.heading.nominal!r}); no rudder command"
            )
        if code != STATUS_OK:
            raise NonFiniteControlError(
                f"t = {t:g}: the command or the next controller state is not finite at "
                f"measurement {tuple(float(m) for m in measurement)}; the controller is left "
                "as it was"
            )
        self._last_t = float(t)
        return float(self._memory[PREVIOUS])
