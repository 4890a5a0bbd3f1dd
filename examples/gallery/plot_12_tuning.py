"""
Tuning a law
============

``auvsmc tune`` (here :func:`auvsmc.tune`) tunes one controller's gains with optuna, each
trial scored on the same Monte Carlo samples (common random numbers). This page tunes the
boundary-layer law's gains ``k`` (both channels) and ``phi`` for one weighted objective,
``rms_y + rms_psi + 0.1 hf_amplitude_b``, with a tiny budget so that it runs in seconds: 6
trials x 3 samples of a 2 s run (the parameter-variation phase and amplitude drawn per sample),
then 3 holdout samples that no trial saw. ``examples/tune_blc_weighted.toml`` is the full-size
version (100 trials x 16 samples of the 20 s paper run); the tuning guide has its results.
"""

import matplotlib.pyplot as plt
import optuna

from auvsmc.files import validate
from auvsmc.tuning import tune

optuna.logging.set_verbosity(optuna.logging.WARNING)  # no line per trial

# The paper scenario, 2 s long; the metric windows inside the run (SPEC §6's [15, T] and
# [12, T] would be empty for T = 2).
spec = validate(
    {
        "seed": 0,
        "duration": 2.0,
        "metrics": {"steady_start": 1.0, "chattering_start": 1.0},
        "uncertainty": {
            "variation.phase": {"dist": "uniform", "low": 0.0, "high": 6.283185307179586},
            "variation.amplitude": {"dist": "uniform", "low": 0.3, "high": 0.7},
        },
        "controllers": {"blc": {}},
    },
    "gallery",
)
study, trials = tune(
    spec,
    "blc",
    trials=6,
    samples=3,
    holdout=3,
    seed=0,
    sampler="tpe",
    objective={"rms_y": 1.0, "rms_psi": 1.0, "hf_amplitude_b": 0.1},
    space={
        "controllers.blc.k": {"low": 1.0, "high": 30.0, "log": True},
        "controllers.blc.phi": {"low": 0.01, "high": 1.0, "log": True},
    },
)
shown = ["number", "controllers.blc.k", "controllers.blc.phi", "objective", "rms_y", "rms_psi"]
print(trials[[*shown, "hf_amplitude_b"]].round(4).to_string(index=False))
best = {name: round(value, 3) for name, value in study.best_params.items()}
print(f"best gains: {best}; objective {study.best_value:.4f}")

# %%
# Left: each trial's objective, and the best so far. Right: where the trials fell in the
# (k, phi) plane, coloured by their objective. With 6 trials this is only a demonstration: the
# sampler has barely started to learn the landscape.
value = trials["objective"]
fig, (ax, plane) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
ax.plot(trials["number"], value, "o", label="trial")
ax.plot(trials["number"], value.cummin(), "-", label="best so far")
ax.set_xlabel("trial")
ax.set_ylabel("rms_y + rms_psi + 0.1 hf_amplitude_b")
ax.set_yscale("log")
ax.legend()
points = plane.scatter(
    trials["controllers.blc.k"], trials["controllers.blc.phi"], c=value, cmap="viridis_r"
)
plane.set_xscale("log")
plane.set_yscale("log")
plane.set_xlabel("k (both channels)")
plane.set_ylabel("phi")
fig.colorbar(points, ax=plane, label="objective")
plt.show()
