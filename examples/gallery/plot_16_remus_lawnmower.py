"""
REMUS 100 on a lawnmower survey
===============================

``examples/remus_lawnmower.toml`` (SPEC §11): a REMUS 100 at 1.5 m/s follows a four-leg
lawnmower survey with ILOS guidance in a 0.3 m/s current across the legs, with its real rudder
(±15°, 0.1 s servo). A reaching law steers on the heading surface ``s = r~ + lam psi~`` with
the Nomoto model's equivalent control; the two baselines are PythonVehicleSimulator's integral
SMC and MSS's heading autopilot, on the same guidance and reference model. The gains are the
file's, chosen for the vehicle's yaw authority, not tuned.
"""

from pathlib import Path

import matplotlib.pyplot as plt

import auvsmc

EXAMPLES = Path("..") if Path("../remus_lawnmower.toml").exists() else Path("examples")
spec = auvsmc.load(EXAMPLES / "remus_lawnmower.toml")
sc = spec.scenario
runs = {name: auvsmc.simulate(sc, spec.controllers[name], seed=0) for name in ("asmc", "blc")}
for autopilot in ("integral-smc", "mss-pid"):
    # The baseline's own published gains are filled in when the heading names it.
    baseline = auvsmc.TorpedoScenario(**{**sc.model_dump(), "heading": {"autopilot": autopilot}})
    runs[autopilot] = auvsmc.simulate(baseline, spec.controllers["blc"], seed=0)
for name, res in runs.items():
    m = spec.metrics.summary(res)
    print(
        f"{name:13s} {res.status}: cross-track RMS {m['cte_rms']:.2f} m, max {m['cte_max']:.1f} m, "
        f"rudder chattering {m['chattering_r']:.3f} rad/s, saturated {m['saturated_r']:.0%}"
    )

# %%
# The paths over the waypoints (east to the right), and the cross-track error and the rudder
# of each controller over time.
points = sc.guidance.waypoint_array()
fig = plt.figure(figsize=(8, 6), layout="constrained")
path, cte, rudder = fig.subplot_mosaic([["path", "cte"], ["path", "rudder"]]).values()
path.plot(points[:, 1], points[:, 0], "k--o", ms=3, lw=1, label="waypoints")
for name, res in runs.items():
    path.plot(res.y_e, res.x_n, lw=1, label=name)
    cte.plot(res.t, res.cross_track, lw=0.8)
    rudder.plot(res.t, res.delta_act, lw=0.6)
path.set_xlabel("east (m)")
path.set_ylabel("north (m)")
path.set_aspect("equal")
path.legend(fontsize=8)
cte.set_ylabel(res.spec.label("cross_track"))
rudder.set_ylabel("δ applied (rad)")
rudder.set_xlabel(res.spec.time_label)
plt.show()
