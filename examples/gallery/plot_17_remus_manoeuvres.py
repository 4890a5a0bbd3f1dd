"""
REMUS 100: turning circle and zig-zag against PythonVehicleSimulator
====================================================================

The validation manoeuvres of the torpedo family (docs/user_guide/torpedo_validation.md): a
15° turning circle and a 20°/20° zig-zag of REMUS 100 at PythonVehicleSimulator's 1525 rpm
(2.55 m/s), run from the scenario files ``examples/remus_turning_circle.toml`` and
``examples/remus_zigzag.toml`` (``autopilot = "fixed-rudder"`` and ``"zigzag"``) and measured
by :mod:`auvsmc.sim.manoeuvres`. PythonVehicleSimulator's 6-DOF model (commit c717e073) gives a
steady yaw rate of 7.767 °/s, a tactical diameter of 36.82 m and, at 0.005 s steps, zig-zag
overshoots of 1.36° and 1.34° with a period of 8.115 s.
"""

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import auvsmc
from auvsmc.sim.manoeuvres import Trajectory, circle_measures, zigzag_measures

EXAMPLES = Path("..") if Path("../remus_zigzag.toml").exists() else Path("examples")


def trajectory(res: auvsmc.SimulationResult) -> Trajectory:
    psi = np.unwrap(res.psi)
    return Trajectory(res.t, res.u, res.v, res.r, res.x_n, res.y_e, psi, res.delta_act)


circle_file = auvsmc.load(EXAMPLES / "remus_turning_circle.toml")
circle = auvsmc.simulate(circle_file.scenario, circle_file.controller(None), seed=0)
c = circle_measures(trajectory(circle))
print(
    f"turning circle: {math.degrees(c.steady_yaw_rate):.3f} °/s (PVS 7.767), tactical diameter "
    f"{c.tactical_diameter:.2f} m (PVS 36.82), advance {c.advance:.2f} m (PVS 19.83)"
)
zig_file = auvsmc.load(EXAMPLES / "remus_zigzag.toml")
zig = auvsmc.simulate(zig_file.scenario, zig_file.controller(None), seed=0)
z = zigzag_measures(trajectory(zig), zig_file.scenario.heading.switch_heading, 1.0)
print(
    f"zig-zag: overshoots {math.degrees(z.first_overshoot):.2f}° and "
    f"{math.degrees(z.second_overshoot):.2f}° (PVS 1.36, 1.34), period {z.period:.3f} s (PVS 8.115)"
)

# %%
# The circle in the horizontal plane, and the zig-zag's heading and rudder.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4), layout="constrained")
left.plot(circle.y_e, circle.x_n, lw=1)
left.set_aspect("equal")
left.set_xlabel("east (m)")
left.set_ylabel("north (m)")
left.set_title("15° turning circle")
right.plot(zig.t, np.degrees(np.unwrap(zig.psi)), lw=1, label="ψ (°)")
right.plot(zig.t, np.degrees(zig.delta_act), lw=1, label="δ applied (°)")
right.set_xlabel("t (s)")
right.set_title("20°/20° zig-zag")
right.legend(fontsize=8)
plt.show()
