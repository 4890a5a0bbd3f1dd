"""Gymnasium environment ``auvsmc/HorizontalPlaneTracking-v0`` (optional extra ``auvsmc[gym]``).

Importing this module registers the environment. One step is one controller sample: the
action (the two rudder commands, bounded: each in ``[-1, 1]`` times ``max_angle``) goes
through the scenario's rudder model (SPEC §9: quantisation, dead band, delay, saturation, rate
limit or servo; ideal by default) and is held for ``Ts`` while the plant of the scenario (with
its parameter variation, disturbances, current) is integrated exactly as in
:func:`auvsmc.simulate`; ``info["rudders"]`` holds the rudder positions. The observation is
what a controller measures: ``[e_y, e_psi, s_1, s_2, v, r, psi, x_n, y]`` from the noisy
measurement.

:class:`ControllerPolicy` runs any auvsmc controller as a policy, so a learned policy can be
compared with the sliding-mode laws on the same episodes.

Examples
--------
>>> import gymnasium as gym
>>> import auvsmc.interfaces.envs
>>> env = gym.make("auvsmc/HorizontalPlaneTracking-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, env.action_space.shape
((9,), (2,))
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.surfaces import sliding_variables
from auvsmc.interfaces.arguments import check_pair, check_positive, is_number
from auvsmc.interfaces.realtime import RealTimeController, SingularControlError
from auvsmc.model.scenario import Scenario, paper_scenario
from auvsmc.sim.engine import kernel_limits, measurement_noise
from auvsmc.sim.kernel import (
    LimitInputs,
    TimeInputs,
    actuator_step,
    integrate_sample,
    measure,
    plant_only,
    servo_model,
)

__all__ = ["ControllerPolicy", "HorizontalPlaneTrackingEnv"]

ENV_ID = "auvsmc/HorizontalPlaneTracking-v0"

# The loop's measurement model (state + noise), on the environment's arrays.
_measure = interpreted(measure)

#: Observation components, in order.
OBSERVATION = ("e_y", "e_psi", "s_1", "s_2", "v", "r", "psi", "x_n", "y")


@jit
def _rudders_and_plant(
    times: TimeInputs,
    k: int,
    x: NDArray[np.float64],
    command: tuple[float, float],
    u: float,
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
    z = (x[0], x[1], x[2], x[3], x[4], 0.0, 0.0, x[5], x[6])
    no_noise = (0.0, 0.0, 0.0, 0.0, 0.0)
    servo = servo_model(limits.time_constant, limits.rate_max)
    n_sub = times.n_sub
    z = integrate_sample(
        times.table, times.ref_table, k * 2 * n_sub, z, n_sub, times.ts / n_sub, held_s, held_b,
        no_noise, plant_only(), servo, u,
    )  # fmt: skip
    for i in range(5):
        x[i] = z[i]
    x[5], x[6] = z[7], z[8]


def _checked_action(action: object) -> NDArray[np.float64]:
    """The action as a float array, or a ValueError saying how it differs from the action
    space (Gymnasium's ``Box(-1, 1, (2,))``; bounds are clipped by the caller, not refused)."""
    arr = np.asarray(action)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"action: must be an array of 2 real numbers, got {action!r}")
    if arr.shape != (2,):
        raise ValueError(f"action: must have the action space's shape (2,), got shape {arr.shape}")
    out = arr.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise ValueError(f"action: must be finite, got {out.tolist()}")
    return out


Reward = Callable[[NDArray[np.float64], NDArray[np.float64]], float]


