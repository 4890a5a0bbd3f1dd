"""The statistics of a study's results under a stated failure policy: intervals, counts, ranks.

Owns how a failed run (status other than ``ok``) enters every number of a report:

- :data:`POLICIES`: ``"last"`` (the default) counts a failed run's metric as ``+inf``, the worst
  value of a lower-is-better metric, so that it ranks last and order statistics (median,
  quantiles) stay defined over *all* samples; ``"exclude"`` leaves failed runs out, and every
  table then says over how many of the runs it is (:func:`policy_text`);
- :func:`wilson_interval`: the 95 % Wilson score interval of a share (``scipy.stats``);
- :func:`failures`: per grid point and controller, the runs per stop reason and the failure
  rate with its interval;
- :func:`statistics`: per grid point, controller and metric, counts and order statistics;
- :func:`rank_probabilities`: each controller's probability of being best on a metric (the
  lowest mean rank over the samples), by a seeded paired bootstrap over the samples;
- :func:`starts_on_reference`: the convergence channels whose error is within the tolerance
  from the start (a convergence time of 0 says nothing about the law).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as scipy_stats

from auvsmc.errors import InputError
from auvsmc.sim.families import families
from auvsmc.sim.metrics import summary_columns

__all__ = [
    "BOOTSTRAP_REPLICATES",
    "CONFIDENCE",
    "POLICIES",
    "STATUSES",
    "apply_policy",
    "failures",
    "metric_names",
    "paired_values",
    "policy_text",
    "rank_probabilities",
    "rank_table",
    "sample_ranks",
    "starts_on_reference",
    "statistics",
    "wilson_interval",
]

#: Confidence level of every interval of a report.
CONFIDENCE = 0.95
#: The failure policies: ``last`` (a failed run's metric is +inf) or ``exclude``.
POLICIES = ("last", "exclude")
#: The stop reasons of a run, ``ok`` first (a run's ``status``).
STATUSES = ("ok", "singular", "diverged", "invalid", "error")
#: Replicates of the rank bootstrap.
BOOTSTRAP_REPLICATES = 2000
#: Metrics for which no value is "worse": a failed run is left out of them under either policy.
_UNORDERED = ("k_hat_1_final", "k_hat_1_max", "k_hat_2_final", "k_hat_2_max")
_PERCENTILES = (5, 25, 50, 75, 95)
_BATCH = 250  # bootstrap replicates per batch: bounds the memory of the resampled values


def metric_names(frame: pd.DataFrame) -> list[str]:
    """The metric columns of a results frame, in :func:`~auvsmc.sim.metrics.summary` order
    (of whichever registered vehicle family's study it holds)."""
    known = dict.fromkeys(m for f in families() for m in summary_columns(f.spec))
    return [m for m in known if m != "status" and m in frame]


def _check(policy: str) -> None:
    if policy not in POLICIES:
        raise InputError(f"failure policy: must be one of {', '.join(POLICIES)}, got {policy!r}")


def policy_text(policy: str, finished: int | None = None, runs: int | None = None) -> str:
    """The sentence a table states its failure policy in.

    Examples
    --------
    >>> policy_text("last")
    'over all runs; a failed run counts as +∞ (ranks last)'
    >>> policy_text("exclude", 59, 200)
    'over 59 of 200 finished runs (failed runs excluded)'
    """
    _check(policy)
    if policy == "last":
        return "over all runs; a failed run counts as +∞ (ranks last)"
    if finished is None or runs is None:
        return "over the finished runs only (failed runs excluded)"
    return f"over {finished} of {runs} finished runs (failed runs excluded)"


def apply_policy(frame: pd.DataFrame, metrics: Sequence[str], policy: str) -> pd.DataFrame:
    """``frame`` with the failed runs' ``metrics`` set to ``+inf`` (``last``) or its failed
    rows dropped (``exclude``); metrics without a worse direction (adaptive gains) are NaN in
    failed rows under ``last``."""
    _check(policy)
    failed = frame["status"] != "ok"
    if policy == "exclude":
        return frame[~failed]
    out = frame.copy()
    for metric in metrics:
        out[metric] = out[metric].astype(float)
        out.loc[failed, metric] = math.nan if metric in _UNORDERED else math.inf
    return out


def wilson_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of the share ``k / n`` (NaN, NaN when ``n`` is 0).

    Examples
    --------
    >>> [round(v, 4) for v in wilson_interval(7, 10)]
    [0.3968, 0.8922]
    """
    if n <= 0:
        return math.nan, math.nan
    ci = scipy_stats.binomtest(int(k), int(n)).proportion_ci(
        confidence_level=confidence, method="wilson"
    )
    return float(ci.low), float(ci.high)


def failures(frame: pd.DataFrame) -> pd.DataFrame:
    """Per ``point`` and ``controller``: runs, runs per stop reason (:data:`STATUSES`, then any
    other), failed runs, the failure rate and its 95 % Wilson interval."""
    counts = frame.groupby(["point", "controller"])["status"].value_counts().unstack(fill_value=0)
    for status in STATUSES:
        if status not in counts:
            counts[status] = 0
    counts = counts[[*STATUSES, *(c for c in counts if c not in STATUSES)]]
    counts.insert(0, "runs", counts.sum(axis=1))
    counts["failed"] = counts["runs"] - counts["ok"]
    counts["failure_rate"] = counts["failed"] / counts["runs"]
    bounds = [wilson_interval(k, n) for k, n in zip(counts["failed"], counts["runs"], strict=True)]
    counts["ci_low"] = [b[0] for b in bounds]
    counts["ci_high"] = [b[1] for b in bounds]
    counts.columns.name = None
    return counts.reset_index()


def _percentiles(values: np.ndarray) -> np.ndarray:
    """:data:`_PERCENTILES` of ``values`` (linear interpolation), where +inf may be among them:
    numpy's ``inf - inf`` between two infinite neighbours would give NaN, so +inf is replaced
    by a huge finite stand-in and any result at its scale read back as +inf."""
    huge = 1e300  # far beyond any metric; the interpolation between it and x stays finite
    out = np.percentile(np.where(np.isposinf(values), huge, values), _PERCENTILES)
    return np.where(out >= huge / 2, math.inf, out)


def _record(values: np.ndarray, runs: int, finished: int) -> dict[str, Any]:
    """Counts and statistics of one metric's counted values (NaN: undefined, left out)."""
    defined = values[~np.isnan(values)]
    finite = defined[np.isfinite(defined)]
    record: dict[str, Any] = {
        "runs": runs,
        "finished": finished,
        "n": finite.size,
        "n_inf": int(np.isinf(defined).sum()),
    }
    if finite.size:
        record.update(mean=finite.mean(), std=finite.std(ddof=1) if finite.size > 1 else math.nan)
    if defined.size:
        # Order statistics over every counted value, +inf included: a median of a set with
        # failed runs ranked last is still a median of all the samples.
        record.update(min=defined.min(), max=defined.max())
        for q, v in zip(_PERCENTILES, _percentiles(defined), strict=True):
            record[f"p{q}"] = v
    return record


def statistics(frame: pd.DataFrame, policy: str = "last") -> pd.DataFrame:
    """Per ``point``, ``controller`` and metric: the failure policy, runs, finished runs,
    ``n`` finite values, ``n_inf`` infinite ones (never converged, or failed under ``last``),
    the mean and standard deviation of the finite values, and the minimum, 5/25/50/75/95th
    percentiles and maximum of every counted value (``inf`` when more than that share is)."""
    metrics = metric_names(frame)
    counted = apply_policy(frame, metrics, policy)
    records = []
    for (point, ctrl), group in frame.groupby(["point", "controller"], sort=True):
        finished = int((group["status"] == "ok").sum())
        part = counted[(counted["point"] == point) & (counted["controller"] == ctrl)]
        for metric in metrics:
            record: dict[str, Any] = {"point": point, "controller": ctrl, "metric": metric}
            record["policy"] = "exclude" if metric in _UNORDERED else policy
            values = part[metric].to_numpy(dtype=float)
            records.append(record | _record(values, len(group), finished))
    columns = ["point", "controller", "metric", "policy", "runs", "finished", "n", "n_inf"]
    columns += ["mean", "std", "min", *(f"p{q}" for q in _PERCENTILES), "max"]
    return pd.DataFrame.from_records(records, columns=columns)


def paired_values(
    frame: pd.DataFrame, metric: str, controllers: Sequence[str], policy: str
) -> np.ndarray:
    """One grid point's ``metric`` as a (samples, controllers) array under ``policy``: a row
    per sample that every controller ran (NaN where a run is excluded or undefined)."""
    counted = apply_policy(frame, [metric], policy)
    table = counted.pivot_table(index="sample", columns="controller", values=metric, dropna=False)
    ran = frame.pivot_table(index="sample", columns="controller", values="status", aggfunc="count")
    complete = ran.reindex(columns=list(controllers)).notna().all(axis=1)
    table = table.reindex(index=ran.index[complete], columns=list(controllers))
    return np.asarray(table.to_numpy(dtype=float))


def _best_shares(means: np.ndarray) -> np.ndarray:
    """Per replicate (rows) a share of 1 for the controller with the lowest mean rank, split
    equally among ties; a replicate where no controller has a value counts for none."""
    filled = np.where(np.isnan(means), np.inf, means)
    best = filled.min(axis=1, keepdims=True)
    winners = (filled == best) & ~np.isnan(means)
    count = winners.sum(axis=1, keepdims=True)
    return np.divide(winners, count, out=np.zeros(winners.shape), where=count > 0)


def sample_ranks(values: np.ndarray) -> np.ndarray:
    """Each sample's ranks of the controllers (1 = lowest value; ties share the average rank,
    so runs at +inf, failed under ``last``, share the last places; NaN stays NaN)."""
    if values.size == 0:
        return np.asarray(values, dtype=float)
    return np.asarray(scipy_stats.rankdata(values, axis=1, nan_policy="omit"), dtype=float)


def rank_probabilities(
    values: np.ndarray, replicates: int = BOOTSTRAP_REPLICATES, seed: int = 0
) -> np.ndarray:
    """Each column's probability of being best, by a paired bootstrap over the samples.

    ``values`` is (samples, controllers) (:func:`paired_values`); each sample ranks the
    controllers (:func:`sample_ranks`). Replicate ``b`` draws the sample indices
    ``rng.integers(0, samples, size=(replicates, samples))[b]`` of
    ``rng = np.random.default_rng(seed)`` (the same rows for every controller: the samples
    are paired), takes each controller's mean rank over those rows (NaN left out) and gives
    the replicate to the lowest (split among equal means). Returns the shares of replicates.
    A mean rank, unlike a median, still orders laws that fail in more than half the samples.

    Examples
    --------
    >>> values = np.array([[1.0, 2.0], [2.0, 3.0], [0.5, np.inf]])
    >>> rank_probabilities(values, replicates=100).tolist()
    [1.0, 0.0]
    """
    samples, controllers = values.shape
    if samples == 0:
        return np.full(controllers, math.nan)
    ranks = sample_ranks(values)
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, samples, size=(replicates, samples))
    wins = np.zeros(controllers)
    for start in range(0, replicates, _BATCH):
        drawn = ranks[rows[start : start + _BATCH]]  # (batch, samples, controllers)
        counted = (~np.isnan(drawn)).sum(axis=1)
        total = np.nansum(drawn, axis=1)
        means = np.divide(total, counted, out=np.full(total.shape, math.nan), where=counted > 0)
        wins += _best_shares(means).sum(axis=0)
    return np.asarray(wins / replicates)


