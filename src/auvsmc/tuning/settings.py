"""The ``[tune]`` section of a scenario file: what to tune, over which ranges, for which objective.

::

    [tune]
    controller = "blc"          # a label of [controllers.*]
    trials = 100                # optuna trials
    samples = 16                # Monte Carlo samples per trial, drawn from [uncertainty]
    holdout = 200               # fresh samples for the final check
    seed = 0                    # sampler and samples (default: [study] seed, else the file's)
    statistic = "mean"          # mean | median | p95 of each metric over the samples
    objective = { rms_y = 1.0, rms_psi = 1.0, hf_amplitude_b = 0.1 }   # a weighted sum
    # objectives = [{ rms_y = 1.0, rms_psi = 1.0 }, "hf_amplitude_b"]  # several: a front
    max_failure_rate = 0.0      # a trial with more failed runs is infeasible
    sampler = "tpe"             # tpe | cmaes (one objective), nsga2 | tpe (several)
    [tune.space]
    "controllers.blc.phi" = { low = 0.005, high = 0.5, log = true }
    "controllers.blc.k" = { low = 1.0, high = 30.0 }   # a pair: both channels; .0 / .1 alone

Everything is checked before anything runs: :func:`parse_tune` returns every error, each naming
its field (``tune.space.controllers.blc.phi.low``), the allowed range and, for an unknown path
or metric, the closest valid name.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from auvsmc.files.fieldpaths import PathError, is_number, lookup, split
from auvsmc.files.scenario_file import ScenarioFile
from auvsmc.files.sections import check_values
from auvsmc.files.validation import format_error, shown, user_errors
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.sim.families import spec_for
from auvsmc.sim.metrics import summary_columns

__all__ = ["METRICS", "Objective", "Parameter", "TuneSettings", "metric_names", "parse_tune"]


def metric_names(spec: ModelSpec = PAPER_SPEC) -> tuple[str, ...]:
    """Metric names an objective may use on a family: the numeric keys of
    :func:`auvsmc.sim.metrics.summary` (with the family's own, e.g. the torpedo's cte_rms)."""
    return tuple(name for name in summary_columns(spec) if name != "status")


#: Metric names an objective may use on the paper's family.
METRICS = metric_names()


class _Section(BaseModel):
    """The scalar keys of ``[tune]`` (validated by pydantic, so errors have ranges)."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)  # "2" is not a count

    controller: str | None = Field(None, description="label of the tuned [controllers.*]")
    trials: int = Field(100, ge=1, le=1_000_000, description="optuna trials (1..1e6)")
    samples: int = Field(16, ge=1, le=100_000, description="samples per trial (1..1e5)")
    holdout: int = Field(200, ge=0, le=1_000_000, description="holdout samples (>= 0)")
    seed: int | None = Field(None, ge=0, description="seed of the sampler and the samples")
    statistic: Literal["mean", "median", "p95"] = Field(
        "mean", description="statistic of each metric over a trial's samples: mean, median or p95"
    )
    objective: dict[str, float] | None = Field(
        None, description="one objective: a table metric = weight; the weighted sum is minimised"
    )
    objectives: list[str | dict[str, float]] | None = Field(
        None, description="several objectives (a Pareto front): a list of metric names"
    )
    max_failure_rate: float = Field(0.0, ge=0.0, le=1.0, description="0..1")
    sampler: Literal["tpe", "cmaes", "nsga2"] | None = Field(
        None, description="optuna sampler; default nsga2 for several objectives, tpe for one"
    )
    population: int = Field(16, ge=2, le=10_000, description="NSGA-II population (>= 2)")
    space: dict[str, Any] = Field(
        default_factory=dict,
        description='the tuned fields: "path" = { low, high, log }; a pair path sets both channels',
    )


@dataclass(frozen=True)
class Objective:
    """One objective: a weighted sum of metric statistics, minimised."""

    weights: tuple[tuple[str, float], ...]

    @property
    def name(self) -> str:
        """``rms_y`` for one metric of weight 1, else ``1*rms_y+0.1*hf_amplitude_b``."""
        if len(self.weights) == 1 and self.weights[0][1] == 1.0:
            return self.weights[0][0]
        return "+".join(f"{w:g}*{m}" for m, w in self.weights)

    def value(self, stats: Mapping[str, float]) -> float:
        return float(sum(w * stats[m] for m, w in self.weights))


@dataclass(frozen=True)
class Parameter:
    """One tuned parameter: the optuna name (the space key), the fields it sets and its range."""

    name: str
    paths: tuple[str, ...]
    low: float
    high: float
    log: bool = False


