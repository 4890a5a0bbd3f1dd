"""
One simulation and its plot
===========================

The paper's scenario (parameter variation, the step disturbance on 5 <= t < 10 and 40 dB
output noise) with the paper's adaptive SMC, for the full T = 20 of the paper (about 5 ms once
compiled). We plot the outputs against their references and the two rudders.
"""

import matplotlib.pyplot as plt

import auvsmc
from auvsmc.sim.metrics import summary

scenario = auvsmc.paper_scenario()
res = auvsmc.simulate(scenario, auvsmc.controller("asmc"), seed=0)
print(res.status, "-", res.message)

# %%
# Every signal of SPEC §5 is reachable by its name.
fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True, layout="constrained")
axes[0].plot(res.t, res.y_d, "k--", lw=1, label="$y_d$")
axes[0].plot(res.t, res.y, label="$y$")
axes[0].set_ylabel("y")
axes[1].plot(res.t, res.psi_d, "k--", lw=1, label=r"$\psi_d$")
axes[1].plot(res.t, res.psi, label=r"$\psi$")
axes[1].set_ylabel("psi (rad)")
axes[2].plot(res.t, res.delta_s, lw=0.6, label=r"$\delta_s$ (stern)")
axes[2].plot(res.t, res.delta_b, lw=0.6, label=r"$\delta_b$ (bow)")
axes[2].set_ylabel("rudders (rad)")
axes[2].set_xlabel("t (normalized)")
for ax in axes:
    ax.axvspan(5, 10, color="0.9", zorder=0)
    ax.legend(loc="upper right", fontsize=8)
plt.show()

# %%
# The SPEC §6 metrics of the run: RMS errors over [15, 20], convergence times, chattering.
metrics = summary(res)
for name in ("rms_y", "rms_psi", "convergence_time_psi", "chattering_b", "hf_amplitude_b"):
    print(f"{name:24s} {metrics[name]:.4g}")
