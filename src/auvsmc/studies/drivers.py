"""Failure drivers of a Monte Carlo study: the failure rate in bins of each drawn field.

A study draws each field of its ``[uncertainty]`` per sample (one column of the results per
drawn path, :attr:`auvsmc.studies.definition.StudyDefinition.uncertainty`). For each numeric
drawn field and controller, :func:`failure_drivers` cuts the field's values into quantile bins
(one bin per value when it takes at most ``bins`` values) and gives the failure rate in each,
with its 95 % Wilson interval; the runs of every grid point are pooled (a sweep's axes have
their own figures, :mod:`auvsmc.studies.sweep_plot`). :func:`strongest_driver` names the field
whose bins move one controller's failure rate most, and :func:`drivers_figure` draws the rate
against each field, one line per controller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from auvsmc.plots.style import controller_colors
from auvsmc.studies.statistics import wilson_interval

__all__ = ["DRIVER_BINS", "Driver", "drivers_figure", "failure_drivers", "strongest_driver"]

#: Quantile bins per drawn field.
DRIVER_BINS = 5
_COLUMNS = ["field", "controller", "bin", "low", "high", "runs", "failed", "failure_rate"]


@dataclass(frozen=True)
class Driver:
    """The drawn field that moves one controller's failure rate most: the lowest and highest
    binned rate of that controller (``spread`` = their difference)."""

    field: str
    controller: str
    lowest: float
    highest: float

    @property
    def spread(self) -> float:
        return self.highest - self.lowest

    def sentence(self) -> str:
        """The finding in words, e.g. ``rudders.time_constant.1 moves failure most: asmc
        0 % → 100 % across its bins``."""
        return (
            f"`{self.field}` moves failure most: {self.controller} fails "
            f"{100 * self.lowest:.0f} % → {100 * self.highest:.0f} % across its bins"
        )


def _bins(values: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each value's bin index and the bins' lower and upper ends: one bin per distinct value
    if there are at most ``bins``, else quantile bins (merged where quantiles coincide)."""
    distinct = np.unique(values)
    if distinct.size <= bins:
        return np.searchsorted(distinct, values), distinct, distinct
    edges = np.unique(np.quantile(values, np.linspace(0.0, 1.0, bins + 1)))
    index = np.searchsorted(edges[1:-1], values, side="right")
    return index, edges[:-1], edges[1:]


def failure_drivers(
    frame: pd.DataFrame, fields: Sequence[str], bins: int = DRIVER_BINS
) -> pd.DataFrame:
    """Per numeric drawn field, controller and bin of the field: its ends, runs, failed runs
    (status not ``ok``), the failure rate and its Wilson interval (``ci_low``, ``ci_high``).

    Examples
    --------
    >>> f = pd.DataFrame({"controller": ["a"] * 4, "T": [0.0, 0.0, 1.0, 1.0],
    ...                   "status": ["ok", "ok", "ok", "singular"]})
    >>> failure_drivers(f, ["T"])[["bin", "low", "runs", "failed"]].to_numpy().tolist()
    [[0.0, 0.0, 2.0, 0.0], [1.0, 1.0, 2.0, 1.0]]
    """
    records = []
    for name in fields:
        if name not in frame or not pd.api.types.is_numeric_dtype(frame[name]):
            continue
        rows = frame[np.isfinite(frame[name].to_numpy(dtype=float))]
        values = rows[name].to_numpy(dtype=float)
        if np.unique(values).size < 2:
            continue  # a field that does not vary drives nothing
        index, low, high = _bins(values, bins)
        failed = (rows["status"] != "ok").to_numpy()
        controllers = rows["controller"].to_numpy()
        for ctrl in dict.fromkeys(controllers):
            mine = controllers == ctrl
            for b in range(low.size):
                inside = mine & (index == b)
                n, k = int(inside.sum()), int(failed[inside].sum())
                if not n:
                    continue
                ci = wilson_interval(k, n)
                records.append(
                    [name, ctrl, b, low[b], high[b], n, k, k / n, ci[0], ci[1]],
                )
    return pd.DataFrame(records, columns=[*_COLUMNS, "ci_low", "ci_high"])


def strongest_driver(table: pd.DataFrame) -> Driver | None:
    """The field and controller with the largest spread of binned failure rate (the first
    in table order among equals); ``None`` if no rate moves at all."""
    best: Driver | None = None
    for (name, ctrl), group in table.groupby(["field", "controller"], sort=False):
        rates = group["failure_rate"].to_numpy(dtype=float)
        found = Driver(str(name), str(ctrl), float(rates.min()), float(rates.max()))
        if found.spread > 0 and (best is None or found.spread > best.spread):
            best = found
    return best


def drivers_figure(table: pd.DataFrame, driver: Driver | None = None) -> Figure:
    """One panel per drawn field: the failure rate of each bin against the bin's middle, one
    line per controller, the 95 % Wilson interval as error bars; the strongest field's title
    says so."""
    fields = list(dict.fromkeys(table["field"]))
    controllers = list(dict.fromkeys(table["controller"]))
    colors = controller_colors(controllers)
    cols = min(len(fields), 2)
    rows = math.ceil(len(fields) / cols)
    fig = Figure(figsize=(5.2 * cols, 3.0 * rows + 0.9), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, name in zip(axes, fields, strict=False):
        part = table[table["field"] == name]
        for j, ctrl in enumerate(controllers):
            mine = part[part["controller"] == ctrl]
            if mine.empty:
                continue
            x = 0.5 * (mine["low"].to_numpy() + mine["high"].to_numpy())
            width = float(np.ptp(part[["low", "high"]].to_numpy())) or 1.0
            x = x + (j - (len(controllers) - 1) / 2) * 0.01 * width  # bars side by side
            rate = 100 * mine["failure_rate"].to_numpy()
            err = 100 * np.abs(mine[["ci_low", "ci_high"]].to_numpy().T - rate / 100)
            ax.errorbar(x, rate, yerr=err, marker="o", ms=4, capsize=2, color=colors[ctrl])
            ax.plot([], [], marker="o", color=colors[ctrl], label=ctrl)
        strongest = driver is not None and driver.field == name
        ax.set_title(f"{name}{' (moves failure most)' if strongest else ''}", fontsize=9)
        ax.set_xlabel(f"{name} (bin middle)", fontsize=8)
        ax.set_ylabel("failed runs (%)", fontsize=8)
        ax.set_ylim(-5, 105)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(fields) :]:
        ax.set_visible(False)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 5))
    fig.suptitle(
        "Failure rate per quantile bin of each drawn field\n(95 % Wilson interval)", fontsize=10
    )
    return fig
