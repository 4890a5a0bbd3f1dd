"""
A Gymnasium rollout
===================

Importing :mod:`auvsmc.interfaces.envs` registers ``auvsmc/HorizontalPlaneTracking-v0``: one
step is one controller sample of the scenario (variation, disturbance and noise integrated as
in :func:`auvsmc.simulate`); the action is the two rudders normalized to [-1, 1] (times
``max_angle``). :class:`~auvsmc.interfaces.envs.ControllerPolicy` runs any auvsmc controller
as a policy, so a learned policy can be compared with the sliding-mode laws on the same
episodes. One episode of T = 2 (2,000 steps) with the paper's ASMC:
"""

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np

import auvsmc
from auvsmc.interfaces import ControllerPolicy  # registers the environment

env = gym.make("auvsmc/HorizontalPlaneTracking-v0", scenario=auvsmc.paper_scenario(duration=2.0))
policy = ControllerPolicy(auvsmc.controller("asmc"), env)
obs, info = env.reset(seed=0)
observations, rewards = [obs], []
done = False
while not done:
    obs, reward, terminated, truncated, info = env.step(policy(obs, info))
    observations.append(obs)
    rewards.append(reward)
    done = terminated or truncated
print(f"{len(rewards)} steps, return {sum(rewards):.3f}, terminated={terminated}")

# %%
# The observation is ``[e_y, e_psi, s_1, s_2, v, r, psi, x_n, y]``, measured (noisy).
obs = np.array(observations)
t = np.arange(len(obs)) * 1e-3
fig, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True, layout="constrained")
axes[0].plot(t, obs[:, 0], lw=0.7, label="e_y")
axes[0].plot(t, obs[:, 1], lw=0.7, label="e_psi")
axes[0].legend()
axes[1].plot(t[1:], rewards)
axes[1].set_ylabel("reward")
axes[1].set_xlabel("t (normalized)")
plt.show()
