"""
One simulation and its plot
===========================

The paper's scenario (parameter variation, the step disturbance on 5 <= t < 10 and 40 dB
output noise) with the paper's adaptive SMC, for the full T = 20 of the paper (about 5 ms once
compiled). We plot the outputs against their references and the two rudders.
"""

import auvsmc
from auvsmc.sim import summary

scenario = auvsmc.paper_scenario()
res = auvsmc.simulate(scenario, auvsmc.controller("asmc"), seed=0)
print(res.status, "-", res.message)

# %%
# ``res.plot()`` draws the run's standard figure (a matplotlib Figure; save it with
# ``fig.savefig("run.png")``): here the outputs against their references and the two
# rudders, the disturbance window shaded.
fig = res.plot(["outputs", "rudders"])

# %%
# Every signal of SPEC §5 is also reachable by its name, e.g. ``res.t`` and ``res.delta_b``.
print(f"{len(res.t)} samples, max |delta_b| = {abs(res.delta_b).max():.3f} rad")

# %%
# The SPEC §6 metrics of the run: RMS errors over [15, 20], convergence times, chattering.
metrics = summary(res)
for name in ("rms_y", "rms_psi", "convergence_time_psi", "chattering_b", "hf_amplitude_b"):
    print(f"{name:24s} {metrics[name]:.4g}")
