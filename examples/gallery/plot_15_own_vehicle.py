"""
Your own vehicle, in SI
=======================

``examples/own_vehicle.toml`` states a vehicle of its own (SPEC §10b-c): a 2 m AUV at
1.5 m/s in sea water, in SI units, with dimensional coefficients (Table 1 made dimensional
stands in for yours) and two lateral inputs of different kinds, a stern rudder whose force
grows with ``u²`` and a bow tunnel thruster 0.7 m forward whose force does not. The scenario
checks the coefficients (M positive definite, B's condition number, the straight-line
stability index C'); the paper's four laws run on it with gains for this vehicle, and every
signal, metric and axis is in s, m, rad and N.
"""

from pathlib import Path

import matplotlib.pyplot as plt

import auvsmc

# The repository's examples/ folder: this page runs in examples/gallery, a script from the root.
EXAMPLES = Path("..") if Path("../own_vehicle.toml").exists() else Path("examples")
spec = auvsmc.load(EXAMPLES / "own_vehicle.toml")
sc = spec.scenario
print(f"vehicle: L = {sc.vehicle.length} m, U = {sc.vehicle.speed} m/s, inputs {sc.vehicle.inputs}")
for line in sc.vehicle_check.lines():
    print(line)

runs = {
    label: auvsmc.simulate(sc, ctrl, seed=spec.seed) for label, ctrl in spec.controllers.items()
}
for label, res in runs.items():
    m = spec.metrics.summary(res)
    print(
        f"{label:15s} {res.status}  RMS e_y = {m['rms_y']:.4f} m, "
        f"max |T_b| = {abs(res.delta_b_act).max():.1f} N"
    )

# %%
# The cross-track position and the bow thruster's thrust of each law: the axis labels come
# from the result's spec, in SI (``res.spec.label("y")`` is ``y (m)``, the thruster ``T_b (N)``).
fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, layout="constrained")
for label, res in runs.items():
    top.plot(res.t, res.y, label=label, lw=1)
    bottom.plot(res.t, res.delta_b_act, lw=0.8)
top.plot(res.t, res.y_d, "k--", lw=1, label="y_d")
spec_si = res.spec
top.set_ylabel(spec_si.label("y"))
bottom.set_ylabel(spec_si.label("delta_b"))
bottom.set_xlabel(spec_si.time_label)
top.legend(fontsize=8, ncols=3)
plt.show()
