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

__all__ = [
    "HEADLINE_METRICS",
    "METRIC_LABELS",
    "latex_text",
    "metric_label",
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


def _per_channel() -> dict[str, tuple[str, str]]:
    labels: dict[str, tuple[str, str]] = {}
    for ch, sym, unit in (("y", "e_y", "norm."), ("psi", "e_ψ", "rad")):
        labels[f"iae_{ch}"] = (f"IAE {sym}", f"{unit}·t")
        labels[f"ise_{ch}"] = (f"ISE {sym}", f"{unit}²·t")
        labels[f"itae_{ch}"] = (f"ITAE {sym}", f"{unit}·t²")
        labels[f"rms_{ch}"] = (f"RMS {sym}", unit)
        labels[f"convergence_time_{ch}"] = (f"convergence time {'y' if ch == 'y' else 'ψ'}", "t")
    for i in (1, 2):
        labels[f"reaching_time_s{i}"] = (f"reaching time s_{i}", "t")
    for short in ("s", "b"):
        rud = f"δ{short}"
        labels[f"effort_{short}"] = (f"effort {rud}", "rad²·t")
        labels[f"max_abs_{short}"] = (f"max abs {rud}", "rad")  # no "|": Markdown tables
        labels[f"max_rate_{short}"] = (f"max rate {rud}", "rad/t")
        labels[f"chattering_{short}"] = (f"chattering index {rud}", "rad/t")
        labels[f"hf_share_{short}"] = (f"HF power share {rud}", "–")
        labels[f"hf_amplitude_{short}"] = (f"chattering amplitude {rud}", "rad")
        labels[f"noise_sensitivity_{short}"] = (f"noise sensitivity {rud}", "–")
    for i in (1, 2):
        labels[f"k_hat_{i}_final"] = (f"final K̂{i}", "norm.")
        labels[f"k_hat_{i}_max"] = (f"max K̂{i}", "norm.")
    return labels


#: Metric key -> (name, unit). The chattering *amplitude* (RMS above the cutoff, rad) and the
#: chattering *index* (total variation per unit time, rad/t) are two metrics with two names.
METRIC_LABELS: dict[str, tuple[str, str]] = {"status": ("status", ""), **_per_channel()}


def metric_label(key: str, unit: bool = True) -> str:
    """The display name of metric ``key`` (with its unit in parentheses unless ``unit`` is
    false, or the metric has none); an unknown key is shown as it is."""
    name, symbol = METRIC_LABELS.get(key, (key, ""))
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
