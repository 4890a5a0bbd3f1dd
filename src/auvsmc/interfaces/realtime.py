"""One controller sample at a time, for hardware-in-the-loop and embedded fixed-rate loops.

:class:`RealTimeController` runs the very step of the simulation loop
(:func:`auvsmc.sim.kernel.controller_step`: surfaces, singularity check, reaching law, equivalent
control, rudder limits, forward-Euler update of the controller state) on measurements that
come from outside, e.g. a vehicle or another simulator, at a fixed sample time.

Examples
--------
A fixed-rate loop on the nominal plant, integrated by the caller (here one RK4 step per
sample, rudders held), tracking the paper's reference:

>>> import math
>>> from auvsmc import controller
>>> from auvsmc.model.plant import plant_derivative
>>> from auvsmc.interfaces.realtime import RealTimeController
>>> rt = RealTimeController(controller("blc"), ts=1e-3)
>>> x, coef = [0.0, 0.0, -math.pi / 6, 0.0, 0.8], rt.coefficients
>>> def f(x, d):
...     return plant_derivative(x[0], x[1], x[2], d[0], d[1], coef, 3.0, 0.0, 0.0, 0.0, 0.0)
>>> for k in range(2000):
...     t = k * 1e-3
...     ref = (2 * math.sin(t), 2 * math.cos(t), -2 * math.sin(t),
...            math.sin(t), math.cos(t), -math.sin(t))
...     d = rt.step(t, (x[0], x[1], x[2], x[4]), ref)   # measurement: v, r, psi, y
...     k1 = f(x, d)
...     k2 = f([a + 5e-4 * b for a, b in zip(x, k1)], d)
...     k3 = f([a + 5e-4 * b for a, b in zip(x, k2)], d)
...     k4 = f([a + 1e-3 * b for a, b in zip(x, k3)], d)
...     x = [a + 1e-3 / 6 * (b + 2 * c + 2 * e + g)
...          for a, b, c, e, g in zip(x, k1, k2, k3, k4)]
>>> abs(x[4] - 2 * math.sin(2.0)) < 0.01     # on track after 2 s
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import ADAPT_EULER, LAW_NONE, N_STATE
from auvsmc.model.coefficients import CoefficientSource, PlantCoefficients, plant_coefficients
from auvsmc.sim.kernel import (
    STATUS_OK,
    STATUS_SINGULAR_COS,
    StageLaw,
    controller_step,
    nominal_tuple,
    params_tuple,
)

__all__ = ["RealTimeController", "SingularControlError"]


class SingularControlError(RuntimeError):
    """B_n of eq. (18) cannot be inverted at this measurement (|cos psi| too small)."""


@jit
def _step(
    law: int,
    p_array: NDArray[np.float64],
    lam: NDArray[np.float64],
    nominal_array: NDArray[np.float64],
    u: float,
    measurement: NDArray[np.float64],
    ref_array: NDArray[np.float64],
    limits: NDArray[np.float64],
    ts: float,
    singular_tol: float,
    n_state: int,
    memory: NDArray[np.float64],
) -> int:
    # memory = [c0, c1, delta_s, delta_b, cos_prev, s1, s2]: updated in place, nothing allocated.
    stage_law = StageLaw(law, params_tuple(p_array), 0, lam[0], lam[1])
    ref = (ref_array[0], ref_array[1], ref_array[2], ref_array[3], ref_array[4], ref_array[5])
    code, s1, s2, delta_s, delta_b, rate0, rate1, cos_m = controller_step(
        stage_law,
        nominal_tuple(nominal_array),
        u,
        (measurement[0], measurement[1], measurement[2], measurement[3]),
        ref,
        memory[0],
        memory[1],
        (memory[2], memory[3]),
        (limits[0], limits[1], limits[2], limits[3]),
        ts,
        singular_tol,
        memory[4],
    )
    memory[5] = s1
    memory[6] = s2
    if code != STATUS_OK:
        return code
    memory[2] = delta_s
    memory[3] = delta_b
    memory[4] = cos_m
    if n_state > 0:
        memory[0] += ts * rate0
    if n_state > 1:
        memory[1] += ts * rate1
    return code


class RealTimeController:
    """A controller stepped by an outside fixed-rate loop.

    Parameters
    ----------
    controller : SlidingModeController
        Any controller of :func:`auvsmc.controller` (or a plain-Python plug-in, slower).
    ts : float
        Sample time of the loop (> 0); the controller state (e.g. Khat) moves by forward Euler
        over it.
    coefficients : {"printed", "table1"} or PlantCoefficients
        The controller's model of the vehicle (its nominal A, B).
    surge_speed : float
        Surge speed u (> 0).
    max_angle, max_rate : (float, float)
        Rudder limits (rad, rad per unit time); ``inf``: none.
    singular_tol : float
        ``step`` raises :class:`SingularControlError` when ``|cos psi| <`` this.
    """

    def __init__(
        self,
        controller: SlidingModeController,
        ts: float,
        coefficients: CoefficientSource | PlantCoefficients = "printed",
        surge_speed: float = 3.0,
        max_angle: tuple[float, float] = (math.inf, math.inf),
        max_rate: tuple[float, float] = (math.inf, math.inf),
        singular_tol: float = 1e-3,
    ) -> None:
        if not isinstance(controller, SlidingModeController):
            raise TypeError(
                f"controller: expected a SlidingModeController, got {type(controller).__name__}"
            )
        for name, value in (
            ("ts", ts),
            ("surge_speed", surge_speed),
            ("singular_tol", singular_tol),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        for name, pair in (("max_angle", max_angle), ("max_rate", max_rate)):
            if len(pair) != 2 or not all(v > 0 for v in pair):
                raise ValueError(f"{name}: must be two numbers > 0 (inf: no limit), got {pair!r}")
        if controller.adaptation_mode != ADAPT_EULER:
            raise ValueError(
                "controller.adaptation: a real-time loop integrates the controller "
                "state by forward Euler at ts; use adaptation='euler'"
            )
        self.controller = controller
        self.ts = float(ts)
        plant = (
            coefficients
            if isinstance(coefficients, PlantCoefficients)
            else plant_coefficients(coefficients)
        )
        #: The nominal coefficients as a tuple (a11 ... b22), for a caller's plant model.
        self.coefficients = tuple(float(c) for c in plant.as_array())
        self._nominal = plant.as_array()
        self._u = float(surge_speed)
        self._lam = np.asarray(controller.lam, dtype=np.float64)
        self._params = controller.padded_parameters()
        self._limits = np.array([*max_angle, *max_rate], dtype=np.float64)
        self._tol = float(singular_tol)
        self._n_state = len(controller.state_names)
        if self._n_state > N_STATE:
            raise ValueError(f"controller: at most {N_STATE} state entries")
        self._measurement = np.empty(4)
        self._ref = np.empty(6)
        self._memory = np.zeros(7)
        self._kernel: Any = _step
        self._law = LAW_NONE if controller.law_id is None else controller.law_id
        if controller.has_own_law:
            self._kernel = interpreted(_step, law_terms=controller.plugin_law_terms)
        self.reset()

    def reset(self, state: Sequence[float] | None = None) -> None:
        """Start again: controller state at its initial value (or ``state``), rudders at rest."""
        initial = self.controller.initial_state() if state is None else np.asarray(state)
        if len(initial) != self._n_state:
            raise ValueError(
                f"state: needs {self._n_state} entries "
                f"({', '.join(self.controller.state_names) or 'none'})"
            )
        self._memory[:] = 0.0
        self._memory[: self._n_state] = initial
        self._memory[4] = 0.0  # sign of cos psi unknown before the first sample

    def hold(self, delta_s: float, delta_b: float) -> None:
        """Tell the controller the rudder angles actually applied (e.g. limited by the
        actuator): the rate limit of the next step starts from them."""
        self._memory[2] = delta_s
        self._memory[3] = delta_b

    @property
    def state(self) -> tuple[float, ...]:
        """The controller state (e.g. Khat) for the next step."""
        return tuple(float(x) for x in self._memory[: self._n_state])

    @property
    def sliding_variables(self) -> tuple[float, float]:
        """``(s1, s2)`` of the last step."""
        return float(self._memory[5]), float(self._memory[6])

    def step(
        self, t: float, measurement: Sequence[float], reference: Sequence[float]
    ) -> tuple[float, float]:
        """One sample: rudder angles ``(delta_s, delta_b)`` to hold until the next one.

        Parameters
        ----------
        t : float
            Time of the sample (for the caller's bookkeeping; the law is time-invariant).
        measurement : sequence of 4 float
            Measured ``v, r, psi, y``.
        reference : sequence of 6 float
            ``y_d, y_d', y_d'', psi_d, psi_d', psi_d''``.

        Raises
        ------
        SingularControlError
            If ``|cos psi| < singular_tol`` or the heading crossed +-pi/2 since the last step.
        """
        self._measurement[:] = measurement
        self._ref[:] = reference
        code = self._kernel(
            self._law,
            self._params,
            self._lam,
            self._nominal,
            self._u,
            self._measurement,
            self._ref,
            self._limits,
            self.ts,
            self._tol,
            self._n_state,
            self._memory,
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
        return float(self._memory[2]), float(self._memory[3])
