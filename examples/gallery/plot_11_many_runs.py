"""
Many runs, and when a run fails
===============================

:func:`auvsmc.simulate_many` runs scenarios x controllers x seeds and returns one row of SPEC
§6 metrics per run, bit-identical for any number of workers. Here the paper scenario and the
same scenario with rudder limits (saturation at 7.5 / 15 rad and a rate limit: the limits of
``examples/rudder_limits.toml``, without its rudder disturbance; and tighter ones at 5 / 10
rad), 5 noise seeds each, the paper's ASMC and BLC, in this process (``workers=1``; ``None``
uses every core). A run that fails is a row with its status and time, never dropped: with the
tighter limits the heading runs away through ±π/2, where the control law is singular.
"""

import matplotlib.pyplot as plt

import auvsmc

scenarios = [
    auvsmc.paper_scenario(),
    auvsmc.paper_scenario(
        rudders=auvsmc.RudderLimits(max_angle=(7.5, 15.0), max_rate=(200.0, 200.0))
    ),
    auvsmc.paper_scenario(
        rudders=auvsmc.RudderLimits(max_angle=(5.0, 10.0), max_rate=(200.0, 200.0))
    ),
]
names = {0: "unlimited", 1: "7.5 / 15 rad", 2: "5 / 10 rad"}
table = auvsmc.simulate_many(
    scenarios, [auvsmc.controller("asmc"), auvsmc.controller("blc")], seeds=5, workers=1
)
table["rudders"] = table["scenario"].map(names)
print(table.groupby(["rudders", "controller"])["status"].value_counts().unstack(fill_value=0))

# %%
# The RMS sway error of the runs that finished, per rudder limit and controller:
ok = table[table["status"] == "ok"]
print(ok.groupby(["rudders", "controller"])["rms_y"].median().unstack().round(4))
fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
for i, (name, group) in enumerate(ok.groupby("controller")):
    ax.scatter(group["scenario"] + 0.1 * i, group["rms_y"], label=name)
ax.set_xticks(list(names), list(names.values()))
ax.set_yscale("log")
ax.set_ylabel("RMS e_y over [15, 20]")
ax.set_xlabel("rudder limits")
ax.legend()
plt.show()
