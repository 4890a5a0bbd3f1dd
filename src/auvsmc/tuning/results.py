"""What a tuning study found: the table of trials, the best trial or the Pareto front and its
knee, and the scenario file with the best gains written in.

With one objective the best trial is the feasible completed trial of least objective. With
several, the front is the set of feasible completed trials that no other such trial dominates
(no worse in every objective, better in one), and the *knee* is the front's point closest to
the utopia point once each objective is scaled to [0, 1] over the front.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import optuna
import pandas as pd
import tomlkit
from optuna.trial import TrialState

from auvsmc.files.fieldpaths import assign, lookup, split
from auvsmc.tuning.runner import counted, index_of, result_of
from auvsmc.tuning.settings import TuneSettings

__all__ = [
    "all_failed",
    "best_row",
    "knee",
    "objective_columns",
    "pareto_front",
    "trials_frame",
    "write_best",
]


def objective_columns(settings: TuneSettings) -> list[str]:
    """``objective`` for one objective; ``objective_0``, ``objective_1``, ... for several."""
    if not settings.multi:
        return ["objective"]
    return [f"objective_{i}" for i in range(len(settings.objectives))]


def trials_frame(study: optuna.Study, settings: TuneSettings) -> pd.DataFrame:
    """One row per counted trial, by index: ``number`` (the index), ``state``, ``feasible``,
    the parameters, the objective value(s), every metric's statistic, ``failure_rate``,
    ``reason`` and ``optuna_trial`` (the trial's number in the storage)."""
    columns = objective_columns(settings)
    rows = []
    for trial in counted(study):
        result = result_of(trial)
        row: dict[str, Any] = {
            "number": index_of(trial),
            "state": trial.state.name,
            "feasible": bool(result.get("feasible", False)),
        }
        row.update({p.name: trial.params.get(p.name, math.nan) for p in settings.space})
        values = trial.values if trial.state == TrialState.COMPLETE and trial.values else None
        row.update({c: values[i] if values else math.nan for i, c in enumerate(columns)})
        stats = result.get("stats", {})
        row.update({m: stats.get(m, math.nan) for m in settings.metric_columns})
        row["failure_rate"] = result.get("failure_rate", math.nan)
        row["reason"] = result.get("reason", "")
        row["optuna_trial"] = trial.number
        rows.append(row)
    frame = pd.DataFrame(rows)
    if frame.empty:
        return frame
    return frame.sort_values("number", kind="stable").reset_index(drop=True)


def _usable(frame: pd.DataFrame, columns: Sequence[str]) -> pd.DataFrame:
    if frame.empty:
        return frame
    mask = (frame["state"] == "COMPLETE").to_numpy() & frame["feasible"].to_numpy(dtype=bool)
    finite = np.isfinite(frame[list(columns)].to_numpy(dtype=float)).all(axis=1)
    return frame[mask & finite]


def best_row(frame: pd.DataFrame, settings: TuneSettings) -> pd.Series | None:
    """The best feasible trial (one objective) or the knee of the front (several)."""
    columns = objective_columns(settings)
    if settings.multi:
        front = pareto_front(frame, settings)
        return None if front.empty else front.iloc[knee(front[columns].to_numpy())]
    usable = _usable(frame, columns)
    if usable.empty:
        return None
    return usable.iloc[int(np.argmin(usable["objective"].to_numpy()))]


def pareto_front(frame: pd.DataFrame, settings: TuneSettings) -> pd.DataFrame:
    """The feasible completed trials that no other one dominates, by the first objective."""
    columns = objective_columns(settings)
    usable = _usable(frame, columns)
    values = usable[columns].to_numpy(dtype=float)
    keep = [not np.any(np.all(values <= v, axis=1) & np.any(values < v, axis=1)) for v in values]
    front = usable[np.array(keep, dtype=bool)] if len(usable) else usable
    return front.sort_values(columns[0], kind="stable").reset_index(drop=True)


def all_failed(frame: pd.DataFrame) -> str | None:
    """``all N trials failed: REASON (k of N, e.g. ...)`` if no trial completed (every one
    failed, so there is nothing to draw), with the commonest stop reason; else ``None``.

    Examples
    --------
    >>> frame = pd.DataFrame({"state": ["FAIL"] * 2, "reason": ["singular: a", "diverged: b"]})
    >>> all_failed(frame)
    'all 2 trials failed: singular (1 of 2 trials; first: singular: a)'
    """
    if len(frame) == 0 or (frame["state"] == "COMPLETE").any():
        return None
    reasons = [str(r) if isinstance(r, str) and r else "" for r in frame["reason"]]
    kinds = [r.split(":")[0].strip() or "no finite objective value" for r in reasons]
    commonest = max(dict.fromkeys(kinds), key=kinds.count)  # ties: the first to occur
    example = next((r for r, k in zip(reasons, kinds, strict=True) if k == commonest and r), "")
    detail = f"; first: {' '.join(example.split())[:200]}" if example else ""
    return (
        f"all {len(frame)} trials failed: {commonest} "
        f"({kinds.count(commonest)} of {len(frame)} trials{detail})"
    )


def knee(values: np.ndarray) -> int:
    """Index of the point of a front closest to the utopia point, each objective scaled to
    [0, 1] over the front (an objective constant over the front is ignored).

    Examples
    --------
    >>> knee(np.array([[0.0, 1.0], [0.2, 0.2], [1.0, 0.0]]))
    1
    """
    low, high = values.min(axis=0), values.max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    scaled = (values - low) / span
    return int(np.argmin(np.linalg.norm(scaled, axis=1)))


def tuned_values(params: Mapping[str, float], settings: TuneSettings) -> dict[str, float]:
    """Field path -> value of optuna parameters (a pair's key sets both channels)."""
    return {path: float(params[p.name]) for p in settings.space for path in p.paths}


def _set_field(toml: Any, parts: tuple[str | int, ...], value: Any) -> None:
    # A scenario field's value in the file, its tables made where the file has none.
    node = toml
    for part in parts[:-1]:
        if isinstance(part, str) and part not in node:
            node[part] = tomlkit.table()
        node = node[part]
    node[parts[-1]] = value


def write_best(
    text: str,
    doc: Mapping[str, Any],
    settings: TuneSettings,
    params: Mapping[str, float],
    note: str,
) -> str:
    """The scenario file ``text`` with the tuned gains written into its controller's section
    and a tuned scenario field (e.g. ``guidance.lookahead``) at its place.

    Comments and every other key are kept; a pair is written whole (both channels).
    """
    updated = assign(doc, tuned_values(params, settings))
    toml = tomlkit.parse(text)
    section: Any = toml["controllers"][settings.controller]
    paths = [split(path) for p in settings.space for path in p.paths]
    for name in dict.fromkeys(str(parts[2]) for parts in paths if parts[0] == "controllers"):
        section[name] = updated["controllers"][settings.controller][name]
    for parts in paths:
        if parts[0] != "controllers":
            _set_field(toml, parts, lookup(updated, ".".join(map(str, parts))))
    header = tomlkit.document()
    for line in note.splitlines():
        header.add(tomlkit.comment(line))
    return tomlkit.dumps(header) + tomlkit.dumps(toml)