@dataclass(frozen=True)
class TuneSettings:
    """A validated ``[tune]`` section."""

    controller: str
    trials: int
    samples: int
    holdout: int
    seed: int
    statistic: str
    objectives: tuple[Objective, ...]
    max_failure_rate: float
    sampler: str
    population: int
    space: tuple[Parameter, ...]
    #: Every metric of the family's summary rows (a trial's statistics cover them all).
    metric_columns: tuple[str, ...] = METRICS

    @property
    def multi(self) -> bool:
        return len(self.objectives) > 1

    @property
    def metrics(self) -> list[str]:
        """Every metric the objectives use, in order of first use."""
        return list(dict.fromkeys(m for o in self.objectives for m, _ in o.weights))

    def definition(self) -> dict[str, Any]:
        """What decides the trials (``trials`` and ``holdout`` may change on resume)."""
        return {
            "controller": self.controller,
            "samples": self.samples,
            "seed": self.seed,
            "statistic": self.statistic,
            "objectives": [dict(o.weights) for o in self.objectives],
            "max_failure_rate": self.max_failure_rate,
            "sampler": self.sampler,
            "population": self.population,
            "space": {
                p.name: {"paths": list(p.paths), "low": p.low, "high": p.high, "log": p.log}
                for p in self.space
            },
        }


def _metric_errors(weights: Mapping[str, Any], where: str, metrics: tuple[str, ...]) -> list[str]:
    errors = []
    if not weights:
        errors.append(f"{where}: give at least one metric = weight")
    for metric, weight in weights.items():
        if metric not in metrics:
            hint = difflib.get_close_matches(metric, metrics, n=1, cutoff=0.5)
            errors.append(
                f"{where}.{metric}: unknown metric"
                + (f"; did you mean {hint[0]!r}?" if hint else "")
                + f" (metrics: {', '.join(metrics)})"
            )
        elif not math.isfinite(weight) or weight == 0:
            errors.append(f"{where}.{metric}: the weight must be a finite non-zero number")
    return errors


def _objectives(
    section: _Section, metrics: tuple[str, ...]
) -> tuple[tuple[Objective, ...], list[str]]:
    if section.objective is not None and section.objectives is not None:
        return (), ["tune: give objective (a weighted sum) or objectives (a front), not both"]
    if section.objective is None and section.objectives is None:
        return (), [
            "tune.objective: missing; give objective = { rms_y = 1.0, ... } (a weighted sum "
            'of metrics) or objectives = ["rms_y", "hf_amplitude_b"] (a Pareto front)'
        ]
    if section.objective is not None:
        entries: list[tuple[str, dict[str, float]]] = [("tune.objective", section.objective)]
    else:
        assert section.objectives is not None
        if not section.objectives:
            return (), ["tune.objectives: give at least one objective"]
        entries = [
            (f"tune.objectives.{i}", {e: 1.0} if isinstance(e, str) else e)
            for i, e in enumerate(section.objectives)
        ]
    errors = [e for where, weights in entries for e in _metric_errors(weights, where, metrics)]
    return tuple(Objective(tuple(w.items())) for _, w in entries), errors


