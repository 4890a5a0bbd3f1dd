"""The worker side of a study: run one chunk of planned runs, one row per run.

:func:`run_chunk` is what a worker process executes (via :func:`auvsmc.sim.batch.run_chunks`):
it builds each run's scenario and controller from the study's document and the run's varied
values, runs it, and returns its metrics row (never raising for one run: an invalid value
gives an ``invalid`` row, an unexpected error an ``error`` row). Scenarios are cached per
process, bounded by the bytes of their tables (:data:`SCENARIO_CACHE_BYTES`).
"""

from __future__ import annotations

import json
import math
import warnings
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import SamplingWarning
from auvsmc.files.fieldpaths import assign
from auvsmc.files.validation import one_line_errors
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import Scenario
from auvsmc.model.spec import spec_of
from auvsmc.sim.batch import gc_paused
from auvsmc.sim.defaults import DEFAULT_LANES
from auvsmc.sim.engine import simulate
from auvsmc.sim.families import SeedLike, family_named
from auvsmc.sim.lanes import LaneRun, lane_ready, run_lanes
from auvsmc.sim.metrics import MetricSettings, summary_columns
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.workspace import Workspace
from auvsmc.studies.planned_run import PlannedRun, controller_at

__all__ = ["SCENARIO_CACHE_BYTES", "ChunkContext", "controller_at", "run_chunk"]

#: Most bytes of scenario tables a worker keeps between runs (the oldest go first). A
#: scenario's tables take about 370 bytes per RK4 step: 7 MB for the paper's 20 000 steps.
SCENARIO_CACHE_BYTES = 256 * 2**20
#: Bytes per RK4 step of a scenario's tables before they are built (2 rows of 20 floats and
#: the reference), used until the real size is known.
_BYTES_PER_STEP = 400


@dataclass(frozen=True)
class ChunkContext:
    """What every chunk of a study needs besides its planned runs (sent with each chunk)."""

    study_id: str
    doc: Mapping[str, Any]
    controllers: Mapping[str, SlidingModeController]
    metrics: MetricSettings
    #: Varied path (in column order) -> its controller's label, or None (Study.owners).
    owners: Mapping[str, str | None]
    text_columns: frozenset[str] = field(default_factory=frozenset)
    keep: frozenset[int] = field(default_factory=frozenset)
    #: ``lanes``: metric-only runs on the lane engine (:mod:`auvsmc.sim.lanes`), ``lanes``
    #: at a time; ``scalar``: every run with :func:`auvsmc.simulate`.
    engine: str = "lanes"
    lanes: int = DEFAULT_LANES


#: Scenarios built by this process, by study id and scenario values (a worker process runs
#: many chunks of one study; building a scenario's tables costs about a run).
_SCENARIOS: OrderedDict[tuple[str, str], Scenario | str] = OrderedDict()


def _scenario_bytes(scenario: Scenario | str) -> int:
    """Bytes held by a cached scenario: its built tables, or an estimate before they exist."""
    if isinstance(scenario, str):
        return len(scenario)
    packed = scenario.__dict__.get("packed")
    if packed is None:
        return _BYTES_PER_STEP * (scenario.n_steps + 1) * scenario.n_sub
    return sum(v.nbytes for v in vars(packed).values() if isinstance(v, np.ndarray)) + sum(
        x.nbytes
        for v in vars(packed).values()
        if isinstance(v, tuple)
        for x in v
        if isinstance(x, np.ndarray)
    )


def _evict(budget: int) -> None:
    """Drop the oldest scenarios until the cache holds at most ``budget`` bytes."""
    total = sum(_scenario_bytes(s) for s in _SCENARIOS.values())
    while _SCENARIOS and total > budget:
        _, oldest = _SCENARIOS.popitem(last=False)
        total -= _scenario_bytes(oldest)


def _scenario(context: ChunkContext, values: Mapping[str, Any]) -> Scenario | str:
    own = {p: v for p, v in values.items() if context.owners[p] is None}
    key = (context.study_id, json.dumps(own, sort_keys=True, default=str))
    if key in _SCENARIOS:
        _SCENARIOS.move_to_end(key)
        return _SCENARIOS[key]
    body = assign(context.doc, own)
    # The document's family (the paper's unless it names another) says what to validate into.
    kind = family_named(body.get("family", PAPER_SPEC.family)).scenario_type
    body = {k: v for k, v in body.items() if k not in ("controllers", "family")}
    built: Any  # the family's scenario, or the validation errors
    try:
        built = kind.model_validate(body)
    except ValidationError as exc:
        built = one_line_errors(exc, kind, ())
    _evict(SCENARIO_CACHE_BYTES - _scenario_bytes(built))
    _SCENARIOS[key] = built
    return built


def _failed_row(doc: Mapping[str, Any], status: str, message: str) -> dict[str, Any]:
    columns = summary_columns(spec_of(doc.get("family", PAPER_SPEC.family)))
    row: dict[str, Any] = dict.fromkeys(columns, math.nan)
    row.update(status=status, message=message, failure_time=math.nan)
    return row


