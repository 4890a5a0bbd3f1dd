"""The torpedo family's plant stepped one controller sample at a time: :class:`TorpedoEpisode`.

What the Gymnasium environment (:mod:`auvsmc.interfaces.envs`) drives for a one-rudder
torpedo AUV (SPEC §11). Owns the episode's state between samples (plant, servo, guidance,
reference model, rudder delay line) and :func:`episode_sample`, one sample of the family's
closed loop ``auvsmc.sim.torpedo_kernel.torpedo_loop`` without its heading controller:
the same guidance (:func:`~auvsmc.control.guidance.guidance_step` on the measured position),
the same rudder chain (:func:`~auvsmc.sim.rudders.one_rudder`), the same reference model
(:func:`~auvsmc.control.guidance.reference_model_step`) and the same RK4 steps
(``auvsmc.sim.torpedo_kernel.rk4_step``), in the loop's order; the scenario is packed
by the loop's own ``auvsmc.sim.torpedo_inputs.loop_inputs`` and its noise drawn by
``auvsmc.sim.torpedo_inputs.torpedo_noise``. Fed the built-in law's command, an episode
reproduces :func:`auvsmc.simulate` (tested to 1e-9).

The command is the rudder angle (rad) in the preset's own sign convention, the one the
plant and ``simulate``'s ``delta`` use: a positive angle turns REMUS 100 to starboard and the
NPS AUV II to port (``vessel.rudder_sign``; the heading controllers work in steering
coordinates and multiply by that sign).

The reference (:meth:`TorpedoEpisode.reference`) is ``(psi_d, r_d, r_d')`` of the
scenario's third-order reference model (``[guidance] omega_n, zeta, r_max``) fed by the
guidance: what ``heading.autopilot = "smc"`` tracks. The baseline autopilots
(``"integral-smc"``, ``"mss-pid"``) run a reference model of their own inside the
controller (:class:`~auvsmc.control.heading.AutopilotState`); a policy that imitates them
keeps that state itself.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.controllers import controller
from auvsmc.control.guidance import wrap_angle
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.families import Episode
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.rudders import one_rudder
from auvsmc.sim.torpedo_inputs import loop_inputs, torpedo_noise
from auvsmc.sim.torpedo_kernel import (
    Guidance,
    State7,
    TorpedoPlant,
    guide,
    next_reference,
    rk4_step,
)

__all__ = ["EpisodeMemory", "TorpedoEpisode", "TorpedoStepInputs", "episode_sample"]

# A few float operations per observation: in the interpreter, no compilation.
_wrap = interpreted(wrap_angle)


class TorpedoStepInputs(NamedTuple):
    """What one sample needs of the scenario: fixed over an episode."""

    guidance: Guidance
    plant: TorpedoPlant
    limits: LimitInputs
    #: Sample time (s) and RK4 steps per sample.
    ts: float
    n_sub: int


class EpisodeMemory(NamedTuple):
    """The episode's state at a sample ``t_k``, as the loop carries it."""

    #: ``u, v, r, x_n, y_e, psi`` and the servo position (rad; 0 for an ideal rudder).
    x: State7
    #: Active leg and the guidance law's state (ILOS ``y_int`` in m s, ALOS ``beta_hat`` in rad).
    leg: int
    g_state: float
    #: The reference model's ``(psi_d, r_d, r_d')`` (rad, rad/s, rad/s^2).
    ref: tuple[float, float, float]
    #: The rudder held over the last sample (rad): where an ideal rudder's rate limit starts.
    previous: float


@jit
def episode_sample(
    inputs: TorpedoStepInputs,
    memory: EpisodeMemory,
    command: float,
    k: int,
    noise: NDArray[np.float64],
    queue: NDArray[np.float64],
) -> tuple[EpisodeMemory, float, float]:
    """One sample of the torpedo loop with the rudder ``command`` instead of the controller's.

    Parameters
    ----------
    inputs : TorpedoStepInputs
        The packed scenario.
    memory : EpisodeMemory
        The state at ``t_k``.
    command : float
        Rudder command (rad, the preset's sign convention), before the actuator model.
    k : int
        Sample index (the delay line's row).
    noise : ndarray, shape (4,)
        The measurement noise at ``t_k`` on ``r, psi, x_n, y_e`` (rad/s, rad, m, m): the
        guidance reads the measured position.
    queue : ndarray
        The rudder's delay line (rows x 1), written at row ``k mod rows``.

    Returns
    -------
    (memory, held, position) : (EpisodeMemory, float, float)
        The state at ``t_{k+1}``, the rudder held over the sample (rad; a servo's input) and
        the rudder's position at ``t_{k+1}`` (rad: the servo's, else the held angle).
    """
    guidance, plant, limits, ts, n_sub = inputs
    x = memory.x
    north, east = x[3] + noise[2], x[4] + noise[3]
    psi_target, g_rate, next_leg = guide(guidance, memory.leg, north, east, memory.g_state)
    held, _, _ = one_rudder(command, k, queue, 0, limits, memory.previous, x[6], ts)
    ref = next_reference(guidance, memory.ref, psi_target, ts)
    h = ts / n_sub
    for _ in range(n_sub):
        x = rk4_step(x, held, plant, h)
    position = x[6] if plant.time_constant > 0.0 else held
    return EpisodeMemory(x, next_leg, memory.g_state + ts * g_rate, ref, held), held, position