class HorizontalPlaneTrackingEnv(gym.Env[NDArray[np.float64], NDArray[np.float64]]):
    """Track ``[y_d, psi_d]`` with the two rudders, one controller sample per step.

    Parameters
    ----------
    scenario : Scenario, optional
        The test condition (default: the paper's, with variation, disturbance and noise).
    max_angle : float
        Rudder angle (rad) of a full action: the action is normalized, ``[-1, 1]`` per rudder
        as RL libraries expect, and the rudders are ``action * max_angle`` (default 20; the
        paper's rudders reach about 17 rad in its normalized model).
    lam : (float, float)
        Surface slopes of the observed sliding variables (default the paper's 5, 5).
    reward : callable or None
        ``reward(observation, action) -> float``; default
        ``-(e_y^2 + e_psi^2) - effort * (delta_s^2 + delta_b^2)``.
    effort : float
        Weight of the rudders in the default reward (1e-4), a finite number >= 0.

    Raises
    ------
    ValueError
        If an argument is out of its range (the message names it and the range):
        ``max_angle`` a finite number > 0, ``lam`` two finite numbers > 0, ``effort`` a
        finite number >= 0 (bools are not numbers).
    TypeError
        If ``scenario`` is not a :class:`~auvsmc.model.scenario.Scenario` or ``reward`` is
        neither None nor a callable.
    """

    metadata = {"render_modes": []}  # noqa: RUF012 - gymnasium's class attribute

    def __init__(
        self,
        scenario: Scenario | None = None,
        max_angle: float = 20.0,
        lam: tuple[float, float] = (5.0, 5.0),
        reward: Reward | None = None,
        effort: float = 1e-4,
    ) -> None:
        check_positive("max_angle", max_angle)
        check_pair("lam", lam, finite=True)
        if not (is_number(effort) and math.isfinite(effort) and effort >= 0):
            raise ValueError(f"effort: must be a finite number >= 0, got {effort!r}")
        if reward is not None and not callable(reward):
            raise TypeError(f"reward: must be a callable or None, got {type(reward).__name__}")
        if scenario is not None and not isinstance(scenario, Scenario):
            raise TypeError(f"scenario: expected a Scenario, got {type(scenario).__name__}")
        self.scenario = scenario if scenario is not None else paper_scenario()
        self.max_angle = float(max_angle)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        # Finite bounds: an episode ends before a state passes the divergence bound, and the
        # errors and sliding variables stay within (lam + 2) times it (margin for the
        # reference and the noise).
        self._bound = (max(lam) + 2.0) * self.scenario.divergence_bound
        self.observation_space = gym.spaces.Box(
            -self._bound, self._bound, shape=(len(OBSERVATION),), dtype=np.float64
        )
        self.lam = (float(lam[0]), float(lam[1]))
        self._reward = reward
        self._effort = float(effort)
        self._packed = self.scenario.packed
        self._limits = kernel_limits(self._packed)
        # The plant state and the servo positions; the held rudders; the delay line.
        self._x = np.zeros(7)
        self._held = np.zeros(2)
        self._queue = np.zeros((max(self.scenario.rudders.delay) + 1, 2))
        self._noise = measurement_noise(self._packed, 0)
        self._k = 0

    def _rudder_positions(self) -> tuple[float, float]:
        # The servo position of a rudder with a servo, else the angle held over the sample.
        servo = self.scenario.rudders.time_constant
        s = self._x[5] if servo[0] > 0.0 else self._held[0]
        b = self._x[6] if servo[1] > 0.0 else self._held[1]
        return float(s), float(b)

    def _reference(self) -> tuple[float, float, float, float, float, float]:
        r = self._packed.ref_grid[self._k]
        return (float(r[0]), float(r[1]), float(r[2]), float(r[3]), float(r[4]), float(r[5]))

    def _observe(self) -> NDArray[np.float64]:
        n = self._noise[self._k]
        v, r, psi, y = (float(m) for m in _measure(self._x, n))
        ref = self._reference()
        s1, s2, _ = sliding_variables(v, r, psi, y, ref, self.lam[0], self.lam[1], self._packed.u)
        return np.array([y - ref[0], psi - ref[3], s1, s2, v, r, psi, self._x[3] + n[3], y])

    def _info(self) -> dict[str, Any]:
        return {
            "t": self._k * self._packed.ts,
            "reference": self._reference(),
            "state": self._x[:5].copy(),
            "rudders": self._rudder_positions(),
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float64], dict[str, Any]]:
        """Start an episode; ``seed`` draws the measurement noise as ``simulate(seed=...)``."""
        super().reset(seed=seed)
        noise_seed = seed if seed is not None else int(self.np_random.integers(2**63))
        self._noise = measurement_noise(self._packed, noise_seed)
        self._x[:] = 0.0
        self._x[:5] = self._packed.x0
        self._held[:] = 0.0
        self._queue[:] = 0.0
        self._k = 0
        return self._observe(), self._info()

    def step(
        self, action: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], float, bool, bool, dict[str, Any]]:
        """Hold the rudders ``action * max_angle`` for one sample time; integrate the plant.

        Raises
        ------
        ValueError
            If ``action`` is not in the action space's form: an array of two finite real
            numbers (shape ``(2,)``). Entries beyond ``[-1, 1]`` are clipped, as RL libraries
            expect. The episode is then left as it was. Also if the reward function returns
            NaN or infinity on a step that did not diverge (the step is taken).
        RuntimeError
            If the episode is over.
        """
        act = np.clip(_checked_action(action), -1.0, 1.0) * self.max_angle
        p = self._packed
        if self._k >= p.n_samples - 1:
            raise RuntimeError(
                "the episode is over (truncated at the scenario's end); call reset()"
            )
        times = TimeInputs(p.table, p.ref_table, self._noise, p.ts, p.n_sub)
        command = (float(act[0]), float(act[1]))
        _rudders_and_plant(
            times, self._k, self._x, command, p.u, self._limits, self._queue, self._held
        )
        self._k += 1
        obs = self._observe()
        failed = not np.all(np.abs(self._x[:5]) <= p.divergence_bound)
        truncated = self._k >= p.n_samples - 1
        if failed:  # whatever the reward function would say of a NaN state
            obs = np.clip(np.nan_to_num(obs, nan=0.0), -self._bound, self._bound)
            reward = -1e6
        elif self._reward is not None:
            reward = float(self._reward(obs, act))
            if not math.isfinite(reward):
                raise ValueError(f"reward: the reward function returned {reward}")
        else:
            reward = -float(obs[0] ** 2 + obs[1] ** 2) - self._effort * float(act @ act)
        return obs, reward, failed, truncated and not failed, self._info()


