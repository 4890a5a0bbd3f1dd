"""REMUS 100 manoeuvres, auvsmc's 3-DOF model against PythonVehicleSimulator's 6-DOF model.

Usage::

    python docs/validation/remus100_manoeuvres.py [PVS_SRC_DIR]

Runs our ``remus100`` turning circle (15 deg rudder) and 20/20 zig-zag (rudder limit raised to
20 deg) and draws them beside PVS's. PVS's trajectories come from ``remus100_pvs.npz`` next to
this script; if ``PVS_SRC_DIR`` (the directory holding ``python_vehicle_simulator``, PVS commit
c717e073d7a839dcb5956cf20c595132f1fa249a) is given, PVS is run instead and the file rewritten.
PVS is run as in its ``mainLoop.simulate``: forward Euler, h = 0.02 s, 1525 rpm, stern plane 0,
100 s of straight running before the rudder is executed. Writes
``docs/_static/remus100_validation.png``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auvsmc.model.torpedo import remus100
from auvsmc.sim.manoeuvres import turning_circle, zigzag

HERE = Path(__file__).resolve().parent
PVS_FILE = HERE / "remus100_pvs.npz"
FIGURE = HERE.parent / "_static" / "remus100_validation.png"
H, T_APPROACH, RPM = 0.02, 100.0, 1525.0
DEG = math.pi / 180.0


def run_pvs(src: str) -> dict[str, np.ndarray]:
    """PVS's turning circle and zig-zag after execute, every 5th step (0.1 s)."""
    sys.path.insert(0, src)
    from python_vehicle_simulator.lib.gnc import attitudeEuler
    from python_vehicle_simulator.vehicles.remus100 import remus100 as pvs_remus

    def simulate(duration: float, zig: bool) -> np.ndarray:
        veh = pvs_remus()
        veh.deltaMax_r = 20.0 * DEG if zig else veh.deltaMax_r
        eta, nu = np.zeros(6), np.array([2.0, 0, 0, 0, 0, 0])
        u_act = np.array([0.0, 0.0, RPM])
        rows, cmd, psi0 = [], 1.0, None
        for i in range(round((T_APPROACH + duration) / H) + 1):
            t = i * H
            dr = 0.0
            if t >= T_APPROACH:
                psi0 = eta[5] if psi0 is None else psi0
                if zig and cmd * (eta[5] - psi0) >= 20.0 * DEG:
                    cmd = -cmd
                dr = (cmd * 20.0 if zig else 15.0) * DEG
                rows.append([t - T_APPROACH, eta[0], eta[1], eta[5] - psi0, u_act[0]])
            nu, u_act = veh.dynamics(eta, nu, u_act, np.array([dr, 0.0, RPM]), H)
            eta = attitudeEuler(eta, nu, H)
        out = np.array(rows)[::5]
        out[:, 1:3] -= out[0, 1:3]
        return out

    data = {"turn": simulate(300.0, zig=False), "zigzag": simulate(60.0, zig=True)}
    np.savez_compressed(PVS_FILE, **data)
    return data


def main() -> None:
    pvs = run_pvs(sys.argv[1]) if len(sys.argv) > 1 else dict(np.load(PVS_FILE))
    veh = remus100()
    turn = turning_circle(veh, 15.0 * DEG)
    zz = zigzag(veh, 20.0 * DEG, 20.0 * DEG, duration=60.0, rudder_limit=20.0 * DEG)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2), dpi=90)
    tr = turn.trajectory
    keep = tr.t <= 60.0
    ax1.plot(tr.y_e[keep], tr.x_n[keep], label="auvsmc 3-DOF")
    p = pvs["turn"][pvs["turn"][:, 0] <= 60.0]
    ax1.plot(p[:, 2], p[:, 1], "--", label="PVS 6-DOF")
    ax1.set(xlabel="y_e, east (m)", ylabel="x_n, north (m)", title="Turning circle, δ = 15°")
    ax1.set_aspect("equal")
    ax1.legend(loc="lower right")
    z = zz.trajectory
    ax2.plot(z.t, np.degrees(z.psi - z.psi[0]), label="ψ, auvsmc")
    ax2.plot(pvs["zigzag"][:, 0], np.degrees(pvs["zigzag"][:, 3]), "--", label="ψ, PVS")
    ax2.plot(z.t, np.degrees(z.delta), lw=0.8, label="δ, auvsmc")
    ax2.plot(pvs["zigzag"][:, 0], np.degrees(pvs["zigzag"][:, 4]), ":", lw=0.8, label="δ, PVS")
    ax2.set(xlabel="t after execute (s)", ylabel="deg", title="20°/20° zig-zag (limit 20°)")
    ax2.set_xlim(0.0, 30.0)
    ax2.set_ylim(-24.0, 30.0)
    ax2.legend(loc="upper center", fontsize=8, ncol=4)
    fig.tight_layout()
    fig.savefig(FIGURE)
    print(
        f"turn: r_ss {math.degrees(turn.steady_yaw_rate):.3f} deg/s, tactical diameter "
        f"{turn.tactical_diameter:.2f} m, advance {turn.advance:.2f} m; zig-zag overshoots "
        f"{math.degrees(zz.first_overshoot):.2f}/{math.degrees(zz.second_overshoot):.2f} deg, "
        f"period {zz.period:.2f} s -> {FIGURE}"
    )


if __name__ == "__main__":
    main()
