"""
Every reaching law on one scenario
==================================

All nine registered laws share the sliding surfaces and the equivalent control; only the
reaching term differs. We run each on the paper scenario (variation, disturbance, 40 dB noise,
seed 0, T = 20) and place it on the tracking-error / chattering plane. The laws beyond the
paper's four use textbook defaults, not tuned values (the
:doc:`paper page <../paper>` has the full table; ``auvsmc compare examples/all_laws.toml``
writes it).
"""

import matplotlib.pyplot as plt
import pandas as pd

import auvsmc
from auvsmc.sim import summary

scenario = auvsmc.paper_scenario()
rows = []
for name in auvsmc.controller_names():
    res = auvsmc.simulate(scenario, auvsmc.controller(name), seed=0)
    m = summary(res)
    rows.append(
        {
            "controller": name,
            "status": res.status,
            **{
                k: m[k]
                for k in (
                    "rms_y",
                    "rms_psi",
                    "convergence_time_psi",
                    "hf_amplitude_b",
                    "chattering_b",
                )
            },
        }
    )
table = pd.DataFrame(rows).set_index("controller")
print(table.to_string(float_format=lambda v: f"{v:.4g}"))

# %%
fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
ax.scatter(table["rms_y"], table["hf_amplitude_b"])
for name, row in table.iterrows():
    ax.annotate(
        name,
        (row["rms_y"], row["hf_amplitude_b"]),
        textcoords="offset points",
        xytext=(4, 4),
        fontsize=8,
    )
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("RMS e_y over [15, 20]")
ax.set_ylabel("chattering amplitude of δ_b (rad)")
ax.set_title("Nine reaching laws, paper scenario, seed 0")
plt.show()
