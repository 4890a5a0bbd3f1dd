"""
A Monte Carlo study and its report
==================================

``examples/montecarlo.toml`` draws the start, the parameter variation's phase and amplitude
and the disturbance's size and onset, with a fresh 40 dB noise realisation per sample; every
controller runs on the same samples (common random numbers). Here 6 samples x 4 controllers
in this process (the README's study is ``--runs 2500``: 10,000 runs, about 40 s on 2 cores),
stored as a Parquet dataset, then :func:`auvsmc.studies.report.write_report` writes the
statistics, failures, box plots and ``summary.md``.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import auvsmc
from auvsmc.studies import write_report

# The repository's examples/ folder: this page runs in examples/gallery, a script from the root.
EXAMPLES = Path("..") if Path("../montecarlo.toml").exists() else Path("examples")
work = Path(tempfile.mkdtemp())

study = auvsmc.Study(auvsmc.load(EXAMPLES / "montecarlo.toml"), runs=6)
outcome = auvsmc.run_study(study, work / "mc.parquet", workers=1)
table = auvsmc.read_results(work / "mc.parquet")
print(f"{len(table)} runs, status: {table['status'].value_counts().to_dict()}")
print(table.pivot(index="sample", columns="controller", values="hf_amplitude_b").round(3))

# %%
# The report: ``auvsmc report mc.parquet --out mc-report`` writes the same files.
written = write_report(work / "mc.parquet", work / "report")
print(sorted(p.name for p in written))
print((work / "report" / "summary.md").read_text()[:1200])

# %%
# The report's ``distributions.png`` has a box plot per headline metric; the table is a pandas
# DataFrame, so one of them by hand is:
fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
table.boxplot(column="hf_amplitude_b", by="controller", ax=ax)
ax.set_ylabel("chattering amplitude of delta_b (rad)")
fig.suptitle("")
plt.show()
