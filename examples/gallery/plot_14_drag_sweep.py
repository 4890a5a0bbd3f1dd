"""
The drag the paper dropped
==========================

Remark 1 of the paper drops the cross-flow drag ``d1(v, r)``, ``d2(v, r)`` of eqs. (1)-(2) as
"very small". ``examples/drag_sweep.toml`` puts it back (strip theory, hull ``h = 0.1``,
``Cd = 0.5`` on ``[-0.5, 0.5]``, SPEC §10a) and multiplies it by 0 to 5 for the paper's four
laws, with and without the variation and noise, unmodelled and modelled by the controller: the
README's finding. This page runs a small version through the studies API: the paper's
scenario (variation, disturbance, 40 dB noise), the drag unmodelled, at 0, 1 and 3 times the
default hull, 2 noise realisations each, and draws the sweep figure of ``auvsmc report``.
"""

import tempfile
from pathlib import Path

import auvsmc
from auvsmc.files import SweepAxis
from auvsmc.model import CrossFlowDrag, cross_flow_drag
from auvsmc.studies import sweep_figure

# The drag of the default hull at one state, in the units of eqs. (1)-(2): pure sway gives
# -Cd L h v|v| = -0.05 v|v|, pure yaw -Cd h (L^4/32) r|r| (L = 1). The paper's manoeuvre
# reaches |v| of about 5.8, where the drag is 90 % of the linear sway damping |Y_v u v|.
hull = CrossFlowDrag(scale=1.0)
y_cf, _ = cross_flow_drag(5.8, 0.0, hull)
print(f"Y_cf = {y_cf:.3f} against Y_v u v = {-0.107 * 3.0 * 5.8:.3f} at v = 5.8, r = 0")

# The repository's examples/ folder: this page runs in examples/gallery, a script from the root.
EXAMPLES = Path("..") if Path("../drag_sweep.toml").exists() else Path("examples")
axis = "drag.scale"
study = auvsmc.Study(
    auvsmc.load(EXAMPLES / "drag_sweep.toml"),
    runs=2,
    # An axis replaces the file's axis of the same fields: every one of the four is given, so
    # that only the drag varies (the paper's variation and noise, the drag unmodelled).
    axes=[
        SweepAxis((axis,), (0.0, 1.0, 3.0)),
        SweepAxis(("variation.amplitude",), (0.5,)),
        SweepAxis(("noise.y.snr_db", "noise.psi.snr_db"), (40.0,)),
        SweepAxis(("drag.controller",), ("unmodelled",)),
    ],
)
out = Path(tempfile.mkdtemp()) / "drag.parquet"
auvsmc.run_study(study, out, workers=1)
table = auvsmc.read_results(out)
ok = table[table["status"] == "ok"]
for metric, what in (("rms_y", "RMS e_y"), ("chattering_b", "chattering index of δ_b (rad/t)")):
    median = ok.pivot_table(index=axis, columns="controller", values=metric, aggfunc="median")
    print(f"median {what}:")
    print(median.to_string(float_format="{:.3g}".format))

# %%
# The sweep figure: each headline metric against the drag's multiplier, one line per law
# (median over the finished runs, 25-75 % band), and the share of failed runs in the last
# panel. With the drag unmodelled ASMC's tracking degrades least (the best at ×3, the worst at
# ×0), and under the noise its bow rudder goes from the least chattering to the most (a
# matplotlib Figure: ``fig.savefig("drag.png")`` saves it).
fig = sweep_figure(table, axis)
