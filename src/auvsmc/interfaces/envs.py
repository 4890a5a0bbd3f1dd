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

from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.surfaces import Measured
from auvsmc.errors import InputError, InputTypeError
from auvsmc.interfaces.arguments import check_positive, check_slopes, is_number
from auvsmc.interfaces.realtime import RealTimeController, SingularControlError
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import Scenario, paper_scenario
from auvsmc.sim.families import family_of

__all__ = ["ControllerPolicy", "HorizontalPlaneTrackingEnv"]

ENV_ID = "auvsmc/HorizontalPlaneTracking-v0"

#: Observation components of the paper's vehicle, in order (another family's are its
#: ``spec.observation``).
OBSERVATION = PAPER_SPEC.observation
# Where the observation holds what RealTimeController measures, (v, r, psi, y).
_MEASURED_AT = tuple(OBSERVATION.index(name) for name in Measured._fields)


def _checked_action(action: object, n: int) -> NDArray[np.float64]:
    """The action as a float array, or a ValueError saying how it differs from the action
    space (Gymnasium's ``Box(-1, 1, (n,))``; bounds are clipped by the caller, not refused)."""
    arr = np.asarray(action)
    if arr.dtype.kind not in "iuf":
        raise InputError(f"action: must be an array of {n} real numbers, got {action!r}")
    if arr.shape != (n,):
        raise InputError(
            f"action: must have the action space's shape ({n},), got shape {arr.shape}"
        )
    out = arr.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise InputError(f"action: must be finite, got {out.tolist()}")
    return out


Reward = Callable[[NDArray[np.float64], NDArray[np.float64]], float]


class HorizontalPlaneTrackingEnv(gym.Env[NDArray[np.float64], NDArray[np.float64]]):
    """Track the desired outputs with the vehicle's rudders, one controller sample per step.

    The vehicle family of the scenario (:mod:`auvsmc.sim.families`) decides the spaces: one
    action per input of its spec, the observation its ``spec.observation`` (for the paper's
    vehicle ``[e_y, e_psi, s_1, s_2, v, r, psi, x_n, y]`` and the two rudders).

    Parameters
    ----------
    scenario : Scenario or another family's scenario, optional
        The test condition (default: the paper's, with variation, disturbance and noise).
    max_angle : float
        Rudder angle (rad) of a full action: the action is normalized, ``[-1, 1]`` per rudder
        as RL libraries expect, and the rudders are ``action * max_angle`` (default 20; the
        paper's rudders reach about 17 rad in its normalized model).
    lam : tuple of float, optional
        Surface slopes of the observed sliding variables, one per surface (default 5 each:
        the paper's 5, 5).
    reward : callable or None
        ``reward(observation, action) -> float``; default minus the squared errors and
        ``effort`` times the squared rudders (``-(e_y^2 + e_psi^2) - effort * (delta_s^2 +
        delta_b^2)`` for the paper's vehicle).
    effort : float
        Weight of the rudders in the default reward (1e-4), a finite number >= 0.

    Raises
    ------
    ValueError
        If an argument is out of its range (the message names it and the range):
        ``max_angle`` a finite number > 0, ``lam`` one finite number > 0 per surface,
        ``effort`` a finite number >= 0 (bools are not numbers).
    TypeError
        If ``scenario`` is no registered family's scenario (or its family has no episode) or
        ``reward`` is neither None nor a callable.
    """

    metadata = {"render_modes": []}  # noqa: RUF012 - gymnasium's class attribute

    def __init__(
        self,
        scenario: Scenario | Any = None,
        max_angle: float = 20.0,
        lam: tuple[float, ...] | None = None,
        reward: Reward | None = None,
        effort: float = 1e-4,
    ) -> None:
        check_positive("max_angle", max_angle)
        if not (is_number(effort) and math.isfinite(effort) and effort >= 0):
            raise InputError(f"effort: must be a finite number >= 0, got {effort!r}")
        if reward is not None and not callable(reward):
            raise InputTypeError(f"reward: must be a callable or None, got {type(reward).__name__}")
        self.scenario = scenario if scenario is not None else paper_scenario()
        family = family_of(self.scenario)  # TypeError for what is no family's scenario
        if family.episode is None:
            raise InputTypeError(f"scenario: the {family.spec.family!r} family has no episode")
        self.model_spec = spec = family.spec
        self._episode_of = family.episode
        lam = lam if lam is not None else (5.0,) * len(spec.surfaces)
        check_slopes(lam, len(spec.surfaces))
        self.max_angle = float(max_angle)
        n_in = len(spec.inputs)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(n_in,), dtype=np.float64)
        # Finite bounds: an episode ends before a state passes the divergence bound, and the
        # errors and sliding variables stay within (lam + 2) times it (margin for the
        # reference and the noise).
        self._divergence = getattr(self.scenario, "divergence_bound", spec.divergence_bound)
        self._bound = (max(lam) + 2.0) * self._divergence
        self.observation_space = gym.spaces.Box(
            -self._bound, self._bound, shape=(len(spec.observation),), dtype=np.float64
        )
        self.lam = tuple(float(x) for x in lam)
        self._reward = reward
        self._effort = float(effort)
        self._episode = self._episode_of(self.scenario, np.random.SeedSequence(0))

    def _observe(self) -> NDArray[np.float64]:
        return self._episode.observe(self.lam)

    def _info(self) -> dict[str, Any]:
        ep = self._episode
        return {
            "t": ep.k * self.scenario.ts,
            "reference": ep.reference(),
            "state": ep.state.copy(),
            "rudders": tuple(float(x) for x in ep.rudders),
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float64], dict[str, Any]]:
        """Start an episode; ``seed`` draws the measurement noise as ``simulate(seed=...)``."""
        super().reset(seed=seed)
        noise_seed = seed if seed is not None else int(self.np_random.integers(2**63))
        self._episode = self._episode_of(self.scenario, np.random.SeedSequence(noise_seed))
        return self._observe(), self._info()

    def step(
        self, action: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], float, bool, bool, dict[str, Any]]:
        """Hold the rudders ``action * max_angle`` for one sample time; integrate the plant.

        Raises
        ------
        ValueError
            If ``action`` is not in the action space's form: an array of one finite real
            number per input (shape ``(2,)`` for the paper's vehicle). Entries beyond
            ``[-1, 1]`` are clipped, as RL libraries expect. The episode is then left as it
            was. Also if the reward function returns NaN or infinity on a step that did not
            diverge (the step is taken).
        RuntimeError
            If the episode is over.
        """
        n_in = len(self.model_spec.inputs)
        act = np.clip(_checked_action(action, n_in), -1.0, 1.0) * self.max_angle
        ep = self._episode
        if ep.done:
            raise RuntimeError(
                "the episode is over (truncated at the scenario's end); call reset()"
            )
        ep.step(act)
        obs = self._observe()
        failed = not np.all(np.abs(ep.state) <= self._divergence)
        truncated = ep.done
        if failed:  # whatever the reward function would say of a NaN state
            obs = np.clip(np.nan_to_num(obs, nan=0.0), -self._bound, self._bound)
            reward = -1e6
        elif self._reward is not None:
            reward = float(self._reward(obs, act))
            if not math.isfinite(reward):
                raise InputError(f"reward: the reward function returned {reward}")
        else:
            errors = obs[: len(self.model_spec.outputs)]
            reward = -float(errors @ errors) - self._effort * float(act @ act)
        return obs, reward, failed, truncated and not failed, self._info()