def run_chunk(
    context: ChunkContext, planned: Sequence[PlannedRun]
) -> tuple[list[dict[str, Any]], list[tuple[int, SimulationResult]]]:
    """Run a chunk of a study (in a worker): one row per run, and the results to keep.

    A run whose values make an invalid scenario or controller is a row with status
    ``invalid``; an unexpected error in a run is a row with status ``error``. Neither stops
    the chunk. With ``context.engine == "lanes"`` the runs a lane can hold (and whose signals
    are not kept) run on the lane engine (:mod:`auvsmc.sim.lanes`), the others one by one.
    """
    rows: list[dict[str, Any] | None] = [None] * len(planned)
    kept: list[tuple[int, SimulationResult]] = []
    workspace = Workspace()
    # A controller's run depends only on the scenario values and its own parameters: at grid
    # points that differ only in another controller's parameters, its run is the same, so it
    # runs once and its row is copied (the table is the same either way).
    done: dict[tuple[str, int, str], int] = {}
    copies: list[tuple[int, int]] = []
    on_lanes: list[tuple[int, dict[str, Any], LaneRun]] = []
    with gc_paused(), warnings.catch_warnings():
        # Sampling warnings are reported once by the caller, not once per run.
        warnings.simplefilter("ignore", SamplingWarning)
        for index, item in enumerate(planned):
            key = _depends_on(context, item)
            if key in done and item.run not in context.keep:
                copies.append((index, done[key]))
                continue
            done[key] = index
            prepared = _prepare(context, item)
            if isinstance(prepared, dict):
                rows[index] = prepared
                continue
            head, scenario, ctrl = prepared
            keep = item.run in context.keep
            if context.engine == "lanes" and not keep and lane_ready(scenario, ctrl):
                on_lanes.append((index, head, LaneRun(scenario, ctrl, item.noise_seed)))
                continue
            rows[index] = _run_scalar(
                head, scenario, ctrl, item.noise_seed, context, workspace, kept if keep else None
            )
        for index, row in _lane_rows(context, on_lanes):
            rows[index] = row
    for index, source in copies:
        rows[index] = {**_filled(rows[source]), **_key_row(context, planned[index])}
    return [_filled(row) for row in rows], kept


def _filled(row: dict[str, Any] | None) -> dict[str, Any]:
    assert row is not None  # every planned run has its row by now
    return row


def _lane_rows(
    context: ChunkContext, on_lanes: Sequence[tuple[int, dict[str, Any], LaneRun]]
) -> list[tuple[int, dict[str, Any]]]:
    """The rows of the runs for the lane engine. Should a batch fail unexpectedly, its runs
    go one by one on the scalar engine, where each error is its own run's row."""
    if not on_lanes:
        return []
    try:
        results = run_lanes([run for _, _, run in on_lanes], context.metrics, context.lanes)
    except Exception:  # each run of the batch then gets its own row, error or not
        workspace = Workspace()
        return [
            (index, _run_scalar(head, run.scenario, run.controller, run.seed, context, workspace))
            for index, head, run in on_lanes
        ]
    return [
        (index, _full_row(head, result.metrics, result.message, result.failure_time))
        for (index, head, _), result in zip(on_lanes, results, strict=True)
    ]


def _full_row(
    head: dict[str, Any], metrics: dict[str, Any], message: str, failure_time: float | None
) -> dict[str, Any]:
    """A run's row: its key columns, metrics, message and failure time (NaN: none)."""
    failure = math.nan if failure_time is None else float(failure_time)
    return {**head, **metrics, "message": message, "failure_time": failure}


def _depends_on(context: ChunkContext, item: PlannedRun) -> tuple[str, int, str]:
    """What a run's row depends on: its controller, noise seed and the values it reads."""
    own = {p: v for p, v in item.values.items() if context.owners[p] in (None, item.controller)}
    return item.controller, item.noise_seed, json.dumps(own, sort_keys=True, default=str)


def _key_row(context: ChunkContext, item: PlannedRun) -> dict[str, Any]:
    """The key columns and varied values of a run's row."""
    head: dict[str, Any] = {
        "run": item.run,
        "point": item.point,
        "sample": item.sample,
        "controller": item.controller,
        "noise_seed": item.noise_seed,
    }
    for path, owner in context.owners.items():
        value = item.values[path]
        if owner not in (None, item.controller):
            head[path] = None  # another controller's parameter
        elif path in context.text_columns:
            head[path] = value if isinstance(value, str) else json.dumps(value)
        else:
            head[path] = float(value)
    return head


def _prepare(
    context: ChunkContext, item: PlannedRun
) -> dict[str, Any] | tuple[dict[str, Any], Scenario, SlidingModeController]:
    """A run's key row, scenario and controller; or its ``invalid`` row."""
    head = _key_row(context, item)
    scenario = _scenario(context, item.values)
    ctrl = controller_at(
        context.controllers[item.controller],
        context.doc,
        item.controller,
        item.values,
        context.owners,
    )
    if isinstance(scenario, str) or isinstance(ctrl, str):
        reason = "; ".join(x for x in (scenario, ctrl) if isinstance(x, str))
        return {**head, **_failed_row(context.doc, "invalid", f"invalid values: {reason}")}
    return head, scenario, ctrl


def _run_scalar(
    head: dict[str, Any],
    scenario: Any,
    ctrl: SlidingModeController,
    seed: SeedLike,
    context: ChunkContext,
    workspace: Workspace,
    kept: list[tuple[int, SimulationResult]] | None = None,
) -> dict[str, Any]:
    """A run on the scalar engine: its row. With ``kept`` given, its result is appended there
    (a run whose signals are stored) as ``(run, result)``."""
    try:
        result = simulate(
            scenario, ctrl, seed=seed, workspace=None if kept is not None else workspace
        )
        metrics = context.metrics.summary(result)
    except Exception as exc:  # a study never stops for one run; the row says what happened
        return {**head, **_failed_row(context.doc, "error", f"{type(exc).__name__}: {exc}")}
    if kept is not None:
        kept.append((head["run"], result))
    return _full_row(head, metrics, result.message, result.failure_time)
