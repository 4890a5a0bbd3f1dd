"""
The paper's Fig. 10: three methods under noise
==============================================

The paper's Fig. 10 compares the bow rudder δ_b of the proposed adaptive SMC, the
boundary-layer SMC and Bartoszewicz's law (case 1) with the step disturbance and 40 dB output
noise. We run the paper's four controllers on the paper scenario (T = 20, seed 0, as
``auvsmc reproduce`` does) and draw Fig. 10 with :func:`auvsmc.paper.figures.paper_figures`.
"""

import matplotlib.pyplot as plt

import auvsmc
from auvsmc.paper.figures import paper_figures
from auvsmc.sim.metrics import summary

scenario = auvsmc.paper_scenario()
runs = {
    name: auvsmc.simulate(scenario, auvsmc.controller(name), seed=0)
    for name in ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")
}
figures = paper_figures(runs)
for name, fig in figures.items():
    if name != "fig10":  # keep only Fig. 10 on this page
        plt.close(fig)
plt.show()

# %%
# The chattering amplitude (RMS of δ_b above 1 cycle per unit time over [12, 20], rad) and
# the total variation per unit time (TV/t) behind claim C7. ``make reproduce`` writes the
# full claims report, ``results/claims.md``.
for name, res in runs.items():
    m = summary(res)
    print(f"{name:15s} hf amplitude {m['hf_amplitude_b']:.3f} rad   TV/t {m['chattering_b']:7.0f}")
