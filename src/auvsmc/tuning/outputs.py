"""The files of a tuning directory: ``trials.csv``, ``best.toml``, ``pareto.csv``, the figures
and ``report.md`` (the tuned gains next to the file's own, on the tuning and holdout samples)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import optuna
import pandas as pd

from auvsmc.io import write_atomic
from auvsmc.plots.style import save_figure
from auvsmc.provenance import provenance, provenance_lines
from auvsmc.tuning.evaluate import Evaluator, Score
from auvsmc.tuning.figures import history_figure, importance_figure, pareto_figure
from auvsmc.tuning.results import (
    all_failed,
    best_row,
    knee,
    objective_columns,
    pareto_front,
    trials_frame,
    write_best,
)
from auvsmc.tuning.settings import TuneSettings

__all__ = ["OUTPUT_FILES", "write_outputs"]

#: Every file a tuning run writes into its directory (besides ``study.db``).
OUTPUT_FILES = (
    "trials.csv",
    "best.toml",
    "pareto.csv",
    "history.png",
    "importance.png",
    "pareto.png",
    "report.md",
    "scores.json",
)


def _fmt(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{value:.5g}"


def _holdout_front(
    front: pd.DataFrame, evaluator: Evaluator, settings: TuneSettings
) -> pd.DataFrame:
    """The front with each point's objectives and failure rate on the holdout samples."""
    front = front.copy()
    if not settings.holdout or front.empty:
        return front
    samples = evaluator.holdout_samples()
    scores = [
        evaluator.evaluate({p.name: float(row[p.name]) for p in settings.space}, samples)
        for _, row in front.iterrows()
    ]
    for i, column in enumerate(objective_columns(settings)):
        front[f"holdout_{column}"] = [s.values[i] for s in scores]
    front["holdout_failure_rate"] = [s.failure_rate for s in scores]
    return front


def _score_rows(
    settings: TuneSettings, scores: Mapping[str, Score], samples: Mapping[str, int]
) -> list[str]:
    names = [o.name for o in settings.objectives]
    metrics = settings.metrics if settings.multi or len(settings.metrics) > 1 else []
    head = "| gains | samples | " + " | ".join([*names, *metrics]) + " | failure rate |"
    lines = [head, "|" + "---|" * (len(names) + len(metrics) + 3)]
    for key, score in scores.items():
        gains, where = key.split("@")
        values = " | ".join(_fmt(v) for v in [*score.values, *(score.stats[m] for m in metrics)])
        lines.append(
            f"| {gains} | {where} ({samples[where]}) | {values} | {score.failure_rate:.3f} |"
        )
    return lines


def _report(
    settings: TuneSettings,
    frame: pd.DataFrame,
    evaluator: Evaluator,
    best: pd.Series | None,
    scores: Mapping[str, Score],
    front: pd.DataFrame | None,
    source: str,
) -> str:
    lines = [f"# Tuning of `{settings.controller}` ({source})", ""]
    lines += [
        f"- {settings.trials} trials x {settings.samples} samples from [uncertainty] "
        f"(seed {settings.seed}), sampler {settings.sampler}, statistic {settings.statistic} "
        f"over the samples; holdout: {settings.holdout} fresh samples.",
        "- objective(s), minimised: " + "; ".join(f"`{o.name}`" for o in settings.objectives),
        f"- a trial with a failure rate above {settings.max_failure_rate:g} is infeasible.",
        "",
    ]
    if best is None:
        failed = all_failed(frame)
        why = f"{failed[0].upper()}{failed[1:]}: no figures." if failed else "No feasible trial."
        return "\n".join([*lines, f"{why} Nothing to report (trials.csv has every trial).", ""])
    what = "knee of the Pareto front" if settings.multi else "best feasible trial"
    lines += [f"## Best gains ({what}: trial {int(best['number'])})", ""]
    lines += ["| parameter | range | file's value | tuned |", "|---|---|---|---|"]
    nominal = evaluator.nominal_params()
    for p in settings.space:
        rng = f"[{p.low:g}, {p.high:g}]" + (" log" if p.log else "")
        lines.append(f"| `{p.name}` | {rng} | {nominal[p.name]:.5g} | {float(best[p.name]):.5g} |")
    lines += ["", "## Objective on the tuning and the holdout samples", ""]
    lines += _score_rows(
        settings, scores, {"tuning": settings.samples, "holdout": settings.holdout}
    )
    if front is not None:
        lines += ["", f"## Pareto front: {len(front)} trials (pareto.csv, pareto.png)", ""]
    lines += ["", "## Provenance", "", *provenance_lines(provenance(seed=settings.seed), "- "), ""]
    return "\n".join(lines)


