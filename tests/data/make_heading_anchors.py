"""Write the heading-autopilot anchors of ``tests/test_heading_control.py`` (NOT run by the tests).

Each anchor is the rudder sequence that a published autopilot's OWN code produces for a fixed,
deterministic input sequence (measured heading and yaw rate, commanded heading; sample time
0.02 s, 500 samples: a heading step to 200 deg, i.e. -160 deg wrapped, then a sinusoid; the
measured heading carries a 2 pi offset for 70 samples, as an unwrapped heading would). The
inputs are stored with the outputs, so the test does not regenerate them.

* ``heading_anchor_integral_smc.json``: PythonVehicleSimulator's ``integralSMC`` as
  ``remus100.depthHeadingAutopilot`` calls it (the vehicle object itself is stepped, with its
  own gains and state; ``veh.ref_psi`` set every sample).
* ``heading_anchor_mss_pid.json``: MSS ``SIMremus100.m``'s ControlFlag 1 heading autopilot,
  its lines 248-254 (``integralSMCheading``, ``sat``, ``refModel``) run by GNU Octave on the
  MSS ``.m`` files, with the gains evaluated from the script's own lines 108 and 138-157.

Usage (from the repository root)::

    python tests/data/make_heading_anchors.py --pvs /tmp/pvs/src --mss /tmp/mss \
        [--octave octave-cli]

``--pvs`` is the folder holding the ``python_vehicle_simulator`` package (PVS commit
c717e073d7a839dcb5956cf20c595132f1fa249a was used), ``--mss`` the MSS tree (commit
736a3d128ccd5ecb3736eba231bbf046de7bdafa). Without ``--mss`` only the PVS anchor is written.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
H = 0.02
N = 500
#: States stored every STATE_EVERY samples (the deltas are stored at every sample).
STATE_EVERY = 25
PVS_COMMIT = "c717e073d7a839dcb5956cf20c595132f1fa249a"
MSS_COMMIT = "736a3d128ccd5ecb3736eba231bbf046de7bdafa"


def inputs(d2r: float) -> dict[str, list[float]]:
    """The deterministic input sequence: ``psi``, ``r`` (measured), ``psi_ref_deg`` and
    ``psi_ref = psi_ref_deg * d2r`` (rad; PVS computes ``ref_psi * D2R``)."""
    k = np.arange(N)
    t = k * H
    ref_deg = np.where(t < 1.0, 0.0, 200.0)
    ref_deg = np.where(t >= 5.0, 30.0 + 20.0 * np.sin(1.2 * (t - 5.0)), ref_deg)
    offset = np.where((k >= 250) & (k < 320), 2.0 * math.pi, 0.0)
    psi = 0.15 * np.sin(0.35 * t) + 0.01 * np.sin(5.3 * t) + offset
    r = 0.0525 * np.cos(0.35 * t) + 0.053 * np.cos(5.3 * t) + 0.005 * np.sin(17.0 * t)
    return {
        "psi": [float(x) for x in psi],
        "r": [float(x) for x in r],
        "psi_ref_deg": [float(x) for x in ref_deg],
        "psi_ref": [float(x) * d2r for x in ref_deg],
    }


def pvs_anchor(pvs_root: Path) -> dict[str, object]:
    """Step PVS's remus100 heading autopilot through the inputs."""
    sys.path.insert(0, str(pvs_root))
    from python_vehicle_simulator.vehicles.remus100 import remus100

    veh = remus100("depthHeadingAutopilot", 0.0, 0.0, 1525.0, 0.0, 0.0)
    seq = inputs(veh.D2R)
    gains = {
        "gain": veh.K_nomoto, "time_constant": veh.T_nomoto, "lam": veh.lam,
        "phi_b": veh.phi_b, "k_d": veh.K_d, "k_sigma": veh.K_sigma, "wn_d": veh.wn_d,
        "zeta_d": veh.zeta_d, "r_max": veh.r_max,
    }  # fmt: skip
    delta, states = [], []
    for k in range(N):
        eta = np.array([0.0, 0.0, 0.0, 0.0, 0.0, seq["psi"][k]])
        nu = np.array([0.0, 0.0, 0.0, 0.0, 0.0, seq["r"][k]])
        veh.ref_psi = seq["psi_ref_deg"][k]  # the autopilot uses ref_psi * D2R = psi_ref
        delta.append(float(veh.depthHeadingAutopilot(eta, nu, H)[0]))
        if (k + 1) % STATE_EVERY == 0:
            states.append([k, veh.e_psi_int, veh.psi_d, veh.r_d, veh.a_d])
    return {
        "source": f"PythonVehicleSimulator {PVS_COMMIT}: vehicles/remus100.py "
        "depthHeadingAutopilot (lines 427-503) calling lib/control.py integralSMC "
        "(lines 89-128); gains read from the remus100 object (lines 211-229)",
        "h": H, "gains": gains, "inputs": seq, "delta": delta,
        "state_columns": ["k (after step k)", "e_int", "psi_d", "r_d", "a_d"],
        "states": states,
    }  # fmt: skip