def _space_entries(section: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``(path, table)`` of ``[tune.space]``: quoted dotted keys or nested tables."""
    out: list[tuple[str, Any]] = []
    for key, value in section.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping) and not ({"low", "high", "log"} & set(value)):
            out += _space_entries(value, path)
        else:
            out.append((path, value))
    return out


def _fields(path: str, doc: Mapping[str, Any], where: str) -> tuple[tuple[str, ...], list[str]]:
    """The numeric fields a space key sets (a pair's key sets both channels)."""
    try:
        value = lookup(doc, path)
    except PathError as exc:
        parts = split(path)
        node: Any = doc
        for part in parts:
            node = node.get(part) if isinstance(node, Mapping) else None
        if isinstance(node, list) and len(node) == 2 and all(is_number(v) for v in node):
            return (f"{path}.0", f"{path}.1"), []
        return (), [f"tune.space.{exc}"]
    if isinstance(value, list | tuple) and len(value) == 2 and all(is_number(v) for v in value):
        return (f"{path}.0", f"{path}.1"), []  # a pair: both channels
    if not is_number(value):
        return (), [f"{where}: not tunable; only numbers are tuned and {path} is {shown(value)}"]
    return (path,), []


def _parameter(
    path: str, table: Any, spec: ScenarioFile, label: str, doc: Mapping[str, Any]
) -> tuple[Parameter | None, list[str]]:
    where = f"tune.space.{path}"
    if not isinstance(table, Mapping):
        return None, [f"{where}: must be a table {{ low = ..., high = ..., log = false }}"]
    unknown = sorted(set(table) - {"low", "high", "log"})
    if unknown:
        return None, [f"{where}.{unknown[0]}: unknown key (allowed: low, high, log)"]
    # A controller's parameter (of the tuned one), or a scenario field (e.g. a guidance law's
    # lookahead, SPEC §11): every trial's scenario then has the trial's value.
    owner = path.split(".")[1] if path.startswith("controllers.") and "." in path[12:] else None
    if owner is None and path.startswith("controllers"):
        return None, [f"{where}: a controller's parameter is controllers.{label}.NAME"]
    if owner is not None and owner != label:
        hint = "" if owner in spec.controllers else " (and the file has no such controller)"
        return None, [f"{where}: belongs to controller {owner!r}{hint}; the tuned one is {label!r}"]
    paths, errors = _fields(path, doc, where)
    if errors:
        return None, errors
    bounds: dict[str, Any] = {"low": table.get("low"), "high": table.get("high")}
    log = table.get("log", False)
    for key, value in bounds.items():
        if not is_number(value) or not math.isfinite(value):
            errors.append(f"{where}.{key}: must be a finite number (got {shown(value)})")
    if not isinstance(log, bool):
        errors.append(f"{where}.log: must be true or false (got {shown(log)})")
    if errors:
        return None, errors
    low, high = float(bounds["low"]), float(bounds["high"])
    if low == high:
        return None, [f"{where}: empty range, low = high = {low:g}; give low < high"]
    if low > high:
        return None, [f"{where}: inverted range, low = {low:g} > high = {high:g}; swap them"]
    if log and low <= 0:
        return None, [f"{where}.low: a log range needs low > 0 (got {low:g})"]
    for bound in (low, high):
        values = dict.fromkeys(paths, bound)
        errors += check_values(doc, spec.controllers, values, f"{where} = {bound:g}")
    drawn = [p for p in paths if p in spec.uncertainty]
    if drawn:
        errors.append(f"{where}: {drawn[0]} is drawn in [uncertainty]; a field is tuned or drawn")
    return (None, errors) if errors else (Parameter(path, paths, low, high, bool(log)), [])


def _label(section: _Section, spec: ScenarioFile) -> tuple[str, list[str]]:
    labels = list(spec.controllers)
    if section.controller is None:
        if len(labels) == 1:
            return labels[0], []
        return "", [
            f"tune.controller: missing; name the tuned controller (--controller), one of "
            f"{', '.join(labels) or 'none: add a [controllers.NAME] section'}"
        ]
    if section.controller not in spec.controllers:
        hint = difflib.get_close_matches(section.controller, labels, n=1, cutoff=0.5)
        return "", [
            f"tune.controller: {section.controller!r} is not a controller of the file"
            + (f"; did you mean {hint[0]!r}?" if hint else "")
            + f" (the file has {', '.join(labels) or 'none'})"
        ]
    return section.controller, []


def parse_tune(
    section: Any, spec: ScenarioFile, overrides: Mapping[str, Any] | None = None
) -> tuple[TuneSettings | None, list[str]]:
    """The ``[tune]`` section (with command-line ``overrides``), and every error in it.

    Parameters
    ----------
    section : mapping
        The parsed ``[tune]`` table (``{}`` if the file has none).
    spec : ScenarioFile
        The validated file: its controllers and document are what paths address.
    overrides : mapping, optional
        Keys of the section given elsewhere (``--trials``, ``--controller``); ``None`` values
        are ignored.
    """
    if not isinstance(section, Mapping):
        return None, [f"tune: must be a table (got {shown(section)})"]
    merged = {**section, **{k: v for k, v in (overrides or {}).items() if v is not None}}
    try:
        parsed = _Section.model_validate(merged)
    except ValidationError as exc:
        return None, [
            format_error(loc, e, ("tune",), _Section)
            for loc, e in user_errors(_Section, exc.errors())
        ]
    label, errors = _label(parsed, spec)
    metrics = metric_names(spec_for(spec.scenario))
    objectives, objective_errors = _objectives(parsed, metrics)
    errors += objective_errors
    space: list[Parameter] = []
    if label:
        doc = spec.document()
        for path, table in _space_entries(parsed.space):
            param, param_errors = _parameter(path, table, spec, label, doc)
            errors += param_errors
            if param is not None:
                space.append(param)
        if not parsed.space:
            errors.append(
                f"tune.space: empty; give a range per tuned parameter, such as "
                f'"controllers.{label}.NAME" = {{ low = 1.0, high = 10.0 }}'
            )
    multi = len(objectives) > 1
    sampler = parsed.sampler or ("nsga2" if multi else "tpe")
    if multi and sampler == "cmaes":
        errors.append("tune.sampler: cmaes optimises one objective; use nsga2 or tpe for several")
    if not multi and sampler == "nsga2":
        errors.append("tune.sampler: nsga2 is for several objectives; use tpe or cmaes for one")
    if errors:
        return None, errors
    seed = parsed.seed if parsed.seed is not None else spec.study.seed
    return TuneSettings(
        controller=label,
        trials=parsed.trials,
        samples=parsed.samples,
        holdout=parsed.holdout,
        seed=int(seed if seed is not None else spec.seed),
        statistic=parsed.statistic,
        objectives=objectives,
        max_failure_rate=parsed.max_failure_rate,
        sampler=sampler,
        population=parsed.population,
        space=tuple(space),
        metric_columns=metrics,
    ), []
