"""The paper family's plant stepped one controller sample at a time: :class:`PaperEpisode`.

What the Gymnasium environment (:mod:`auvsmc.interfaces.envs`) drives for the paper's
vehicle: the command goes through the scenario's rudder model (SPEC §9) and is held for ``Ts``
while the plant (with its parameter variation, disturbances and current) is integrated by the
simulation's own sample step, :func:`auvsmc.sim.kernel.integrate_sample`, without a controller.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.surfaces import Measured, ReferenceSample, sliding_variables
from auvsmc.model.inputs import TABLE_U
from auvsmc.model.plant import PSI, X_N, R, V, Y
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import Episode
from auvsmc.sim.kernel import (
    LimitInputs,
    NominalInputs,
    SampleSetup,
    TimeInputs,
    actuator_step,
    integrate_sample,
    measure,
    plant_only,
    servo_model,
)
from auvsmc.sim.paper_engine import kernel_limits, measurement_noise

__all__ = ["PaperEpisode"]

# The loop's measurement model (state + noise), on the episode's arrays.
_measure = interpreted(measure)


@jit
def _rudders_and_plant(
    times: TimeInputs,
    k: int,
    x: NDArray[np.float64],
    command: tuple[float, float],
    plant: NominalInputs,
    limits: LimitInputs,
    queue: NDArray[np.float64],
    held: NDArray[np.float64],
) -> None:
    # The simulation's own sample: the rudders' actuator model on the command (held: the last
    # held values, updated in place), then its sample step (integrate_sample) without a
    # controller: no controller state, so the stages need no measurement noise. x holds the
    # plant state and the servo positions, updated in place.
    held_s, held_b, _, _, _, _ = actuator_step(
        command, k, queue, limits, (held[0], held[1]), (x[5], x[6]), times.ts
    )
    held[0], held[1] = held_s, held_b
    z = (x[V], x[R], x[PSI], x[X_N], x[Y], 0.0, 0.0, x[5], x[6])
    no_noise = (0.0, 0.0, 0.0, 0.0, 0.0)
    servo = servo_model(limits.time_constant, limits.rate_max)
    n_sub = times.n_sub
    setup = SampleSetup(times, times.ts / n_sub, servo, plant.drag)
    z = integrate_sample(setup, k * 2 * n_sub, z, (held_s, held_b), no_noise, plant_only())
    for i in range(5):
        x[i] = z[i]
    x[5], x[6] = z[7], z[8]


class PaperEpisode(Episode):
    """One episode of the paper's vehicle on ``scenario``, its noise drawn from ``sequence``
    as :func:`auvsmc.simulate` draws it."""

    def __init__(self, scenario: Scenario, sequence: np.random.SeedSequence) -> None:
        self.scenario = scenario
        self._packed = p = scenario.packed
        self._limits = kernel_limits(p)
        self._noise = measurement_noise(p, sequence)
        # The plant state and the servo positions; the held rudders; the delay line.
        self._x = np.zeros(7)
        self._x[:5] = p.x0
        self._held = np.zeros(2)
        self._queue = np.zeros((max(scenario.rudders.delay) + 1, 2))
        self._times = TimeInputs(p.table, p.ref_table, self._noise, p.ts, p.n_sub)
        # The drag (the coefficients and start are not read here; u(t) is in the tables).
        self._plant = NominalInputs(p.coef_nominal, p.x0, p.drag, p.thruster_fold)
        self.k = 0

    @property
    def state(self) -> NDArray[np.float64]:  # type: ignore[override]
        """The plant state ``[v, r, psi, x_n, y]`` (a view)."""
        return self._x[:5]

    @property
    def rudders(self) -> NDArray[np.float64]:  # type: ignore[override]
        """The rudder positions: a servo's position, else the angle held over the sample."""
        servo = self.scenario.rudders.time_constant
        s = self._x[5] if servo[0] > 0.0 else self._held[0]
        b = self._x[6] if servo[1] > 0.0 else self._held[1]
        return np.array([s, b])

    @property
    def done(self) -> bool:
        return self.k >= self._packed.n_samples - 1

    def reference(self) -> ReferenceSample:
        r = self._packed.ref_grid[self.k]
        return (float(r[0]), float(r[1]), float(r[2]), float(r[3]), float(r[4]), float(r[5]))

    def step(self, command: NDArray[np.float64]) -> None:
        cmd = (float(command[0]), float(command[1]))
        _rudders_and_plant(
            self._times, self.k, self._x, cmd, self._plant, self._limits, self._queue, self._held
        )
        self.k += 1

    def observe(self, lam: tuple[float, ...]) -> NDArray[np.float64]:
        n = self._noise[self.k]
        v, r, psi, y = (float(m) for m in _measure(self._x, n))
        ref = self.reference()
        u = float(self._packed.table[self.k * 2 * self._packed.n_sub, TABLE_U])  # u(t_k)
        s1, s2, _ = sliding_variables(Measured(v, r, psi, y), ref, (lam[0], lam[1]), u)
        return np.array([y - ref[0], psi - ref[3], s1, s2, v, r, psi, self._x[X_N] + n[X_N], y])
