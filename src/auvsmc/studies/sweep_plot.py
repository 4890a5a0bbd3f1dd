"""Metrics against a swept numeric axis: one line per controller, failures shown.

A sweep study's results frame (one row per run, :func:`auvsmc.studies.storage.read_results`)
holds a column per swept field path and one per metric. :func:`sweep_curves` reduces it, for
one numeric axis and one metric, to the median and the 25-75 % band over the finished runs of
each controller at each value, with the count of failed runs; :func:`sweep_figure` draws one
panel per metric and a last panel with the share of failed runs, so that a law that fails is
seen failing rather than silently dropped. :func:`write_sweep_figures` writes a figure per
numeric swept axis for :func:`auvsmc.studies.report.write_report`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from auvsmc.io import check_new
from auvsmc.plots.style import controller_colors, save_figure

__all__ = [
    "SWEEP_METRICS",
    "numeric_axes",
    "sweep_curves",
    "sweep_figure",
    "write_sweep_figures",
]

#: The metrics plotted by default (those present in the frame): rudder chattering amplitude of
#: the rudder positions and the RMS tracking errors.
SWEEP_METRICS = ("hf_amplitude_s_act", "hf_amplitude_b_act", "rms_y", "rms_psi")

_LABELS = {
    "hf_amplitude_s_act": "chattering amplitude of δ_s,a (rad)",
    "hf_amplitude_b_act": "chattering amplitude of δ_b,a (rad)",
    "hf_amplitude_s": "chattering amplitude of δ_s (rad)",
    "hf_amplitude_b": "chattering amplitude of δ_b (rad)",
    "rms_y": "RMS e_y",
    "rms_psi": "RMS e_ψ (rad)",
}


def numeric_axes(frame: pd.DataFrame, columns: Sequence[str]) -> list[str]:
    """The swept columns of ``frame`` that hold numbers and take at least two values."""
    return [
        c
        for c in columns
        if c in frame
        and pd.api.types.is_numeric_dtype(frame[c])
        and not pd.api.types.is_bool_dtype(frame[c])
        and frame[c].nunique() > 1
    ]


def sweep_curves(frame: pd.DataFrame, axis: str, metric: str) -> pd.DataFrame:
    """Per controller and value of ``axis``: median, 25 % and 75 % quantiles of ``metric`` over
    the finished runs, and the numbers of runs and failed runs.

    Examples
    --------
    >>> f = pd.DataFrame({"controller": ["a"] * 4, "T": [0, 0, 1, 1],
    ...                   "status": ["ok", "ok", "ok", "diverged"], "m": [1.0, 3.0, 5.0, 9.0]})
    >>> sweep_curves(f, "T", "m")[["value", "median", "runs", "failed"]].to_numpy().tolist()
    [[0.0, 2.0, 2.0, 0.0], [1.0, 5.0, 2.0, 1.0]]
    """
    rows = []
    for (name, value), group in frame.groupby(["controller", axis], sort=True):
        finished = group.loc[group["status"] == "ok", metric].dropna()
        q25, q50, q75 = np.quantile(finished, [0.25, 0.5, 0.75]) if len(finished) else (np.nan,) * 3
        rows.append(
            {
                "controller": name,
                "value": float(value),  # type: ignore[arg-type]
                "median": q50,
                "q25": q25,
                "q75": q75,
                "runs": float(len(group)),
                "failed": float((group["status"] != "ok").sum()),
            }
        )
    return pd.DataFrame(rows)


def sweep_figure(frame: pd.DataFrame, axis: str, metrics: Sequence[str] = SWEEP_METRICS) -> Figure:
    """Each metric against ``axis``, one line per controller (median, 25-75 % band shaded),
    and the share of failed runs in the last panel (medians are over finished runs only)."""
    shown = [m for m in metrics if m in frame]
    names = list(dict.fromkeys(frame["controller"]))
    colors = controller_colors(names)
    fig = Figure(figsize=(8.0, 2.3 * (len(shown) + 1)), layout="constrained")
    axes = fig.subplots(len(shown) + 1, 1, sharex=True, squeeze=False)[:, 0]
    values = np.sort(frame[axis].unique().astype(float))
    positive = values[values > 0]
    for ax, metric in zip(axes, shown, strict=False):
        curves = sweep_curves(frame, axis, metric)
        for name in names:
            c = curves[curves["controller"] == name]
            ax.plot(c["value"], c["median"], marker="o", ms=3, color=colors[name], label=name)
            ax.fill_between(c["value"], c["q25"], c["q75"], color=colors[name], alpha=0.15)
        ax.set_ylabel(_LABELS.get(metric, metric), fontsize=8)
        if np.nanmin(curves["q25"].to_numpy(dtype=float), initial=np.inf) > 0:
            ax.set_yscale("log")
    fail_ax = axes[-1]
    curves = sweep_curves(frame, axis, shown[0] if shown else "status")
    for name in names:
        c = curves[curves["controller"] == name]
        share = 100.0 * c["failed"] / c["runs"]
        fail_ax.plot(c["value"], share, marker="x", color=colors[name], label=name)
    fail_ax.set_ylabel("failed runs (%)", fontsize=8)
    fail_ax.set_ylim(-5, 105)
    fail_ax.set_xlabel(axis)
    for ax in axes:
        ax.grid(True, linewidth=0.4, alpha=0.5)
        if len(positive) and values.min() >= 0 and positive.max() / positive.min() >= 20:
            # A wide positive range that may start at 0: logarithmic beyond the first step.
            ax.set_xscale("symlog", linthresh=float(positive.min()))
            ax.set_xlim(left=0.0)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(names), 5))
    fig.suptitle(f"metrics against {axis}: median over finished runs, 25-75 % shaded")
    return fig


def write_sweep_figures(
    frame: pd.DataFrame,
    columns: Sequence[str],
    out: Path,
    force: bool = False,
    metrics: Sequence[str] = SWEEP_METRICS,
    formats: Sequence[str] = ("png", "svg"),
) -> list[Path]:
    """Write ``sweep_<axis>.<format>`` in ``out`` for each numeric swept axis in ``columns``.

    An existing file is an error unless ``force`` (:func:`auvsmc.io.check_new`).
    """
    written: list[Path] = []
    for axis in numeric_axes(frame, columns):
        stem = "sweep_" + axis.replace(",", "+")
        for ext in formats:
            check_new(out / f"{stem}.{ext}", force)
        written += save_figure(sweep_figure(frame, axis, metrics), out, stem, formats)
    return written
