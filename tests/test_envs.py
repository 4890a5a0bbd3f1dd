"""The Gymnasium environment: the checker, determinism, and a controller as a policy."""

from __future__ import annotations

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