class ControllerPolicy:
    """Any auvsmc controller as a policy of :class:`HorizontalPlaneTrackingEnv`.

    ``policy(observation, info) -> action``: the controller's step on the measured
    ``v, r, psi, y`` of the observation and the reference in ``info``, as in the simulation,
    normalized by the environment's ``max_angle`` (and clipped to it). A singular measurement
    gives the previous action.
    """

    def __init__(
        self, controller: SlidingModeController, env: HorizontalPlaneTrackingEnv | gym.Env[Any, Any]
    ) -> None:
        base = env.unwrapped
        if not isinstance(base, HorizontalPlaneTrackingEnv):
            raise TypeError("env: expected an auvsmc HorizontalPlaneTrackingEnv")
        sc = base.scenario
        # Ideal rudders here: the environment applies the scenario's actuator model to the
        # action, as the simulation does to the law's command.
        self._rt = RealTimeController(
            controller,
            ts=sc.ts,
            coefficients=sc.plant_coefficients,
            surge_speed=sc.surge_speed,
            singular_tol=sc.singular_tol,
        )
        self._last = np.zeros(2)
        self._scale = base.max_angle

    def reset(self) -> None:
        """Start a new episode (controller state at its initial value)."""
        self._rt.reset()
        self._last = np.zeros(2)

    def __call__(
        self, observation: NDArray[np.float64], info: dict[str, Any]
    ) -> NDArray[np.float64]:
        v, r, psi, y = observation[4], observation[5], observation[6], observation[8]
        try:
            rudders = self._rt.step(info["t"], (v, r, psi, y), info["reference"])
            self._last = np.clip(np.array(rudders) / self._scale, -1.0, 1.0)
        except SingularControlError:
            pass
        return self._last


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="auvsmc.interfaces.envs:HorizontalPlaneTrackingEnv")
