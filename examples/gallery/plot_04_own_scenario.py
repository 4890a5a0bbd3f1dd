"""
A scenario of your own
======================

Test conditions go in a TOML scenario file: here a smooth heading step of 0.5 rad at t = 2
under a band-limited random disturbance and sensor noise on y, with no parameter variation,
T = 10 (so the metric windows start earlier than the paper's [15, T]). The file is validated
with every error at once (:func:`auvsmc.files.scenario_file.loads`); the same text in
``my.toml`` runs with ``auvsmc run my.toml --controller asmc --out asmc.csv``. Every field is
listed in the :doc:`scenario-file reference <../reference/scenario_file>`.
"""

import matplotlib.pyplot as plt

import auvsmc
from auvsmc.files import ConfigError, loads

TEXT = """
seed = 4
duration = 10.0
variation = false                 # `false` switches an optional part off

[[reference.psi]]                 # a heading step of 0.5 rad, smooth (C2), at t = 2
kind = "smooth_step"
height = 0.5
start = 2.0
rise = 1.5

[[disturbances]]
kind = "random"                   # band-limited (random-phase multisine), seeded
std = 0.2
bandwidth = 3.0

[noise.y]
std = 0.01

[metrics]                         # the default [15, T] window is empty for T = 10
steady_start = 6.0
chattering_start = 4.0

[controllers.asmc]
[controllers.blc-thin]            # any label, with the law it runs
law = "blc"
phi = 0.02
"""
spec = loads(TEXT, source="my.toml")
fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
for label, ctrl in spec.controllers.items():
    res = auvsmc.simulate(spec.scenario, ctrl, seed=spec.seed)
    m = spec.metrics.summary(res)
    print(f"{label:9s} {res.status}  RMS e_psi [6, 10] = {m['rms_psi']:.4f} rad")
    ax.plot(res.t, res.psi, label=label)
ax.plot(res.t, res.psi_d, "k--", lw=1, label="psi_d")
ax.set_xlabel("t (normalized)")
ax.set_ylabel("psi (rad)")
ax.legend()
plt.show()

# %%
# A file with mistakes is refused with every error, its field path and what is allowed:
try:
    loads("[noise.y]\nsnr = 30\n[controllers.blc]\nphi = -1\n", source="bad.toml")
except ConfigError as exc:
    print(exc)