class TorpedoEpisode(Episode):
    """One episode of a torpedo AUV on ``scenario``, its noise drawn from ``sequence`` as
    :func:`auvsmc.simulate` draws it (module docstring: the command's sign, the reference).

    Parameters
    ----------
    scenario : TorpedoScenario
        The run: preset, guidance, rudder, current, noise, sampling.
    sequence : numpy.random.SeedSequence
        The noise's seed sequence (``SeedSequence(seed)`` for ``simulate(..., seed=seed)``).

    Attributes
    ----------
    k : int
        Index of the current sample ``t_k = k Ts``.
    held : float
        The rudder held over the last step (rad; a servo's input; 0 before the first).
    """

    def __init__(self, scenario: TorpedoScenario, sequence: np.random.SeedSequence) -> None:
        self.scenario = scenario
        # The loop's packing; its heading-law part is not used here (the command comes from
        # outside), so any built-in controller will do for it.
        _, _, guidance, plant, limits = loop_inputs(scenario, controller("blc"))
        self._inputs = TorpedoStepInputs(guidance, plant, limits, scenario.ts, scenario.n_sub)
        self._noise = torpedo_noise(scenario, sequence)
        x0 = plant.x0
        psi0 = float(x0[5])
        self._memory = EpisodeMemory(
            (float(x0[0]), float(x0[1]), float(x0[2]), float(x0[3]), float(x0[4]), psi0, 0.0),
            0,
            0.0,
            (psi0, 0.0, 0.0),
            0.0,
        )
        self._queue = np.zeros((scenario.rudder.delay + 1, 1))
        self._position = 0.0
        self.held = 0.0
        self.k = 0

    @property
    def state(self) -> NDArray[np.float64]:  # type: ignore[override]
        """The plant state ``[u, v, r, x_n, y_e, psi]`` (m/s, m/s, rad/s, m, m, rad)."""
        return np.array(self._memory.x[:6])

    @property
    def rudders(self) -> NDArray[np.float64]:  # type: ignore[override]
        """The rudder position (rad): a servo's position, else the angle held over the last
        sample (``[0]`` before the first step)."""
        return np.array([self._position])

    @property
    def leg(self) -> int:
        """The active leg at the current sample (0: first waypoint to the second)."""
        return self._memory.leg

    @property
    def done(self) -> bool:
        return self.k >= self.scenario.n_samples - 1

    def reference(self) -> tuple[float, float, float]:
        """``(psi_d, r_d, r_d')`` at the current sample (rad, rad/s, rad/s^2)."""
        psi_d, r_d, a_d = self._memory.ref
        return float(psi_d), float(r_d), float(a_d)

    def step(self, command: NDArray[np.float64]) -> None:
        """Hold the rudder ``command[0]`` (rad, the preset's sign convention) through the
        scenario's actuator model for one sample; guidance and reference model move on."""
        self._memory, held, position = episode_sample(
            self._inputs,
            self._memory,
            float(command[0]),
            self.k,
            self._noise[self.k],
            self._queue,
        )
        self.held, self._position = float(held), float(position)
        self.k += 1

    def measured(self) -> tuple[float, float, float, float, float, float]:
        """What a controller measures at the current sample: ``u, v`` and ``r, x_n, y_e, psi``
        with the scenario's noise (m/s, m/s, rad/s, m, m, rad)."""
        x, n = self._memory.x, self._noise[self.k]
        return x[0], x[1], x[2] + n[0], x[3] + n[2], x[4] + n[3], x[5] + n[1]

    def observe(self, lam: tuple[float, ...]) -> NDArray[np.float64]:
        """``[e_psi, s, u, v, r, x_n, y_e, psi]`` from the measurement (:meth:`measured`):
        ``e_psi = wrap(psi_m - psi_d)`` in ``(-pi, pi]`` (rad) and the plain heading surface
        ``s = (r_m - r_d) + lam[0] e_psi`` (rad/s)."""
        u, v, r, north, east, psi = self.measured()
        psi_d, r_d, _ = self._memory.ref
        e_psi = _wrap(psi - psi_d)
        s = (r - r_d) + lam[0] * e_psi
        return np.array([e_psi, s, u, v, r, north, east, psi])
