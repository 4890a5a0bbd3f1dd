"""One name and one unit per metric of :func:`auvsmc.sim.metrics.summary`, for every table,
plot and report (the CSV columns stay the metric keys).

Units: ``rad`` for angles and rudders, ``norm.`` for the normalized sway position, ``t`` for
normalized time (SPEC §1: time in vehicle lengths travelled); ``–`` for ratios.

Examples
--------
>>> metric_label("hf_amplitude_b")
'chattering amplitude δb (rad)'
>>> metric_label("chattering_b")
'chattering index δb (rad/t)'
>>> metric_label("status")
'status'
"""

from __future__ import annotations

from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec

__all__ = [
    "HEADLINE_METRICS",
    "METRIC_LABELS",
    "latex_text",
    "metric_label",
    "metric_labels",
]

#: The headline metrics of a comparison: its ``metrics.md`` and ``metrics.tex`` tables
#: (:func:`auvsmc.studies.compare.compare`) and the CLI's terminal table of single runs.
HEADLINE_METRICS = (
    "status",
    "rms_y",
    "rms_psi",
    "convergence_time_y",
    "convergence_time_psi",
    "hf_amplitude_s",
    "hf_amplitude_b",
    "max_abs_b",
)


#: Short forms of the units of the specs, for table headers.
_SHORT_UNITS = {"normalized": "norm.", "rad per unit time": "rad/t"}


def _short(unit: str) -> str:
    return _SHORT_UNITS.get(unit, unit)


def metric_labels(spec: ModelSpec = PAPER_SPEC) -> dict[str, tuple[str, str]]:
    """Metric key -> (name, unit) for every metric of :func:`auvsmc.sim.metrics.summary` of a
    family, named and measured by its spec."""
    labels: dict[str, tuple[str, str]] = {"status": ("status", "")}
    t = "t" if spec.unit("t") == "normalized" else _short(spec.unit("t"))
    for ch in spec.outputs:
        unit, sym = _short(spec.unit(ch)), spec.symbols.get(ch, ch)
        err = f"e_{sym}"
        labels[f"iae_{ch}"] = (f"IAE {err}", f"{unit}·{t}")
        labels[f"ise_{ch}"] = (f"ISE {err}", f"{unit}²·{t}")
        labels[f"itae_{ch}"] = (f"ITAE {err}", f"{unit}·{t}²")
        labels[f"rms_{ch}"] = (f"RMS {err}", unit)
        labels[f"convergence_time_{ch}"] = (f"convergence time {sym}", t)
    for i in range(1, len(spec.surfaces) + 1):
        labels[f"reaching_time_s{i}"] = (f"reaching time s_{i}", t)
    for name, short in zip(spec.inputs, spec.input_keys, strict=True):
        rud, unit = spec.symbols.get(name, name), _short(spec.unit(name))
        labels[f"effort_{short}"] = (f"effort {rud}", f"{unit}²·{t}")
        labels[f"max_abs_{short}"] = (f"max abs {rud}", unit)  # no "|": Markdown tables
        labels[f"max_rate_{short}"] = (f"max rate {rud}", f"{unit}/{t}")
        labels[f"chattering_{short}"] = (f"chattering index {rud}", f"{unit}/{t}")
        labels[f"hf_share_{short}"] = (f"HF power share {rud}", "–")
        labels[f"hf_amplitude_{short}"] = (f"chattering amplitude {rud}", unit)
        labels[f"noise_sensitivity_{short}"] = (f"noise sensitivity {rud}", "–")
    for i in range(1, len(spec.surfaces) + 1):
        labels[f"k_hat_{i}_final"] = (f"final K̂{i}", "norm.")
        labels[f"k_hat_{i}_max"] = (f"max K̂{i}", "norm.")
    return labels


#: Metric key -> (name, unit) of the paper's family. The chattering *amplitude* (RMS above the
#: cutoff, rad) and the chattering *index* (total variation per unit time, rad/t) are two
#: metrics with two names.
METRIC_LABELS: dict[str, tuple[str, str]] = metric_labels(PAPER_SPEC)


def metric_label(key: str, unit: bool = True, spec: ModelSpec = PAPER_SPEC) -> str:
    """The display name of metric ``key`` of a family (with its unit in parentheses unless
    ``unit`` is false, or the metric has none); an unknown key is shown as it is."""
    labels = METRIC_LABELS if spec is PAPER_SPEC else metric_labels(spec)
    name, symbol = labels.get(key, (key, ""))
    return f"{name} ({symbol})" if unit and symbol else name


def latex_text(text: str) -> str:
    r"""``text`` (a metric label or a controller name) for a LaTeX table cell.

    Examples
    --------
    >>> print(latex_text("chattering amplitude δ_b (rad)"))
    chattering amplitude $\delta$\_b (rad)
    """
    for old, new in (
        ("_", r"\_"),
        ("δ", r"$\delta$"),
        ("ψ", r"$\psi$"),
        ("|", r"$|$"),
        ("²", r"$^2$"),
        ("–", "--"),
    ):
        text = text.replace(old, new)
    return text
