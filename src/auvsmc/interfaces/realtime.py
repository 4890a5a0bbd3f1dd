"""One controller sample at a time, for hardware-in-the-loop and embedded fixed-rate loops.

:class:`RealTimeController` runs the very step of the simulation loop
(:func:`auvsmc.sim.kernel.controller_step`: surfaces, singularity check, reaching law, equivalent
control, rudder limits, forward-Euler update of the controller state) on measurements that
come from outside, e.g. a vehicle or another simulator, at a fixed sample time. This module
checks the caller's arguments and reports the step's failures as errors; the compiled step and
what it is given are :mod:`auvsmc.interfaces.realtime_step`'s.

Examples
--------
A fixed-rate loop on the nominal plant, integrated by the caller (here one RK4 step per
sample, rudders held), tracking the paper's reference:

>>> import math
>>> from auvsmc import controller
>>> from auvsmc.model.plant import NO_FORCING, PSI, R, V, Y, plant_derivative
>>> from auvsmc.interfaces.realtime import RealTimeController
>>> rt = RealTimeController(controller("blc"), ts=1e-3)
>>> x, coef = [0.0, 0.0, -math.pi / 6, 0.0, 0.8], rt.coefficients
>>> def f(x, d):
...     return plant_derivative(x[V], x[R], x[PSI], d, coef, 3.0, NO_FORCING)
>>> for k in range(2000):
...     t = k * 1e-3
...     ref = (2 * math.sin(t), 2 * math.cos(t), -2 * math.sin(t),
...            math.sin(t), math.cos(t), -math.sin(t))
...     d = rt.step(t, (x[V], x[R], x[PSI], x[Y]), ref)   # measurement: v, r, psi, y
...     k1 = f(x, d)
...     k2 = f([a + 5e-4 * b for a, b in zip(x, k1)], d)
...     k3 = f([a + 5e-4 * b for a, b in zip(x, k2)], d)
...     k4 = f([a + 1e-3 * b for a, b in zip(x, k3)], d)
...     x = [a + 1e-3 / 6 * (b + 2 * c + 2 * e + g)
...          for a, b, c, e, g in zip(x, k1, k2, k3, k4)]
>>> abs(x[Y] - 2 * math.sin(2.0)) < 0.01     # on track after 2 s
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from auvsmc._jit import interpreted
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import ADAPT_EULER, N_STATE
from auvsmc.control.surfaces import Measured, NominalModel
from auvsmc.errors import InputError, InputTypeError, NonFiniteControlError, SingularControlError
from auvsmc.interfaces.arguments import check_finite, check_pair, check_positive, is_number
from auvsmc.interfaces.realtime_step import (
    CMD_B,
    CMD_S,
    COS_PREV,
    HELD_B,
    HELD_S,
    MEMORY,
    S1,
    S2,
    STATUS_NOT_FINITE,
    StepArrays,
    modelled_drag,
    step_function,
    step_inputs,
)
from auvsmc.model.actuators import RudderLimits, servo_rate
from auvsmc.model.coefficients import (
    CoefficientSource,
    HydrodynamicCoefficients,
    PlantCoefficients,
    plant_coefficients,
)
from auvsmc.model.drag import CrossFlowDrag
from auvsmc.model.plant import PAPER_SPEC, at_surge_speed
from auvsmc.model.scenario import Scenario
from auvsmc.model.units import thruster_fold
from auvsmc.sim.kernel import STATUS_OK, STATUS_SINGULAR_COS

__all__ = ["NonFiniteControlError", "RealTimeController", "SingularControlError"]


# The reference's entries, in order: each output's desired value and two derivatives.
_REFERENCE_NAMES = tuple(
    f"{PAPER_SPEC.desired(o)}{d}" for o in PAPER_SPEC.outputs for d in ("", "'", "''")
)


# In the interpreter: a step's few multiplications, no compilation on a loop's first speed.
_AT_SURGE_SPEED = interpreted(at_surge_speed)


class RealTimeController:
    """A controller stepped by an outside fixed-rate loop.

    Parameters
    ----------
    controller : SlidingModeController
        Any controller of :func:`auvsmc.controller` (or a plain-Python plug-in, slower).
    ts : float
        Sample time of the loop (> 0); the controller state (e.g. Khat) moves by forward Euler
        over it.
    coefficients : {"printed", "table1"} or PlantCoefficients or HydrodynamicCoefficients
        The controller's model of the vehicle (its nominal A, B), in any form a
        :class:`~auvsmc.model.scenario.Scenario` takes (:func:`auvsmc.plant_coefficients`).
    surge_speed : float
        Surge speed u (> 0): the controller's model is at this speed unless a :meth:`step`
        gives the measured one.
    max_angle, max_rate : (float, float)
        Rudder limits (rad, rad per unit time); ``inf``: none. Ignored if ``rudders`` is given.
    singular_tol : float
        ``step`` raises :class:`SingularControlError` when ``|cos psi| <`` this; in (0, 1).
    rudders : RudderLimits, optional
        The rudders' actuator model (SPEC §9), e.g. a scenario's ``rudders``. The controller
        applies quantisation, dead band, delay and saturation to the law's command; an ideal
        rudder (``time_constant = 0``) is also rate-limited here, whereas a servo
        (``time_constant > 0``) belongs to the outside loop: ``step`` then returns the servo
        input ``u_k``, and :meth:`servo_rate` gives the servo's equation to integrate.
    drag : CrossFlowDrag, optional
        The hull's cross-flow drag (SPEC §10a), e.g. a scenario's ``drag``. With
        ``controller="nominal"`` (and ``scale > 0``) the equivalent control includes the
        nominal drag ``scale M^-1 [Y_cf, N_cf]`` at the measured ``v, r`` (normalized
        accelerations), exactly as the simulation's controller does; with ``"unmodelled"``
        (the default) or None the controller keeps eq. (18) and its commands are those
        without drag, bit for bit. ``M`` is that of ``coefficients`` when they are a
        :class:`~auvsmc.model.coefficients.HydrodynamicCoefficients` set, else Table 1's, as
        in a scenario. The drag on the vehicle itself is the outside loop's plant.
    thrusters : tuple of int, optional
        The inputs (0 stern, 1 bow) that are tunnel thrusters, whose column of B in
        ``coefficients`` is over ``surge_speed²`` (SPEC §10c, as a scenario's
        ``plant_coefficients`` are): at a measured speed ``u`` the controller moves it to
        ``u²`` so that the thruster's force stays independent of the speed.

    Raises
    ------
    ValueError
        If an argument is out of its range (the message names it and the range): ``ts`` and
        ``surge_speed`` finite numbers > 0 (not a bool), ``singular_tol`` in (0, 1) (a
        tolerance of 1 or more makes every step singular), the limits two numbers > 0.
    TypeError
        If ``controller``, ``rudders`` or ``drag`` is not of its type.

    Notes
    -----
    Every :meth:`step` either returns finite rudders or raises: the controller never hands a
    NaN to the rudders, and it has no status flag to poll. A non-finite or wrong-length
    measurement, reference, ``reset`` state or ``hold`` angle is a ``ValueError`` naming the
    entry; finite inputs that the law cannot act on (the command or the next controller state
    overflows, e.g. a measurement of 1e308) raise :class:`NonFiniteControlError` (a
    ``ValueError``), and a singular heading :class:`SingularControlError`. A step that raises
    leaves the controller as it was, so a loop that catches the error can hold its last
    rudders, or stop, and go on with the next sample.

    The compiled step is loaded from numba's on-disk cache on first use, which takes about
    0.2 s: call :meth:`warmup` before a loop with a deadline. A drag the controller models
    has a compiled step of its own, compiled once on its first use (about 4 s, measured) and
    then loaded from the cache (about 1 s).
    """

    def __init__(
        self,
        controller: SlidingModeController,
        ts: float,
        coefficients: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients = "printed",
        surge_speed: float = 3.0,
        max_angle: tuple[float, float] = (math.inf, math.inf),
        max_rate: tuple[float, float] = (math.inf, math.inf),
        singular_tol: float = 1e-3,
        rudders: RudderLimits | None = None,
        drag: CrossFlowDrag | None = None,
        thrusters: tuple[int, ...] = (),
    ) -> None:
        if not isinstance(controller, SlidingModeController):
            raise InputTypeError(
                f"controller: expected a SlidingModeController, got {type(controller).__name__}"
            )
        check_positive("ts", ts)
        check_positive("surge_speed", surge_speed)
        if not (is_number(singular_tol) and 0 < singular_tol < 1):
            raise InputError(
                "singular_tol: must be a number in (0, 1) (|cos psi| is at most 1: a larger "
                f"tolerance makes every step singular), got {singular_tol!r}"
            )
        if rudders is None:
            check_pair("max_angle", max_angle)
            check_pair("max_rate", max_rate)
            rudders = RudderLimits(max_angle=max_angle, max_rate=max_rate)
        elif not isinstance(rudders, RudderLimits):
            raise InputTypeError(f"rudders: expected a RudderLimits, got {type(rudders).__name__}")
        if not (drag is None or isinstance(drag, CrossFlowDrag)):
            # A dict or a scale alone would otherwise fail deep in the packing, or not at all.
            raise InputTypeError(
                f"drag: expected a CrossFlowDrag or None, got {type(drag).__name__}"
            )
        if controller.adaptation_mode != ADAPT_EULER:
            raise InputError(
                "controller.adaptation: a real-time loop integrates the controller "
                "state by forward Euler at ts; use adaptation='euler'"
            )
        self.controller = controller
        self.ts = float(ts)
        #: The rudders' actuator model.
        self.rudders = rudders
        #: The nominal coefficients as a tuple (a11 ... b22), for a caller's plant model.
        self.coefficients = plant_coefficients(coefficients).as_tuple()
        self._tol = float(singular_tol)
        self._n_state = len(controller.state_names)
        if self._n_state > N_STATE:
            raise InputError(f"controller: at most {N_STATE} state entries")
        #: The cross-flow drag (None: none); the controller models it if it says so.
        self.drag = drag
        self._ctrl = step_inputs(
            controller, self.ts, coefficients, surge_speed, singular_tol, rudders, drag
        )
        if not (isinstance(thrusters, tuple) and set(thrusters) <= {0, 1}):
            raise InputError(f"thrusters: a tuple of input indices 0 and 1, got {thrusters!r}")
        #: What a measured surge speed moves (:func:`~auvsmc.model.plant.at_surge_speed`).
        self._fold = thruster_fold(thrusters, float(surge_speed))
        #: A scenario with a speed profile needs the measured speed at every step.
        self._needs_speed = False
        self._measurement = np.empty(4)
        self._ref = np.empty(6)
        self._memory = np.zeros(MEMORY)
        # The delay line: a ring buffer one row longer than the longest delay.
        self._queue = np.zeros((max(rudders.delay) + 1, 2))
        self._kernel: Any = step_function(controller)
        self.reset()

    @classmethod
    def from_scenario(
        cls, controller: SlidingModeController, scenario: Scenario, rudders: bool = True
    ) -> RealTimeController:
        """The controller of ``simulate(scenario, controller)`` for an outside loop: the
        scenario's sample time, nominal model and surge speed in its units (SPEC §10b: SI for
        an SI vehicle), singularity tolerance, rudders and drag as the simulation packs them.
        ``rudders=False``: ideal rudders, for a loop that applies the actuator model itself.

        Examples
        --------
        >>> from auvsmc import controller, paper_scenario
        >>> sc = paper_scenario(vehicle={"units": "SI", "length": 1.6, "speed": 1.5})
        >>> rt = RealTimeController.from_scenario(controller("blc"), sc)
        >>> rt.ts, round(rt.coefficients[0], 4)          # s; a11 / L in 1/m
        (0.001, -0.9235)
        """
        if not isinstance(scenario, Scenario):
            raise InputTypeError(f"scenario: expected a Scenario, got {type(scenario).__name__}")
        rt = cls(
            controller,
            ts=scenario.ts,
            coefficients=scenario.plant_coefficients,
            surge_speed=scenario.surge_speed,
            singular_tol=scenario.singular_tol,
            rudders=scenario.rudders if rudders else None,
            thrusters=scenario.vehicle.thrusters,
        )
        # u(t) of a profile is the vehicle's to measure: each step must give it (SPEC §10c).
        rt._needs_speed = bool(scenario.surge_profile)
        # The drag as the scenario packs it (its hull, mass matrix and units), not re-packed
        # from the matrices, which carry no mass matrix.
        rt.drag = scenario.drag
        rt._ctrl = rt._ctrl._replace(drag=modelled_drag(scenario.packed.drag))
        return rt

    def reset(self, state: Sequence[float] | None = None) -> None:
        """Start again: controller state at its initial value (or ``state``), rudders at rest,
        the delay line empty.

        Raises
        ------
        ValueError
            If ``state`` has not one finite number per state entry (the controller is then
            left as it was).
        """
        if state is None:
            initial = np.asarray(self.controller.initial_state(), dtype=np.float64)
        else:
            check_finite("state", state, tuple(self.controller.state_names))
            initial = np.asarray(state, dtype=np.float64)
        self._memory[:] = 0.0
        self._memory[: self._n_state] = initial
        self._memory[COS_PREV] = 0.0  # sign of cos psi unknown before the first sample
        self._queue[:] = 0.0
        self._last_t: float | None = None

    def warmup(self) -> None:
        """Load (or compile) the compiled step now, so that the first :meth:`step` of a loop
        with a deadline runs at full speed; the controller's state is left as it was.

        Examples
        --------
        >>> from auvsmc import controller
        >>> rt = RealTimeController(controller("asmc"), ts=1e-3)
        >>> rt.warmup()
        >>> rt.state
        (0.0, 0.0)
        """
        memory, queue = self._memory.copy(), self._queue.copy()
        self._kernel(self._ctrl, StepArrays(np.zeros(4), np.zeros(6), memory, queue))

    @property
    def compiled(self) -> bool:
        """True once the step runs as machine code (built-in laws, after :meth:`warmup` or a
        first :meth:`step`); a plain-Python law never does."""
        kernel = self._kernel
        return hasattr(kernel, "signatures") and len(kernel.signatures) > 0

    def hold(self, delta_s: float, delta_b: float) -> None:
        """Tell the controller the rudder angles actually applied (e.g. limited by the
        actuator): the rate limit of an ideal rudder's next step starts from them.

        Raises
        ------
        ValueError
            If an angle is not a finite number.
        """
        check_finite("hold", (delta_s, delta_b), PAPER_SPEC.inputs)
        self._memory[HELD_S] = delta_s
        self._memory[HELD_B] = delta_b

    @property
    def state(self) -> tuple[float, ...]:
        """The controller state (e.g. Khat) for the next step."""
        return tuple(float(x) for x in self._memory[: self._n_state])

    @property
    def sliding_variables(self) -> tuple[float, float]:
        """``(s1, s2)`` of the last step."""
        return float(self._memory[S1]), float(self._memory[S2])

    @property
    def command(self) -> tuple[float, float]:
        """The law's command ``(delta_c_s, delta_c_b)`` of the last step, before the actuator."""
        return float(self._memory[CMD_S]), float(self._memory[CMD_B])

    def servo_rate(
        self, servo_input: Sequence[float], position: Sequence[float]
    ) -> tuple[float, float]:
        """The servos' equation, ``delta_a' = clip((u - delta_a) / T, -max_rate, max_rate)``
        per rudder (0 for an ideal rudder), for an outside loop that integrates the servo
        positions with its plant (SPEC §9).

        Parameters
        ----------
        servo_input : (float, float)
            The held input ``u_k`` returned by :meth:`step`.
        position : (float, float)
            The servo positions ``delta_a`` at the time of evaluation.
        """
        out = []
        for i in range(2):
            tau = self.rudders.time_constant[i]
            out.append(
                servo_rate(servo_input[i], position[i], tau, self.rudders.max_rate[i])
                if tau > 0.0
                else 0.0
            )
        return out[0], out[1]

    def _at_speed(self, surge_speed: float | None) -> None:
        # The nominal model at the measured speed (SPEC §10c): A_n u and B_n u² are formed in
        # the step from u; a thruster's column of B moves with it (at_surge_speed).
        if surge_speed is None:
            if self._needs_speed:
                raise InputError(
                    "surge_speed: the scenario's u follows surge_profile; give the measured "
                    "surge speed at every step"
                )
            return
        check_positive("surge_speed", surge_speed)
        u = float(surge_speed)
        if u != self._ctrl.nominal.u:
            coef = _AT_SURGE_SPEED(self.coefficients, self._fold, u)
            self._ctrl = self._ctrl._replace(nominal=NominalModel(coef, u))

    def step(
        self,
        t: float,
        measurement: Sequence[float],
        reference: Sequence[float],
        surge_speed: float | None = None,
    ) -> tuple[float, float]:
        """One sample: what to hold until the next one.

        For an ideal rudder the rudder angle ``delta``; for a rudder with a servo the servo
        input ``u_k`` (the outside loop integrates the servo, see :meth:`servo_rate`).

        Parameters
        ----------
        t : float
            Time of the sample (for the caller's bookkeeping; the law is time-invariant).
        measurement : sequence of 4 float
            Measured ``v, r, psi, y``.
        reference : sequence of 6 float
            ``y_d, y_d', y_d'', psi_d, psi_d', psi_d''``.
        surge_speed : float, optional
            The measured surge speed u (> 0) at this sample: the controller inverts its
            model at it (SPEC §10c), as the simulation's does at u(t_k). None: the speed of
            the last step that gave one, else the constructor's; a controller built from a
            scenario whose speed follows ``surge_profile`` needs it at every step.

        Raises
        ------
        SingularControlError
            If ``|cos psi| < singular_tol`` or the heading crossed +-pi/2 since the last step.
        NonFiniteControlError
            If the command, the held rudders or the next controller state is not finite
            (finite inputs beyond what the law can act on, e.g. a measurement of 1e308).
        ValueError
            If ``t`` is not finite or goes backwards, or a measurement or reference entry is
            not finite (a NaN from a sensor would otherwise give NaN rudders silently).

        A step that raises leaves the controller's state as it was.
        """
        if not (is_number(t) and math.isfinite(t)) or (
            self._last_t is not None and t < self._last_t
        ):
            raise InputError(
                f"t: must be finite and not before the last step (t = {self._last_t}), got {t}"
            )
        check_finite("measurement", measurement, Measured._fields)
        check_finite("reference", reference, _REFERENCE_NAMES)
        self._at_speed(surge_speed)
        self._measurement[:] = measurement
        self._ref[:] = reference
        arrays = StepArrays(self._measurement, self._ref, self._memory, self._queue)
        code = self._kernel(self._ctrl, arrays)
        if code == STATUS_NOT_FINITE:
            raise NonFiniteControlError(
                f"t = {t:g}: the command or the next controller state is not finite at "
                f"measurement (v, r, psi, y) = {tuple(measurement)} and controller state "
                f"{self.state}: the measurement, the reference or the state (reset) is beyond "
                "what the law can act on; the controller is left as it was"
            )
        if code != STATUS_OK:
            reason = (
                f"|cos psi| < {self._tol:g}"
                if code == STATUS_SINGULAR_COS
                else "the heading crossed +-pi/2 since the last step"
            )
            raise SingularControlError(
                f"t = {t:g}: B_n (eq. 18) is singular at psi = {self._measurement[2]:.6g} "
                f"({reason})"
            )
        self._last_t = float(t)
        return float(self._memory[HELD_S]), float(self._memory[HELD_B])
