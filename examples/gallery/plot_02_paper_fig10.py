"""
The paper's Fig. 10: three methods under noise
==============================================

The paper's Fig. 10 compares the bow rudder δ_b of the proposed adaptive SMC, the
boundary-layer SMC and Bartoszewicz's law (case 1) with the step disturbance and 40 dB output
noise. We run the paper's four controllers on the paper scenario (T = 20, seed 0, as
``auvsmc reproduce`` does) and draw Fig. 10 with :func:`auvsmc.paper.figures.paper_figures`.
"""

import auvsmc
from auvsmc.paper import paper_figures
from auvsmc.sim import summary

scenario = auvsmc.paper_scenario()
runs = {
    name: auvsmc.simulate(scenario, auvsmc.controller(name), seed=0)
    for name in ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")
}
figures = paper_figures(runs)  # matplotlib Figures fig02 ... fig10, outside pyplot

# %%
# ``auvsmc reproduce`` saves each figure (``results/fig10.png``); here Fig. 10 is shown as it
# is (``fig.savefig("fig10.png")`` would save it).
fig = figures["fig10"]

# %%
# The chattering amplitude (RMS of δ_b above 1 cycle per unit time over [12, 20], rad) and
# the total variation per unit time (TV/t) behind claim C7. ``make reproduce`` writes the
# full claims report, ``results/claims.md``.
for name, res in runs.items():
    m = summary(res)
    print(f"{name:15s} hf amplitude {m['hf_amplitude_b']:.3f} rad   TV/t {m['chattering_b']:7.0f}")
