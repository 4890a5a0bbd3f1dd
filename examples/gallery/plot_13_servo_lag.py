"""
The servo-lag study
===================

``examples/servo_sweep.toml`` gives the laws rudders like real fins (±0.35 rad, a rate limit,
a 5-sample delay, a dead band, command steps and a first-order servo) and sweeps the servo time
constant T of both rudders. The full study (9 laws x 7 values x 20 samples) makes the figure and
the table of the real-rudders guide; this page runs a small version through the studies API:
3 laws x 4 values of T x 3 samples (the disturbance size drawn per sample), then draws the
sweep figure of ``auvsmc report`` (:func:`auvsmc.studies.sweep_plot.sweep_figure`).
"""

import tempfile
from pathlib import Path

import auvsmc
from auvsmc.files import SweepAxis
from auvsmc.studies import sweep_figure

# The repository's examples/ folder: this page runs in examples/gallery, a script from the root.
EXAMPLES = Path("..") if Path("../servo_sweep.toml").exists() else Path("examples")
paths = ("rudders.time_constant.0", "rudders.time_constant.1")
axis = paths[0]  # each swept field is a column; both rudders take the same value
study = auvsmc.Study(
    auvsmc.load(EXAMPLES / "servo_sweep.toml"),
    runs=3,
    axes=[SweepAxis(paths, (0.0, 0.02, 0.1, 0.2))],  # replaces the file's 7 values
    controllers=["asmc", "blc", "bartoszewicz-2"],
)
out = Path(tempfile.mkdtemp()) / "servo.parquet"
auvsmc.run_study(study, out, workers=1)
table = auvsmc.read_results(out)
print(
    table.groupby([axis, "controller"])["status"].value_counts().unstack(fill_value=0).to_string()
)
median = table[table["status"] == "ok"].pivot_table(
    index=axis, columns="controller", values="hf_amplitude_b_act", aggfunc="median"
)
print("median chattering amplitude of the bow rudder's position (rad):")
print(median.to_string(float_format="{:.2g}".format))

# %%
# The sweep figure: each headline metric against T, one line per law (median over the finished
# runs, 25-75 % band), and the share of failed runs in the last panel (a matplotlib Figure:
# ``fig.savefig("sweep.png")`` saves it).
fig = sweep_figure(table, axis)
