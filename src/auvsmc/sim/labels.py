"""One name and one unit per metric of :func:`auvsmc.sim.metrics.summary`, for every table,
plot and report (the CSV columns stay the metric keys), the headline metrics, and one long
name and unit per signal (SPEC §5) for the exports that carry units (:data:`SIGNAL_UNITS`).

Units: ``rad`` for angles and rudders, ``norm.`` for the normalized sway position, ``t`` for
normalized time (SPEC §1: time in vehicle lengths travelled); ``–`` for ratios. A signal's
unit attribute spells ``norm.`` out as ``normalized``.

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
    "HEADLINE_ACTUATED",
    "HEADLINE_METRICS",
    "METRIC_LABELS",
    "SIGNAL_UNITS",
    "headline_metrics",
    "latex_text",
    "metric_label",
    "signal_attrs",
    "signal_units",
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

#: The headline metrics where actuators are modelled (rudder limits, servo, delay, dead band or
#: quantisation): the applied rudder (position ``delta_*_act``: chattering amplitude, max abs,
#: saturated share) first, then the law's command, labelled ``command``
#: (:func:`metric_label` with ``actuated=True``). ``max_abs_*_act`` are not columns of a
#: study's results; :func:`auvsmc.studies.compare.compare` adds them to its single runs.
HEADLINE_ACTUATED = (
    "status",
    "rms_y",
    "rms_psi",
    "convergence_time_y",
    "convergence_time_psi",
    "hf_amplitude_s_act",
    "hf_amplitude_b_act",
    "max_abs_b_act",
    "saturated_s",
    "saturated_b",
    "hf_amplitude_s",
    "hf_amplitude_b",
    "max_abs_b",
)

#: The command metrics of the rudders (``<metric>_s``, ``<metric>_b``): labelled ``command``
#: where the applied rudder differs from it.
_COMMAND_METRICS = ("effort", "max_abs", "max_rate", "chattering", "hf_share", "hf_amplitude")


def headline_metrics(actuated: bool = False) -> tuple[str, ...]:
    """The headline metrics: :data:`HEADLINE_ACTUATED` where actuators are modelled (the
    applied rudder and the command differ), else :data:`HEADLINE_METRICS` (one rudder).

    Examples
    --------
    >>> headline_metrics(actuated=True)[5:8]
    ('hf_amplitude_s_act', 'hf_amplitude_b_act', 'max_abs_b_act')
    """
    return HEADLINE_ACTUATED if actuated else HEADLINE_METRICS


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
        # The applied rudder (position, SPEC §9) and the share of samples at a limit.
        labels[f"max_abs_{short}_act"] = (f"max abs {rud} applied", "rad")
        labels[f"chattering_{short}_act"] = (f"chattering index {rud} applied", "rad/t")
        labels[f"hf_share_{short}_act"] = (f"HF power share {rud} applied", "–")
        labels[f"hf_amplitude_{short}_act"] = (f"chattering amplitude {rud} applied", "rad")
        labels[f"saturated_{short}"] = (f"saturated share {rud}", "–")
    for i in (1, 2):
        labels[f"k_hat_{i}_final"] = (f"final K̂{i}", "norm.")
        labels[f"k_hat_{i}_max"] = (f"max K̂{i}", "norm.")
    return labels


#: Metric key -> (name, unit). The chattering *amplitude* (RMS above the cutoff, rad) and the
#: chattering *index* (total variation per unit time, rad/t) are two metrics with two names.
METRIC_LABELS: dict[str, tuple[str, str]] = {"status": ("status", ""), **_per_channel()}


def metric_label(key: str, unit: bool = True, actuated: bool = False) -> str:
    """The display name of metric ``key`` (with its unit in parentheses unless ``unit`` is
    false, or the metric has none); an unknown key is shown as it is. With ``actuated`` (the
    applied rudder differs from the command) a command metric says ``command``.

    Examples
    --------
    >>> metric_label("max_abs_b", actuated=True), metric_label("max_abs_b_act")
    ('max abs δb command (rad)', 'max abs δb applied (rad)')
    """
    name, symbol = METRIC_LABELS.get(key, (key, ""))
    if actuated and key.rsplit("_", 1)[0] in _COMMAND_METRICS and key[-2:] in ("_s", "_b"):
        name += " command"
    return f"{name} ({symbol})" if unit and symbol else name


#: Signal name (SPEC §5) -> (long name, unit), for every export that carries units (NetCDF,
#: MAT, the trajectory store). Normalized quantities (SPEC §1: lengths in vehicle lengths,
#: time in vehicle lengths travelled) have the unit ``normalized``; angles ``rad``; a
#: rate ``rad/t`` (per normalized time); the 0/1 saturation flags ``1``.
SIGNAL_UNITS: dict[str, tuple[str, str]] = {
    "t": ("time (vehicle lengths travelled)", "normalized"),
    "v": ("sway velocity v", "normalized"),
    "r": ("yaw rate r", "rad/t"),
    "psi": ("heading ψ", "rad"),
    "x_n": ("along-track position x_n", "normalized"),
    "y": ("cross-track position y", "normalized"),
    "y_m": ("measured cross-track position y_m", "normalized"),
    "psi_m": ("measured heading ψ_m", "rad"),
    "y_d": ("desired cross-track position y_d", "normalized"),
    "psi_d": ("desired heading ψ_d", "rad"),
    "e_y": ("cross-track error e_y", "normalized"),
    "e_psi": ("heading error e_ψ", "rad"),
    "s_1": ("sliding variable s_1", "normalized"),
    "s_2": ("sliding variable s_2", "rad/t"),
    "delta_s": ("stern rudder command δs", "rad"),
    "delta_b": ("bow rudder command δb", "rad"),
    "k_hat_1": ("adaptive gain K̂1 (ASMC)", "normalized"),
    "k_hat_2": ("adaptive gain K̂2 (ASMC)", "normalized"),
    "w_1": ("super-twisting integral w_1", "normalized"),
    "w_2": ("super-twisting integral w_2", "normalized"),
    "d_v": ("disturbance on v'", "normalized"),
    "d_r": ("disturbance on r'", "rad/t²"),
    "delta_s_act": ("stern rudder position δs (applied)", "rad"),
    "delta_b_act": ("bow rudder position δb (applied)", "rad"),
    "saturated_s": ("stern rudder at a limit (0/1)", "1"),
    "saturated_b": ("bow rudder at a limit (0/1)", "1"),
}


def signal_units(name: str) -> str:
    """The unit of signal ``name`` (SPEC §5); ``normalized`` for a signal not listed (a
    plug-in law's state).

    Examples
    --------
    >>> signal_units("psi"), signal_units("y"), signal_units("saturated_b")
    ('rad', 'normalized', '1')
    """
    return SIGNAL_UNITS.get(name, (name, "normalized"))[1]


def signal_attrs(name: str) -> dict[str, str]:
    """``{"units": ..., "long_name": ...}`` of signal ``name``, the attributes of an export.

    Examples
    --------
    >>> signal_attrs("delta_b")
    {'units': 'rad', 'long_name': 'bow rudder command δb'}
    """
    long_name, units = SIGNAL_UNITS.get(name, (name, "normalized"))
    return {"units": units, "long_name": long_name}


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
