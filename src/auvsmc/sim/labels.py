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

from collections.abc import Mapping
from functools import cache
from types import MappingProxyType

from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec

__all__ = [
    "HEADLINE_ACTUATED",
    "HEADLINE_METRICS",
    "METRIC_LABELS",
    "SIGNAL_UNITS",
    "STATE_SIGNALS",
    "headline_metrics",
    "latex_text",
    "metric_label",
    "metric_labels",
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


#: Short forms of the units of the specs, for table headers.
_SHORT_UNITS = {"normalized": "norm.", "rad per unit time": "rad/t"}


def _short(unit: str) -> str:
    return _SHORT_UNITS.get(unit, unit)


@cache
def metric_labels(spec: ModelSpec = PAPER_SPEC) -> Mapping[str, tuple[str, str]]:
    """Metric key -> (name, unit) for every metric of :func:`auvsmc.sim.metrics.summary` of a
    family, named and measured by its spec (built once per spec, read-only)."""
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
        # The applied rudder (position, SPEC §9) and the share of samples at a limit.
        labels[f"max_abs_{short}_act"] = (f"max abs {rud} applied", unit)
        labels[f"chattering_{short}_act"] = (f"chattering index {rud} applied", f"{unit}/{t}")
        labels[f"hf_share_{short}_act"] = (f"HF power share {rud} applied", "–")
        labels[f"hf_amplitude_{short}_act"] = (f"chattering amplitude {rud} applied", unit)
        labels[f"saturated_{short}"] = (f"saturated share {rud}", "–")
    gain = "1/s" if spec.unit_system == "SI" else "norm."  # K̂ = R(S) / S: per unit time
    for i in range(1, len(spec.surfaces) + 1):
        labels[f"k_hat_{i}_final"] = (f"final K̂{i}", gain)
        labels[f"k_hat_{i}_max"] = (f"max K̂{i}", gain)
    return MappingProxyType(labels)


#: Metric key -> (name, unit) of the paper's family. The chattering *amplitude* (RMS above the
#: cutoff, rad) and the chattering *index* (total variation per unit time, rad/t) are two
#: metrics with two names.
METRIC_LABELS: Mapping[str, tuple[str, str]] = metric_labels(PAPER_SPEC)


def metric_label(
    key: str, unit: bool = True, actuated: bool = False, spec: ModelSpec = PAPER_SPEC
) -> str:
    """The display name of metric ``key`` of a family (with its unit in parentheses unless
    ``unit`` is false, or the metric has none); an unknown key is shown as it is. With
    ``actuated`` (the applied rudder differs from the command) a command metric says
    ``command``.

    Examples
    --------
    >>> metric_label("max_abs_b", actuated=True), metric_label("max_abs_b_act")
    ('max abs δb command (rad)', 'max abs δb applied (rad)')
    """
    labels = metric_labels(spec)
    name, symbol = labels.get(key, (key, ""))
    base, _, short = key.rpartition("_")
    if actuated and base in _COMMAND_METRICS and short in spec.input_keys:
        name += " command"
    return f"{name} ({symbol})" if unit and symbol else name


#: Signal name (SPEC §5) -> (long name, unit), for every export that carries units (NetCDF,
#: MAT, the trajectory store). Normalized quantities (SPEC §1: lengths in vehicle lengths,
#: time in vehicle lengths travelled) have the unit ``normalized``; angles ``rad``; a
#: rate ``rad/t`` (per normalized time); the 0/1 saturation flags ``1``.
#: Long name and unit of the controllers' state signals (the vehicle's come from its spec).
STATE_SIGNALS: dict[str, tuple[str, str]] = {
    "k_hat_1": ("adaptive gain K̂1 (ASMC)", "normalized"),
    "k_hat_2": ("adaptive gain K̂2 (ASMC)", "normalized"),
    "w_1": ("super-twisting integral w_1", "normalized"),
    "w_2": ("super-twisting integral w_2", "normalized"),
}
#: The controllers' states of an SI run (SPEC §10b): K̂ per second, the super-twisting integral
#: in the units of its surface's rate.
_SI_STATE_UNITS = {"k_hat_1": "1/s", "k_hat_2": "1/s", "w_1": "m/s²", "w_2": "rad/s²"}
#: Long name and unit of every signal of the paper family's runs (SPEC §5, §9), and of the
#: controllers' states.
SIGNAL_UNITS: dict[str, tuple[str, str]] = {
    **{n: (PAPER_SPEC.descriptions[n], PAPER_SPEC.unit(n)) for n in PAPER_SPEC.signal_names()},
    **STATE_SIGNALS,
}


def signal_units(name: str, spec: ModelSpec = PAPER_SPEC) -> str:
    """The unit of signal ``name`` (SPEC §5); ``normalized`` for a signal not listed (a
    plug-in law's state).

    Examples
    --------
    >>> signal_units("psi"), signal_units("y"), signal_units("saturated_b")
    ('rad', 'normalized', '1')
    """
    return signal_attrs(name, spec)["units"]


def signal_attrs(name: str, spec: ModelSpec = PAPER_SPEC) -> dict[str, str]:
    """``{"units": ..., "long_name": ...}`` of signal ``name``, the attributes of an export.

    Examples
    --------
    >>> signal_attrs("delta_b")
    {'units': 'rad', 'long_name': 'bow rudder command δb'}
    """
    if name in spec.descriptions:
        return {"units": spec.unit(name), "long_name": spec.descriptions[name]}
    long_name, units = STATE_SIGNALS.get(name, (name, spec.unit(name) or "normalized"))
    if spec.unit_system == "SI":
        units = _SI_STATE_UNITS.get(name, spec.unit(name) or "SI")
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