class ControllerPolicy:
    """Any auvsmc controller as a policy of :class:`HorizontalPlaneTrackingEnv`.

    ``policy(observation, info) -> action``: the controller's step on the measured
    ``v, r, psi, y`` of the observation and the reference in ``info``, as in the simulation,
    normalized by the environment's ``max_angle`` (and clipped to it). The controller models
    the scenario's cross-flow drag when its ``controller`` is ``"nominal"``, as in the
    simulation. A singular measurement gives the previous action.

    On a torpedo scenario (SPEC §11) it is the scenario's heading controller (the guidance,
    the reference model and the law or the baseline autopilot,
    :class:`~auvsmc.interfaces.realtime_heading.HeadingRealTimeController`) on the measured
    ``u, v, r, x_n, y_e, psi`` of the observation; the environment applies the rudder chain.
    """

    def __init__(
        self, controller: SlidingModeController, env: HorizontalPlaneTrackingEnv | gym.Env[Any, Any]
    ) -> None:
        base = env.unwrapped
        if not isinstance(base, HorizontalPlaneTrackingEnv):
            raise InputTypeError("env: expected an auvsmc HorizontalPlaneTrackingEnv")
        self._scale = base.max_angle
        self._heading: Any = None
        if base.model_spec.family == "torpedo":
            from auvsmc.interfaces.realtime_heading import HeadingRealTimeController
            from auvsmc.model.torpedo_scenario import TorpedoScenario

            assert isinstance(base.scenario, TorpedoScenario)
            # The law's command, the rudder chain being the environment's (as the loop's).
            self._heading = HeadingRealTimeController.from_scenario(
                controller, base.scenario, rudder=False
            )
            self._last = np.zeros(1)
            return
        if base.model_spec.family != PAPER_SPEC.family:
            raise InputTypeError(
                f"env: ControllerPolicy runs RealTimeController, which drives the paper's "
                f"vehicle, not the {base.model_spec.family!r} family"
            )
        sc = base.scenario
        # Ideal rudders here: the environment applies the scenario's actuator model to the
        # action, as the simulation does to the law's command. The scenario's own coefficients
        # (not only its A, B) and drag: a drag the controller models is then solved through
        # the same mass matrix as in the simulation.
        self._rt = RealTimeController.from_scenario(controller, sc, rudders=False)
        self._last = np.zeros(2)

    def reset(self) -> None:
        """Start a new episode (controller state at its initial value)."""
        if self._heading is not None:
            self._heading.reset()
            self._last = np.zeros(1)
            return
        self._rt.reset()
        self._last = np.zeros(2)

    def __call__(
        self, observation: NDArray[np.float64], info: dict[str, Any]
    ) -> NDArray[np.float64]:
        if self._heading is not None:  # observation: e_psi, s, then u, v, r, x_n, y_e, psi
            try:
                rudder = self._heading.step(info["t"], tuple(observation[2:8]))
                self._last = np.clip(np.array([rudder]) / self._scale, -1.0, 1.0)
            except SingularControlError:
                pass
            return self._last
        v, r, psi, y = (observation[i] for i in _MEASURED_AT)
        try:
            rudders = self._rt.step(info["t"], (v, r, psi, y), info["reference"])
            self._last = np.clip(np.array(rudders) / self._scale, -1.0, 1.0)
        except SingularControlError:
            pass
        return self._last


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="auvsmc.interfaces.envs:HorizontalPlaneTrackingEnv")