def write_outputs(
    out: Path,
    study: optuna.Study,
    settings: TuneSettings,
    evaluator: Evaluator,
    text: str | None,
    source: str,
) -> tuple[pd.DataFrame, dict[str, Score]]:
    """Write every output of a finished tuning study into ``out``; return the trials table
    and the scores of the file's and the tuned gains (keys ``file@tuning``, ...)."""
    frame = trials_frame(study, settings)
    write_atomic(out / "trials.csv", frame.to_csv(index=False))
    columns = objective_columns(settings)
    names = [o.name for o in settings.objectives]
    # With every trial failed there is no value to draw: the tables say why, no figure.
    draw = not frame.empty and all_failed(frame) is None
    if draw:
        save_figure(history_figure(frame, columns, names), out, "history", ("png",))
        save_figure(importance_figure(study, names), out, "importance", ("png",))
    best = best_row(frame, settings)
    front = None
    if settings.multi:
        front = _holdout_front(pareto_front(frame, settings), evaluator, settings)
        write_atomic(out / "pareto.csv", front.to_csv(index=False))
        index = knee(front[columns].to_numpy()) if len(front) else None
        if draw:
            figure = pareto_figure(frame, front, columns, names, index)
            save_figure(figure, out, "pareto", ("png",))
    scores: dict[str, Score] = {}
    if best is not None:
        scores = _compare(
            evaluator, settings, {p.name: float(best[p.name]) for p in settings.space}
        )
        if text is not None:
            note = (
                f"auvsmc tune: the {'knee of the front' if settings.multi else 'best trial'} "
                f"(trial {int(best['number'])}) written into [controllers.{settings.controller}]"
            )
            params = {p.name: float(best[p.name]) for p in settings.space}
            write_atomic(
                out / "best.toml",
                write_best(text, evaluator.study.definition.document, settings, params, note),
            )
    write_atomic(
        out / "report.md", _report(settings, frame, evaluator, best, scores, front, source)
    )
    record = {
        "controller": settings.controller,
        "objectives": [o.name for o in settings.objectives],
        "best_trial": None if best is None else int(best["number"]),
        "scores": summary_record(scores),
    }
    write_atomic(out / "scores.json", json.dumps(record, indent=2))
    return frame, scores


def _compare(
    evaluator: Evaluator, settings: TuneSettings, params: Mapping[str, float]
) -> dict[str, Score]:
    """The file's and the tuned gains on the tuning samples and the holdout samples."""
    sets: dict[str, Sequence[int]] = {"tuning": evaluator.tuning_samples()}
    if settings.holdout:
        sets["holdout"] = evaluator.holdout_samples()
    scores: dict[str, Score] = {}
    for where, samples in sets.items():
        chunks = max(evaluator.workers, math.ceil(len(samples) / 50))
        specs = evaluator.specs(params, samples)
        scores[f"file@{where}"] = evaluator.score(
            evaluator.rows(evaluator.with_nominal(specs), chunks)
        )
        scores[f"tuned@{where}"] = evaluator.score(evaluator.rows(specs, chunks))
    return scores


def summary_record(scores: Mapping[str, Score]) -> dict[str, Any]:
    """The scores as plain data (for the Python API)."""
    return {
        k: {"values": list(s.values), "failure_rate": s.failure_rate} for k, s in scores.items()
    }
