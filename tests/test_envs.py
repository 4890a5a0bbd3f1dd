"""The Gymnasium environment: the checker, determinism, and a controller as a policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="needs the 'gym' extra")
check_env = pytest.importorskip("gymnasium.utils.env_checker").check_env

import auvsmc  # noqa: E402
from auvsmc.interfaces.envs import (  # noqa: E402
    ENV_ID,
    ControllerPolicy,
    HorizontalPlaneTrackingEnv,
)

pytestmark = pytest.mark.gym


def test_registered_and_passes_the_checker() -> None:
    env = gym.make(ENV_ID, scenario=auvsmc.paper_scenario(duration=0.2))
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (2,) and env.observation_space.shape == (9,)


def test_seeded_and_deterministic() -> None:
    env = HorizontalPlaneTrackingEnv(auvsmc.paper_scenario(duration=0.1))
    runs = []
    for seed in (3, 3, 4):
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(20):
            obs, *_ = env.step(np.array([0.05, -0.05]))
            trace.append(obs)
        runs.append(np.array(trace))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])  # another seed, other noise


@pytest.mark.parametrize("name", ["asmc", "bartoszewicz-1"])
def test_controller_policy_reproduces_the_simulation(name: str) -> None:
    sc = auvsmc.paper_scenario(duration=1.0)
    res = auvsmc.simulate(sc, auvsmc.controller(name), seed=5)
    env = HorizontalPlaneTrackingEnv(sc)
    policy = ControllerPolicy(auvsmc.controller(name), env)
    obs, info = env.reset(seed=5)
    ys, actions, rewards = [info["state"][4]], [], []
    done = False
    while not done:
        action = policy(obs, info)
        actions.append(action)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        ys.append(info["state"][4])
        done = terminated or truncated
    assert not terminated
    np.testing.assert_allclose(np.array(ys), res.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        np.array(actions)[:, 1] * env.max_angle, res.delta_b[:-1], rtol=0, atol=1e-8
    )
    # The default reward is the negative squared tracking error (measured) minus a tiny effort.
    assert all(r <= 0 for r in rewards)


def test_divergence_terminates() -> None:
    env = HorizontalPlaneTrackingEnv(auvsmc.paper_scenario(divergence_bound=0.9))
    env.reset(seed=0)
    terminated = False
    for _ in range(2000):
        _, reward, terminated, _, _ = env.step(np.array([1.0, -1.0]))
        if terminated:
            break
    assert terminated and reward == -1e6


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="max_angle"):
        HorizontalPlaneTrackingEnv(max_angle=0.0)
    with pytest.raises(TypeError, match="env"):
        ControllerPolicy(auvsmc.controller("blc"), gym.make("CartPole-v1"))


def test_step_after_the_end_is_refused() -> None:
    env = HorizontalPlaneTrackingEnv(auvsmc.paper_scenario(duration=0.003))
    env.reset(seed=0)
    truncated = False
    while not truncated:
        _, _, _, truncated, _ = env.step(np.zeros(2))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.array([np.nan, 0.0]), "action: must be finite, got [nan, 0.0]"),
        (np.array([0.0, -np.inf]), "action: must be finite, got [0.0, -inf]"),
        (np.zeros(3), "action: must have the action space's shape (2,), got shape (3,)"),
        (np.zeros(1), "action: must have the action space's shape (2,), got shape (1,)"),
        (np.zeros((2, 1)), "action: must have the action space's shape (2,), got shape (2, 1)"),
        (0.5, "action: must have the action space's shape (2,), got shape ()"),
        (None, "action: must be an array of 2 real numbers, got None"),
        (["a", "b"], "action: must be an array of 2 real numbers, got ['a', 'b']"),
        (np.array([1j, 0]), "action: must be an array of 2 real numbers, got array([0.+1.j"),
        ([True, False], "action: must be an array of 2 real numbers, got [True, False]"),
    ],
)
def test_an_action_outside_the_action_space_is_refused(action: object, message: str) -> None:
    # Issue 22 item 18: a NaN action was integrated and ended the episode as a divergence
    # (reward -1e6), a (3,) action was truncated, a (1,) action, a scalar or None raised
    # IndexError. The episode is left as it was.
    env = HorizontalPlaneTrackingEnv(auvsmc.paper_scenario(duration=0.1))
    env.reset(seed=0)
    env.step(np.array([0.1, -0.1]))
    before = env.unwrapped._info()
    with pytest.raises(ValueError) as caught:
        env.step(action)  # type: ignore[arg-type]
    assert str(caught.value).startswith(message)
    after = env.unwrapped._info()
    assert after["t"] == before["t"] and np.array_equal(after["state"], before["state"])
    # A list, an integer or a float32 action of the right shape is fine; beyond +-1 is clipped.
    for good in ([0.1, -0.1], np.array([1, 0]), np.array([0.1, 5.0], dtype=np.float32)):
        obs, reward, *_ = env.step(good)  # type: ignore[arg-type]
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"effort": math.nan}, "effort: must be a finite number >= 0, got nan"),
        ({"effort": math.inf}, "effort: must be a finite number >= 0, got inf"),
        ({"effort": -1.0}, "effort: must be a finite number >= 0, got -1.0"),
        ({"effort": True}, "effort: must be a finite number >= 0, got True"),
        ({"lam": (0, 0)}, "lam: must be two finite numbers > 0, got (0, 0)"),
        ({"lam": (5.0, 5.0, 5.0)}, "lam: must be two finite numbers > 0, got (5.0, 5.0, 5.0)"),
        ({"lam": (5.0, math.inf)}, "lam: must be two finite numbers > 0, got (5.0, inf)"),
        ({"lam": 5.0}, "lam: must be two finite numbers > 0, got 5.0"),
        ({"max_angle": True}, "max_angle: must be a finite number > 0, got True"),
        ({"max_angle": math.inf}, "max_angle: must be a finite number > 0, got inf"),
        ({"reward": 1.0}, "reward: must be a callable"),
        ({"scenario": "paper"}, "scenario: expected a Scenario"),
    ],
)
def test_constructor_arguments_are_checked(kwargs: dict, message: str) -> None:
    # Issue 22 item 18: effort = nan/inf gave NaN/-inf rewards, lam = (0, 0) or 3 entries were
    # accepted.
    with pytest.raises((ValueError, TypeError)) as caught:
        HorizontalPlaneTrackingEnv(**kwargs)
    assert str(caught.value).startswith(message)


def test_a_reward_function_returning_nan_is_an_error() -> None:
    env = HorizontalPlaneTrackingEnv(
        auvsmc.paper_scenario(duration=0.1), reward=lambda obs, act: math.nan
    )
    env.reset(seed=0)
    with pytest.raises(ValueError, match="reward: the reward function returned nan"):
        env.step(np.zeros(2))


def test_a_diverged_step_ends_with_the_penalty_whatever_the_reward_function_says() -> None:
    # The state is beyond the bound (perhaps NaN) when the plant diverges: a reward function
    # of it may well return NaN, and the episode must still end as a divergence, not raise.
    def episode(reward=None) -> tuple[int, float]:
        env = HorizontalPlaneTrackingEnv(auvsmc.paper_scenario(divergence_bound=0.9), reward=reward)
        env.reset(seed=0)
        for k in range(1, 2001):
            _, value, terminated, _, _ = env.step(np.array([1.0, -1.0]))
            if terminated:
                return k, value
        raise AssertionError("the episode did not diverge")

    diverged_at, _ = episode()  # the same episode with the default reward
    calls: list[int] = []

    def nan_at_the_diverged_step(obs, act):
        calls.append(1)
        return math.nan if len(calls) >= diverged_at else -float(obs @ obs)

    assert episode(nan_at_the_diverged_step) == (diverged_at, -1e6)
