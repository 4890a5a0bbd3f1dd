"""
A noise sweep
=============

``examples/noise_sweep.toml`` sweeps the SNR of both measured outputs from 60 to 20 dB (one
axis that sets two fields). Here 3 noise realisations per SNR (the file's 20 make the
README's table), 4 controllers, T = 20: 60 runs in this process. We plot the median
chattering index (TV/t) of δ_b against the SNR: the quantitative version of the paper's
Fig. 10. ``auvsmc report`` draws the same as ``noise_sensitivity.png``.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import auvsmc

# The repository's examples/ folder: this page runs in examples/gallery, a script from the root.
EXAMPLES = Path("..") if Path("../montecarlo.toml").exists() else Path("examples")
out = Path(tempfile.mkdtemp()) / "noise.parquet"
study = auvsmc.Study(auvsmc.load(EXAMPLES / "noise_sweep.toml"), runs=3)
auvsmc.run_study(study, out, workers=1)
table = auvsmc.read_results(out)
snr = "noise.y.snr_db"
median = table.pivot_table(index=snr, columns="controller", values="chattering_b", aggfunc="median")
print(median.round(0))

# %%
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for name in median.columns:
    ax.plot(median.index, median[name], "o-", label=name)
ax.set_yscale("log")
ax.invert_xaxis()
ax.set_xlabel("SNR of y and psi (dB)")
ax.set_ylabel("median TV/t of δ_b")
ax.legend()
plt.show()
