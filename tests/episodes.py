"""An episode of the Gymnasium environment driven by a policy, for the tests that compare it
with ``simulate`` (one loop, not one per test)."""

from __future__ import annotations

from typing import Any

import numpy as np


def policy_episode(env: Any, policy: Any, seed: int) -> tuple[np.ndarray, bool]:
    """The cross-track position ``y`` at every sample of one episode (the start included) and
    whether it terminated (diverged) before the scenario's end."""
    obs, info = env.reset(seed=seed)
    ys, done, terminated = [info["state"][4]], False, False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        ys.append(info["state"][4])
        done = terminated or truncated
    return np.array(ys), bool(terminated)