def rank_table(
    frame: pd.DataFrame,
    metrics: Sequence[str],
    policy: str = "last",
    seed: int = 0,
    replicates: int = BOOTSTRAP_REPLICATES,
) -> pd.DataFrame:
    """Per grid point, metric and controller: the probability of being best (lowest mean
    rank over the samples) by :func:`rank_probabilities`, with the failure policy and the
    paired samples used.

    Each (point, metric) draws from its own generator, seeded from ``seed``, the point and
    the metric's position in ``metrics``, so that adding a metric changes no other's numbers.
    """
    controllers = list(dict.fromkeys(frame["controller"]))
    records = []
    for point in sorted(frame["point"].unique()):
        here = frame[frame["point"] == point]
        for i, metric in enumerate(m for m in metrics if m in frame):
            values = paired_values(here, metric, controllers, policy)
            stream = int(np.random.SeedSequence([seed, int(point), i]).generate_state(1)[0])
            shares = rank_probabilities(values, replicates, stream)
            for ctrl, share in zip(controllers, shares, strict=True):
                records.append(
                    {
                        "point": point,
                        "metric": metric,
                        "controller": ctrl,
                        "policy": policy,
                        "samples": values.shape[0],
                        "p_best": share,
                    }
                )
    columns = ["point", "metric", "controller", "policy", "samples", "p_best"]
    return pd.DataFrame.from_records(records, columns=columns)


def starts_on_reference(frame: pd.DataFrame, channels: Sequence[str] = ("y", "psi")) -> list[str]:
    """The channels whose convergence time is 0 in every finished run of ``frame``: their
    error is within the tolerance from t = 0 on (e.g. the scenario starts on the reference),
    so the convergence time measures nothing."""
    ok = frame[frame["status"] == "ok"]
    out = []
    for ch in channels:
        column = f"convergence_time_{ch}"
        if column in ok and len(ok) and bool((ok[column].to_numpy(dtype=float) == 0.0).all()):
            out.append(ch)
    return out
