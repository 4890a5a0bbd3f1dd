"""The Markdown sections of a study report's ``summary.md``: failures with their intervals, the
failure drivers, the headline statistics under the failure policy, and the ranking.

Each function takes the tables of :class:`auvsmc.studies.report.Analysis` and returns the
section's lines; :func:`auvsmc.studies.report.write_report` joins them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from auvsmc.studies.drivers import Driver
from auvsmc.studies.statistics import CONFIDENCE, STATUSES, policy_text

__all__ = [
    "STARTS_ON_REFERENCE",
    "drivers_section",
    "failures_section",
    "fmt",
    "headline_section",
    "ranking_section",
    "share_cell",
]

#: What a convergence cell says for a channel whose error is within the tolerance from t = 0.
STARTS_ON_REFERENCE = "— (on the reference from t = 0)"
_LEVEL = f"{100 * CONFIDENCE:.0f} %"
_FAIL_COLUMNS = ("point", "controller", "runs", "failed", "failure_rate", "ci_low", "ci_high")


def fmt(value: float) -> str:
    """A number in 3 significant digits; ``∞``, ``-∞``, ``–`` (undefined)."""
    if not np.isfinite(value):
        return "∞" if value > 0 else ("-∞" if value < 0 else "–")
    return f"{value:.3g}"


def share_cell(share: float, low: float, high: float) -> str:
    """A share and its interval in percent, e.g. ``70.5 % [63.8, 76.4]``."""
    if math.isnan(share):
        return "–"
    return f"{100 * share:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def _point_heading(point: int, point_labels: Sequence[str]) -> list[str]:
    return [f"### {point_labels[point]}", ""] if len(point_labels) > 1 else []


def failures_section(fails: pd.DataFrame, point_labels: Sequence[str]) -> list[str]:
    """Runs per stop reason and the failure rate with its Wilson interval, per grid point."""
    lines = [
        "## Failures",
        "",
        f"Runs per stop reason; failure rate = share of runs not `ok`, with its {_LEVEL} "
        "Wilson score interval.",
        "",
    ]
    reasons = [c for c in fails.columns if c in STATUSES or c not in _FAIL_COLUMNS]
    reasons = [c for c in reasons if c == "ok" or fails[c].sum() > 0]
    table = fails[["controller", "runs", *reasons]].copy()
    table.insert(0, "grid point", [point_labels[int(p)] for p in fails["point"]])
    table["failure rate"] = [
        share_cell(r, lo, hi)
        for r, lo, hi in zip(fails["failure_rate"], fails["ci_low"], fails["ci_high"], strict=True)
    ]
    if len(point_labels) == 1:
        table = table.drop(columns=["grid point"])
    return [*lines, table.to_markdown(index=False), ""]


def drivers_section(table: pd.DataFrame, driver: Driver | None, pooled: int) -> list[str]:
    """The failure drivers: the field that moves failure most, and its binned rates."""
    lines = ["## Failure drivers", ""]
    if table.empty:
        return [*lines, "The study draws no numeric field that varies.", ""]
    where = f", pooled over the {pooled} grid points" if pooled > 1 else ""
    lines += [
        f"Failure rate in quantile bins of each drawn field{where}, with its {_LEVEL} Wilson "
        "interval: `failure_drivers.csv`, ![failure drivers](failure_drivers.png).",
        "",
    ]
    if driver is None:
        return [*lines, "No drawn field changes any failure rate across its bins.", ""]
    lines += [f"**{driver.sentence()}.**", ""]
    part = table[table["field"] == driver.field]
    rows = []
    for ctrl, group in part.groupby("controller", sort=False):
        cells = {"controller": str(ctrl)}
        for _, r in group.iterrows():
            cells[f"[{fmt(r['low'])}, {fmt(r['high'])}]"] = share_cell(
                r["failure_rate"], r["ci_low"], r["ci_high"]
            )
        rows.append(cells)
    return [*lines, f"Failure rate per bin of `{driver.field}`:", "", _markdown(rows), ""]


def _markdown(rows: Sequence[Mapping[str, str]]) -> str:
    return str(pd.DataFrame(list(rows)).fillna("–").to_markdown(index=False))


def _cell(r: pd.Series, policy: str) -> str:
    # last: median [p5, p95] of every run (+inf for failed ones); exclude: mean ± std of the
    # finite values of the finished runs, and their percentiles.
    inf = f", ∞ {int(r['n_inf'])}" if r["n_inf"] else ""
    if r["n"] + r["n_inf"] == 0:
        return "–"
    if policy == "last" or r["n"] == 0:
        return f"{fmt(r['p50'])} [{fmt(r['p5'])}, {fmt(r['p95'])}]{inf}"
    return f"{fmt(r['mean'])} ± {fmt(r['std'])} [{fmt(r['p5'])}, {fmt(r['p95'])}]{inf}"


def headline_section(
    stats: pd.DataFrame,
    metrics: Sequence[str],
    point_labels: Sequence[str],
    policy: str,
    starts: Mapping[tuple[int, str], Sequence[str]],
) -> list[str]:
    """The headline metrics under the failure policy: one table per grid point, a row per
    controller; ``starts`` gives per (point, controller) the channels whose convergence time
    is 0 in every finished run."""
    what = (
        "median [5th, 95th percentile] over all runs; a failed run counts as +∞ (ranks last)"
        if policy == "last"
        else "mean ± std of the finite values [5th, 95th percentile] over the finished runs "
        "only (failed runs excluded; the column `runs counted` says how many)"
    )
    lines = [
        "## Headline metrics",
        "",
        f"{what}; ∞ n = runs counted as +∞ (never converged, or failed). "
        f"{STARTS_ON_REFERENCE}: the error is within the tolerance from t = 0 in every "
        "finished run (e.g. the scenario starts on the reference), so a convergence time of "
        "0 would measure nothing.",
        "",
    ]
    for point in sorted(stats["point"].unique()) if not stats.empty else []:
        part = stats[(stats["point"] == point) & stats["metric"].isin(list(metrics))]
        lines += _point_heading(int(point), point_labels)
        rows = []
        for ctrl, group in part.groupby("controller", sort=False):
            first = group.iloc[0]
            counted = (
                f"all {int(first['runs'])}"
                if policy == "last"
                else f"{int(first['finished'])} of {int(first['runs'])} finished"
            )
            cells = {"controller": str(ctrl), "runs counted": counted}
            for metric in metrics:
                row = group[group["metric"] == metric]
                channel = metric.removeprefix("convergence_time_")
                if metric.startswith("convergence_time_") and channel in starts.get(
                    (int(point), str(ctrl)), ()
                ):
                    cells[metric] = STARTS_ON_REFERENCE
                elif not row.empty:
                    cells[metric] = _cell(row.iloc[0], policy)
            rows.append(cells)
        lines += [_markdown(rows), ""]
    return lines


def ranking_section(ranks: pd.DataFrame, point_labels: Sequence[str]) -> list[str]:
    """Each controller's probability of being best per headline metric, per grid point."""
    if ranks.empty:
        return []
    policy = str(ranks["policy"].iloc[0])
    lines = [
        "## Ranking",
        "",
        "Probability of being best per metric: the lowest mean rank over the samples (each "
        "sample ranks the laws, ties share a rank), by a seeded paired bootstrap over the "
        f"samples, {policy_text(policy)}: ![rank probabilities](rank_probabilities.png)"
        " (data: `rank_probabilities.csv`).",
        "",
    ]
    for point in sorted(ranks["point"].unique()):
        part = ranks[ranks["point"] == point]
        lines += _point_heading(int(point), point_labels)
        rows = []
        for metric, group in part.groupby("metric", sort=False):
            cells = {"metric": str(metric), "samples": str(int(group["samples"].iloc[0]))}
            for ctrl, p in zip(group["controller"], group["p_best"], strict=True):
                cells[str(ctrl)] = "–" if math.isnan(p) else f"{100 * p:.0f} %"
            rows.append(cells)
        lines += [_markdown(rows), ""]
    return lines
