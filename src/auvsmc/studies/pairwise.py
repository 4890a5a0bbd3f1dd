"""Paired comparison of a study's controllers: how often A beats B, with a confidence interval.

Every controller of a study runs the same samples (common random numbers), so the runs of two
controllers with the same grid point and sample form a pair. :func:`pairwise` counts, for each
controller pair and headline metric, the share of pairs in which A's value is lower (better:
every headline metric is an error, a time or a chattering measure) and gives its 95 % Wilson
score interval (:func:`auvsmc.studies.statistics.wilson_interval`).

Failures are counted under a stated policy (:mod:`auvsmc.studies.statistics`): by default a
failed run ranks last, so a failure against a finished run is a loss and a double failure a
tie; with ``policy="exclude"`` a pair with a failed run is left out. Ties (equal values, both
infinite) are counted apart, and so are pairs where a finished run's metric is NaN.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from auvsmc.studies.statistics import CONFIDENCE, apply_policy, policy_text, wilson_interval

__all__ = ["CONFIDENCE", "pairwise", "pairwise_markdown"]


def pairwise(frame: pd.DataFrame, metrics: Sequence[str], policy: str = "last") -> pd.DataFrame:
    """Per grid point, controller pair (A before B in study order) and metric: the pairs
    (samples both ran), the runs of each that failed and of both, the decided pairs ``n``,
    A's wins, ties, A's share of wins among the decided pairs and its interval.

    Examples
    --------
    >>> rows = [
    ...     {"point": 0, "sample": s, "controller": c, "status": "ok", "m": v}
    ...     for s in range(4)
    ...     for c, v in (("a", s), ("b", 2.0))
    ... ]
    >>> table = pairwise(pd.DataFrame(rows), ["m"])
    >>> table[["a", "b", "n", "wins_a", "ties", "share_a"]].to_dict("records")
    [{'a': 'a', 'b': 'b', 'n': 3, 'wins_a': 2, 'ties': 1, 'share_a': 0.6666666666666666}]
    """
    shown = [m for m in metrics if m in frame]
    counted = apply_policy(frame.assign(failed=frame["status"] != "ok"), shown, "last")
    controllers = list(dict.fromkeys(frame["controller"]))
    records = []
    for point in sorted(frame["point"].unique()):
        here = counted[counted["point"] == point]
        columns = ["sample", "failed", *shown]
        by_ctrl = {c: here.loc[here["controller"] == c, columns] for c in controllers}
        for a, b in itertools.combinations(controllers, 2):
            joined = by_ctrl[a].merge(by_ctrl[b], on="sample", suffixes=("_a", "_b"))
            fa, fb = joined["failed_a"].to_numpy(bool), joined["failed_b"].to_numpy(bool)
            counts = {
                "pairs": len(joined),
                "failed_a": int(fa.sum()),
                "failed_b": int(fb.sum()),
                "failed_both": int((fa & fb).sum()),
            }
            for metric in shown:
                x = joined[f"{metric}_a"].to_numpy(dtype=float)
                y = joined[f"{metric}_b"].to_numpy(dtype=float)
                valid = ~(np.isnan(x) | np.isnan(y))
                if policy == "exclude":
                    valid &= ~(fa | fb)
                x, y = x[valid], y[valid]
                ties = int((x == y).sum())  # +inf == +inf: a double failure is a tie
                n = int(x.size) - ties
                wins = int((x < y).sum())
                share = wins / n if n else float("nan")
                low, high = wilson_interval(wins, n)
                records.append(
                    {
                        "point": point,
                        "a": a,
                        "b": b,
                        "metric": metric,
                        "policy": policy,
                        **counts,
                        "n": n,
                        "wins_a": wins,
                        "ties": ties,
                        "share_a": share,
                        "ci_low": low,
                        "ci_high": high,
                    }
                )
    columns = ["point", "a", "b", "metric", "policy", "pairs", "failed_a", "failed_b"]
    columns += ["failed_both", "n", "wins_a", "ties", "share_a", "ci_low", "ci_high"]
    return pd.DataFrame.from_records(records, columns=columns)


def pairwise_markdown(pairs: pd.DataFrame, point_labels: Sequence[str]) -> list[str]:
    """The paired comparison as Markdown: share of samples in which A beats B, under the
    failure policy of ``pairs``."""
    if pairs.empty:
        return []
    policy = str(pairs["policy"].iloc[0])
    rule = (
        "a failure against a finished run is a loss, a double failure a tie"
        if policy == "last"
        else "pairs with a failed run are left out"
    )
    lines = [
        "## Paired comparison",
        "",
        f"Share of samples in which the first controller has the lower (better) value, with "
        f"its {100 * CONFIDENCE:.0f} % Wilson interval, among the decided pairs (ties left "
        f"out; counts in `pairwise.csv`). Failure policy: {policy_text(policy)}: {rule}. "
        "Both run the same samples, so each sample is a pair.",
        "",
    ]
    records: list[dict[Any, Any]] = pairs.to_dict("records")
    for point in sorted({int(r["point"]) for r in records}):
        if len(point_labels) > 1:
            lines += [f"### {point_labels[point]}", ""]
        rows: dict[str, dict[str, str]] = {}
        for r in (r for r in records if int(r["point"]) == point):
            cells = rows.setdefault(f"{r['a']} vs {r['b']}", {"A vs B": f"{r['a']} vs {r['b']}"})
            cells[str(r["metric"])] = (
                f"{100 * r['share_a']:.0f} % [{100 * r['ci_low']:.0f}, {100 * r['ci_high']:.0f}]"
                if r["n"]
                else "–"
            )
        lines += [pd.DataFrame(list(rows.values())).to_markdown(index=False), ""]
    return lines