DRIVER = """
addpath('{gnc}'); addpath('{kin}');
clear integralSMCheading;
ControlFlag = 1;
{gains}
data = dlmread('{inp}');
psi_d = 0; r_d = 0; a_d = 0;
out = fopen('{out}', 'w');
for i = 1:size(data, 1)
    psi = data(i, 1); r = data(i, 2); psi_ref = data(i, 3);
    delta_r = integralSMCheading(psi, r, psi_d, r_d, a_d, ...
        K_d, K_sigma, lambda, phi_b, K_yaw, T_yaw, h);
    delta_r = sat(delta_r, delta_max);
    [psi_d, r_d, a_d] = refModel(psi_d, r_d, a_d, psi_ref, r_max,...
        zeta_d_psi, wn_d_psi, h, 1);
    fprintf(out, '%.17g %.17g %.17g %.17g\\n', delta_r, psi_d, r_d, a_d);
end
fclose(out);
fprintf('%.17g ', K_yaw, T_yaw, lambda, phi_b, K_d, K_sigma, wn_d_psi, zeta_d_psi, r_max, ...
    delta_max);
"""


def mss_gain_lines(mss: Path) -> str:
    """SIMremus100.m's own lines that set the heading gains (108 and 138-157)."""
    lines = (mss / "CRAFT/AUV/SIMremus100.m").read_text().splitlines()
    limit = [x for x in lines if re.match(r"\s*delta_max\s*=", x)]
    start = next(i for i, x in enumerate(lines) if x.startswith("% Heading control parameters"))
    stop = next(i for i, x in enumerate(lines) if i > start and x.startswith("% ====="))
    return "\n".join([*limit, *lines[start:stop]])


def mss_anchor(mss: Path, octave: str) -> dict[str, object]:
    """Run SIMremus100's heading autopilot lines under Octave on the MSS functions."""
    seq = inputs(math.pi / 180.0)
    with tempfile.TemporaryDirectory() as tmp:
        inp, out = Path(tmp) / "in.txt", Path(tmp) / "out.txt"
        rows = zip(seq["psi"], seq["r"], seq["psi_ref"], strict=True)
        inp.write_text("".join(f"{a!r} {b!r} {c!r}\n" for a, b, c in rows))
        script = DRIVER.format(
            gnc=mss / "GNC", kin=mss / "LIBRARY/kinematics", inp=inp, out=out,
            gains=f"h = {H!r};\n" + mss_gain_lines(mss),
        )  # fmt: skip
        done = subprocess.run(
            [octave, "--no-gui", "--quiet", "--eval", script],
            check=True, capture_output=True, text=True,
        )  # fmt: skip
        result = np.loadtxt(out)
    names = ["gain", "time_constant", "lam", "phi_b", "k_d", "k_sigma", "wn_d", "zeta_d"]
    values = [float(x) for x in done.stdout.split()]
    gains = dict(zip([*names, "r_max", "delta_max"], values, strict=True))
    version = subprocess.run([octave, "--version"], capture_output=True, text=True).stdout
    states = [[k, *result[k, 1:].tolist()] for k in range(STATE_EVERY - 1, N, STATE_EVERY)]
    return {
        "source": f"MSS {MSS_COMMIT}: CRAFT/AUV/SIMremus100.m lines 248-254 (ControlFlag 1) "
        "with GNC/integralSMCheading.m, GNC/sat.m, GNC/refModel.m, LIBRARY/kinematics/ssa.m, "
        f"run by {version.splitlines()[0]}; gains evaluated from SIMremus100.m lines 108 and "
        "138-157 with ControlFlag = 1",
        "h": H, "gains": gains, "inputs": seq, "delta": result[:, 0].tolist(),
        "state_columns": ["k (after step k)", "psi_d", "r_d", "a_d"],
        "states": states,
    }  # fmt: skip


def write(name: str, anchor: dict[str, object]) -> None:
    path = HERE / name
    path.write_text(json.dumps(anchor, indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {path} ({path.stat().st_size} bytes)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--pvs", type=Path, required=True, help="folder of python_vehicle_simulator"
    )
    parser.add_argument("--mss", type=Path, help="MSS tree (CRAFT/, GNC/, LIBRARY/)")
    parser.add_argument("--octave", default="octave-cli", help="Octave executable")
    args = parser.parse_args()
    write("heading_anchor_integral_smc.json", pvs_anchor(args.pvs))
    if args.mss is not None:
        write("heading_anchor_mss_pid.json", mss_anchor(args.mss, args.octave))


if __name__ == "__main__":
    main()
