"""Monte Carlo studies and sweeps: many runs of a scenario file, on any executor, losing nothing.

A :class:`Study` is a scenario file's controllers run on a grid of fixed values (the sweep
axes, a full grid) times ``runs`` Monte Carlo samples. Sample ``i`` draws the ``[uncertainty]``
values and its noise seed from ``SeedSequence(seed, spawn_key=(i,))``: the same sample is the
same at every grid point and for every controller (common random numbers, so that
differences between controllers or grid points are not noise), and a run depends on nothing
but its grid point, sample and controller. So a study is bit-identical whatever the number of
workers, the chunking, or the executor that ran it, and extending ``runs`` keeps the runs
already done.

:func:`run_study` sends chunks of runs to a :class:`concurrent.futures.Executor` (default: a
local process pool; :func:`dask_executor` gives a Dask one) and appends each finished chunk to
the results (:mod:`auvsmc.studies.storage`) before it counts as done.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import itertools
import json
import math
import os
import shutil
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from pydantic import ValidationError

from auvsmc.control.controllers import SamplingWarning, SlidingModeController
from auvsmc.files.fieldpaths import assign, controller_label, lookup
from auvsmc.files.scenario_file import ScenarioFile
from auvsmc.files.sections import SweepAxis, axis_values
from auvsmc.files.validation import format_error, user_errors
from auvsmc.io import OutputExistsError
from auvsmc.model.scenario import Scenario
from auvsmc.sim.batch import gc_paused, worker_pool
from auvsmc.sim.engine import Workspace, simulate
from auvsmc.sim.metrics import MetricSettings, summary_columns
from auvsmc.sim.result import SimulationResult
from auvsmc.studies.storage import ResultStore, TrajectoryStore

__all__ = ["CHUNK_SIZE", "Study", "StudyOutcome", "dask_executor", "run_study"]

#: Runs per task: large enough that task overhead is small against the few-millisecond runs,
#: small enough that an interrupt loses little and the progress bar moves.
CHUNK_SIZE = 250

#: Signals stored for a trajectory (SPEC §5), besides the controllers' own states and ``t``.
TRAJECTORY_SIGNALS = (
    "v",
    "r",
    "psi",
    "x_n",
    "y",
    "y_m",
    "psi_m",
    "y_d",
    "psi_d",
    "e_y",
    "e_psi",
    "s_1",
    "s_2",
    "delta_s",
    "delta_b",
    "d_v",
    "d_r",
)

#: Columns that identify a run, first in every row.
KEY_COLUMNS = ("run", "point", "sample", "controller", "noise_seed")


@dataclass(frozen=True)
class RunSpec:
    """One run of a study: where it is in the study, its noise seed and its varied values."""

    run: int
    point: int
    sample: int
    controller: str
    noise_seed: int
    values: Mapping[str, Any]


class Study:
    """A study: the controllers of a scenario file on a grid of values times ``runs`` samples.

    Parameters
    ----------
    spec : ScenarioFile
        The validated scenario file: scenario, controllers, metric settings, its
        ``[uncertainty]`` and ``[sweep]``.
    runs : int, optional
        Monte Carlo samples per grid point; default ``[study] runs``, else 1.
    seed : int, optional
        Study seed; default ``[study] seed``, else the file's ``seed``.
    axes : sequence of SweepAxis
        Grid axes besides the file's ``[sweep]`` (an axis with the same key replaces the
        file's).
    controllers : sequence of str, optional
        Labels of the file's controllers to run; default all.

    Raises
    ------
    ValueError
        For no controller, an unknown label, ``runs < 1``, or a field both swept and drawn.
    """

    def __init__(
        self,
        spec: ScenarioFile,
        runs: int | None = None,
        seed: int | None = None,
        axes: Sequence[SweepAxis] = (),
        controllers: Sequence[str] | None = None,
    ) -> None:
        self.spec = spec
        self.runs = int(runs if runs is not None else spec.study.runs or 1)
        if self.runs < 1:
            raise ValueError(f"runs: must be >= 1, got {self.runs}")
        study_seed = seed if seed is not None else spec.study.seed
        self.seed = int(study_seed if study_seed is not None else spec.seed)
        if self.seed < 0:
            raise ValueError(f"seed: must be a non-negative integer, got {self.seed}")
        labels = list(controllers) if controllers is not None else list(spec.controllers)
        if not labels:
            raise ValueError(
                "controllers: the study runs no controller; add a "
                "[controllers.asmc] section (or blc, bartoszewicz-1, ...)"
            )
        unknown = [label for label in labels if label not in spec.controllers]
        if unknown:
            raise ValueError(
                f"controllers: {', '.join(unknown)} not in the file; the file has "
                f"{', '.join(spec.controllers)}"
            )
        self.labels = tuple(dict.fromkeys(labels))
        merged = {axis.key: axis for axis in spec.sweep}
        merged.update({axis.key: axis for axis in axes})
        self.axes = tuple(merged.values())
        swept = [p for axis in self.axes for p in axis.paths]
        repeated = sorted({p for p in swept if swept.count(p) > 1})
        if repeated:
            raise ValueError(f"sweep: {', '.join(repeated)} on more than one axis")
        both = sorted(set(swept) & set(spec.uncertainty))
        if both:
            raise ValueError(
                f"sweep: {', '.join(both)} also in [uncertainty]; a field is either swept or drawn"
            )
        self.uncertainty = dict(spec.uncertainty)
        self.doc = spec.document()
        self.points: list[dict[str, Any]] = [
            {
                path: value
                for axis, v in zip(self.axes, combo, strict=True)
                for path, value in axis_values(self.doc, axis, v).items()
            }
            for combo in itertools.product(*(axis.values for axis in self.axes))
        ]
        self._int_paths = {path for path in self.uncertainty if type(lookup(self.doc, path)) is int}

    # --- the plan ---------------------------------------------------------------------------

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_runs(self) -> int:
        """Runs in the study: points x samples x controllers."""
        return self.n_points * self.runs * len(self.labels)

    def run_id(self, point: int, sample: int, controller: int) -> int:
        """The id of a run; sample-major, so that more samples only add ids."""
        return (sample * self.n_points + point) * len(self.labels) + controller

    def sample(self, index: int) -> tuple[int, dict[str, Any]]:
        """The noise seed and the drawn values of sample ``index``."""
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index,)))
        noise_seed = int(rng.integers(0, 2**63 - 1))
        values: dict[str, Any] = {}
        for path, dist in self.uncertainty.items():
            value = dist.draw(rng)
            values[path] = round(value) if path in self._int_paths else value
        return noise_seed, values

    def specs(self, runs: Iterable[int]) -> list[RunSpec]:
        """The specs of the given run ids (in that order)."""
        n_ctrl = len(self.labels)
        out = []
        cached: tuple[int, tuple[int, dict[str, Any]]] | None = None
        for run in runs:
            rest, c = divmod(run, n_ctrl)
            sample, point = divmod(rest, self.n_points)
            if cached is None or cached[0] != sample:
                cached = (sample, self.sample(sample))
            noise_seed, drawn = cached[1]
            values = {**drawn, **self.points[point]}
            out.append(RunSpec(run, point, sample, self.labels[c], noise_seed, values))
        return out

    # --- columns and definition -------------------------------------------------------------

    @property
    def varied(self) -> list[str]:
        """Paths of every varied field (drawn, then swept): one column each."""
        return list(self.uncertainty) + [p for axis in self.axes for p in axis.paths]

    @property
    def owners(self) -> dict[str, str | None]:
        """Each varied path (in column order) -> its controller's label, or ``None`` for a
        scenario field."""
        return {path: controller_label(path) for path in self.varied}

    @property
    def text_columns(self) -> frozenset[str]:
        """Swept paths with a value that is not a number: stored as text (TOML/JSON)."""
        return frozenset(
            p
            for axis in self.axes
            for p in axis.paths
            if not all(isinstance(v, float) for v in axis.values)
        )

    def schema(self) -> pa.Schema:
        """The Parquet schema of the results: fixed types, whatever a chunk holds."""
        text = self.text_columns
        fields = [
            pa.field("run", pa.int64()),
            pa.field("point", pa.int64()),
            pa.field("sample", pa.int64()),
            pa.field("controller", pa.string()),
            pa.field("noise_seed", pa.int64()),
        ]
        fields += [pa.field(p, pa.string() if p in text else pa.float64()) for p in self.varied]
        fields += [
            pa.field(name, pa.string() if name == "status" else pa.float64())
            for name in summary_columns()
        ]
        fields += [pa.field("message", pa.string()), pa.field("failure_time", pa.float64())]
        return pa.schema(fields)

    def definition(self) -> dict[str, Any]:
        """Everything that decides a run (JSON data), stored with the results so that
        ``--resume`` continues only the same study; ``runs`` is not in it (it may grow)."""
        return {
            "document": self.doc,
            # A list, not a table: the manifest's keys are sorted, the controllers' order kept.
            "controllers": [
                [label, type(self.spec.controllers[label]).__qualname__] for label in self.labels
            ],
            "uncertainty": {path: dist.model_dump() for path, dist in self.uncertainty.items()},
            "axes": [{"paths": list(a.paths), "values": list(a.values)} for a in self.axes],
            "metrics": self.spec.metrics.model_dump(),
            "seed": self.seed,
        }

    def sampling_warnings(self) -> list[str]:
        """Sampling-time warnings of the nominal controllers at every grid point's Ts."""
        out: list[str] = []
        for point in self.points:
            ts = point.get("ts", self.spec.scenario.ts)
            for label in self.labels:
                ctrl = _controller(
                    self.spec.controllers[label], self.doc, label, point, self.owners
                )
                if isinstance(ctrl, SlidingModeController):
                    out += [w for w in ctrl.sampling_warnings(ts) if w not in out]
        return out


# --- the worker side -----------------------------------------------------------------------


@dataclass(frozen=True)
class ChunkContext:
    """What every chunk of a study needs besides its run specs (sent with each chunk)."""

    key: str
    doc: Mapping[str, Any]
    controllers: Mapping[str, SlidingModeController]
    metrics: MetricSettings
    #: Varied path (in column order) -> its controller's label, or None (Study.owners).
    owners: Mapping[str, str | None]
    text_columns: frozenset[str] = field(default_factory=frozenset)
    keep: frozenset[int] = field(default_factory=frozenset)


#: Scenarios built by this process, by study key and scenario values (a worker process runs
#: many chunks of one study; building a scenario's tables costs about a run).
_SCENARIOS: dict[tuple[str, str], Scenario | str] = {}


def _errors_text(exc: ValidationError, model: type[Any], prefix: tuple[str, ...]) -> str:
    return "; ".join(
        format_error(loc, e, prefix, model) for loc, e in user_errors(model, exc.errors())
    )


def _scenario(context: ChunkContext, values: Mapping[str, Any]) -> Scenario | str:
    own = {p: v for p, v in values.items() if context.owners[p] is None}
    key = (context.key, json.dumps(own, sort_keys=True, default=str))
    if key not in _SCENARIOS:
        if len(_SCENARIOS) >= 64:
            _SCENARIOS.clear()
        body = {k: v for k, v in assign(context.doc, own).items() if k != "controllers"}
        try:
            _SCENARIOS[key] = Scenario.model_validate(body)
        except ValidationError as exc:
            _SCENARIOS[key] = _errors_text(exc, Scenario, ())
    return _SCENARIOS[key]


def _controller(
    base: SlidingModeController,
    doc: Mapping[str, Any],
    label: str,
    values: Mapping[str, Any],
    owners: Mapping[str, str | None],
) -> SlidingModeController | str:
    own = {p: v for p, v in values.items() if owners[p] == label}
    if not own:
        return base
    params = assign(doc, own)["controllers"][label]
    try:
        return type(base).model_validate(params)
    except ValidationError as exc:
        return _errors_text(exc, type(base), ("controllers", label))


def _failed_row(status: str, message: str) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(summary_columns(), math.nan)
    row.update(status=status, message=message, failure_time=math.nan)
    return row


def run_chunk(
    context: ChunkContext, specs: Sequence[RunSpec]
) -> tuple[list[dict[str, Any]], list[tuple[int, SimulationResult]]]:
    """Run a chunk of a study (in a worker): one row per run, and the results to keep.

    A run whose values make an invalid scenario or controller is a row with status
    ``invalid``; an unexpected error in a run is a row with status ``error``. Neither stops
    the chunk.
    """
    rows: list[dict[str, Any]] = []
    kept: list[tuple[int, SimulationResult]] = []
    workspace = Workspace()
    with gc_paused(), warnings.catch_warnings():
        # Sampling warnings are reported once by the caller, not once per run.
        warnings.simplefilter("ignore", SamplingWarning)
        for spec in specs:
            rows.append(_run_one(context, spec, workspace, kept))
    return rows, kept


def _run_one(
    context: ChunkContext,
    spec: RunSpec,
    workspace: Workspace,
    kept: list[tuple[int, SimulationResult]],
) -> dict[str, Any]:
    head: dict[str, Any] = {
        "run": spec.run,
        "point": spec.point,
        "sample": spec.sample,
        "controller": spec.controller,
        "noise_seed": spec.noise_seed,
    }
    for path, owner in context.owners.items():
        value = spec.values[path]
        if owner not in (None, spec.controller):
            head[path] = None  # another controller's parameter
        elif path in context.text_columns:
            head[path] = value if isinstance(value, str) else json.dumps(value)
        else:
            head[path] = float(value)
    scenario = _scenario(context, spec.values)
    ctrl = _controller(
        context.controllers[spec.controller],
        context.doc,
        spec.controller,
        spec.values,
        context.owners,
    )
    if isinstance(scenario, str) or isinstance(ctrl, str):
        reason = "; ".join(x for x in (scenario, ctrl) if isinstance(x, str))
        return {**head, **_failed_row("invalid", f"invalid values: {reason}")}
    keep = spec.run in context.keep
    try:
        result = simulate(
            scenario, ctrl, seed=spec.noise_seed, workspace=None if keep else workspace
        )
        metrics = context.metrics.summary(result)
    except Exception as exc:  # a study never stops for one run; the row says what happened
        return {**head, **_failed_row("error", f"{type(exc).__name__}: {exc}")}
    if keep:
        kept.append((spec.run, result))
    failure = result.failure_time
    return {
        **head,
        **metrics,
        "message": result.message,
        "failure_time": math.nan if failure is None else float(failure),
    }


# --- running ---------------------------------------------------------------------------------


@dataclass
class StudyOutcome:
    """What :func:`run_study` did."""

    path: Path
    total: int
    done_before: int
    computed: int = 0

    @property
    def done(self) -> int:
        return self.done_before + self.computed


def _study_key(definition: Mapping[str, Any]) -> str:
    text = json.dumps(definition, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def run_study(
    study: Study,
    out: str | Path,
    *,
    executor: Executor | None = None,
    workers: int | None = None,
    chunk_size: int = CHUNK_SIZE,
    resume: bool = False,
    force: bool = False,
    trajectories: str | Path | None = None,
    trajectory_samples: Iterable[int] | None = None,
    progress: Callable[[int, int], None] | None = None,
    max_pending: int | None = None,
) -> StudyOutcome:
    """Run a study and store every finished chunk in ``out`` (a Parquet dataset directory).

    Parameters
    ----------
    study : Study
        What to run.
    out : path
        Results directory (``RESULTS.parquet``); see :mod:`auvsmc.studies.storage`.
    executor : concurrent.futures.Executor, optional
        Where chunks run (a process pool, :func:`dask_executor`, ...); not shut down here.
        ``None``: a local process pool of ``workers`` processes, or this process if
        ``workers == 1``.
    workers : int, optional
        Processes of the default pool; ``None``: every core.
    chunk_size : int
        Runs per task.
    resume : bool
        Continue the study in ``out``: run exactly the runs that have no row there. The study
        must be the same (its definition is stored with the results); ``runs`` may grow.
    force : bool
        Replace existing results in ``out``.
    trajectories : path, optional
        Zarr store for the full signals of the runs of ``trajectory_samples``.
    trajectory_samples : iterable of int, optional
        Samples whose runs (every controller and grid point) keep their trajectories.
    progress : callable, optional
        Called as ``progress(done, total)`` at the start and after each stored chunk.
    max_pending : int, optional
        Chunks submitted ahead of the finished ones (default: twice the workers).

    Returns
    -------
    StudyOutcome
        The results path and the runs done before and now.

    Notes
    -----
    An exception (``KeyboardInterrupt``, a worker that died) propagates after the pending
    chunks are cancelled; every chunk stored before it stays, and ``resume=True`` continues.
    """
    if chunk_size < 1:
        raise ValueError(f"chunk_size: must be >= 1, got {chunk_size}")
    if workers is not None and workers < 1:
        raise ValueError(f"workers: must be >= 1 or None (all cores), got {workers}")
    samples = {int(s) for s in trajectory_samples or ()}
    bad = sorted(s for s in samples if not 0 <= s < study.runs)
    if bad:
        raise ValueError(
            f"trajectory samples: must be in 0..{study.runs - 1}, got "
            f"{', '.join(map(str, bad[:5]))}"
        )
    if samples and trajectories is None:
        raise ValueError("trajectories: give a store (a .zarr path) for the kept trajectories")
    definition = study.definition()
    schema = study.schema()
    total = study.n_runs
    if resume:
        store = ResultStore.resume(out, definition, total)
    else:
        store = ResultStore.create(out, definition, total, schema.names, force=force)
    done = store.done() if resume else set()
    todo = [run for run in range(total) if run not in done]
    traj_store = None
    keep: frozenset[int] = frozenset()
    if trajectories is not None and samples:
        traj_store = _trajectory_store(study, Path(trajectories), resume, force)
        stored = traj_store.runs()
        n_ctrl = len(study.labels)
        keep = (
            frozenset(
                study.run_id(p, s, c)
                for s in samples
                for p in range(study.n_points)
                for c in range(n_ctrl)
            )
            - stored
        )
    context = ChunkContext(
        _study_key(definition),
        study.doc,
        {label: study.spec.controllers[label] for label in study.labels},
        study.spec.metrics,
        study.owners,
        study.text_columns,
        keep,
    )
    outcome = StudyOutcome(Path(out), total, len(done & set(range(total))))
    if progress:
        progress(outcome.done, total)

    def store_chunk(rows: list[dict[str, Any]], kept: list[tuple[int, SimulationResult]]) -> None:
        if traj_store is not None and kept:
            by_run = {row["run"]: row for row in rows}
            traj_store.write([(by_run[run], res) for run, res in kept])
        store.append(rows, schema)
        outcome.computed += len(rows)
        if progress:
            progress(outcome.done, total)

    chunks = (todo[i : i + chunk_size] for i in range(0, len(todo), chunk_size))
    if not todo:
        return outcome
    if executor is None and (workers == 1 or len(todo) <= chunk_size):
        for chunk in chunks:
            store_chunk(*run_chunk(context, study.specs(chunk)))
        return outcome
    if executor is None:
        n = min(workers or os.cpu_count() or 1, math.ceil(len(todo) / chunk_size))
        with worker_pool(n) as pool:
            _drive(pool, context, study, chunks, store_chunk, max_pending or 2 * n)
    else:
        _drive(
            executor, context, study, chunks, store_chunk, max_pending or 2 * (os.cpu_count() or 1)
        )
    return outcome


def _drive(
    executor: Executor,
    context: ChunkContext,
    study: Study,
    chunks: Iterator[list[int]],
    store_chunk: Callable[[list[dict[str, Any]], list[tuple[int, SimulationResult]]], None],
    max_pending: int,
) -> None:
    """Keep ``max_pending`` chunks in flight; store each as it finishes."""
    pending: set[Future[Any]] = set()

    def submit() -> bool:
        chunk = next(chunks, None)
        if chunk is None:
            return False
        pending.add(executor.submit(run_chunk, context, study.specs(chunk)))
        return True

    try:
        while len(pending) < max_pending and submit():
            pass
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                pending.discard(future)
                store_chunk(*future.result())
                submit()
    finally:
        for future in pending:
            future.cancel()


def _trajectory_store(study: Study, path: Path, resume: bool, force: bool) -> TrajectoryStore:
    if path.suffix != ".zarr":
        raise ValueError(f"trajectories: the store must be a .zarr path, got {str(path)!r}")
    if path.exists() and not resume:
        if not force:
            raise OutputExistsError(f"{path} exists; use --resume or --force")
        shutil.rmtree(path)
    states: list[str] = []
    for label in study.labels:
        states += [n for n in study.spec.controllers[label].state_names if n not in states]
    steps = max(
        round(
            point.get("duration", study.spec.scenario.duration)
            / point.get("ts", study.spec.scenario.ts)
        )
        + 1
        for point in study.points
    )
    return TrajectoryStore(path, (*TRAJECTORY_SIGNALS, *states), steps).open()


@contextlib.contextmanager
def dask_executor(address: str | None = None, workers: int | None = None) -> Iterator[Executor]:
    """A :class:`concurrent.futures.Executor` on Dask: a new local cluster, or ``address``.

    Parameters
    ----------
    address : str, optional
        Scheduler of a running cluster (``tcp://HOST:PORT``); ``None`` starts a local cluster
        of single-threaded worker processes.
    workers : int, optional
        Workers of the local cluster; ``None``: every core.

    Raises
    ------
    ImportError
        If dask.distributed is not installed (``pip install 'auvsmc[dask]'``).
    """
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError("--dask needs dask.distributed: pip install 'auvsmc[dask]'") from None
    with contextlib.ExitStack() as stack:
        if address is None:
            # The workers' statistical profiler samples every thread's stack every 10 ms;
            # measured here, it costs about a tenth of the throughput of these short tasks.
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                cluster = stack.enter_context(
                    LocalCluster(
                        n_workers=workers or os.cpu_count() or 1,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                    )
                )
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(address))
        # Every worker imports auvsmc and loads the compiled kernel now, as the fork server
        # of the process pool does, so that the first chunks do not pay for it (and a worker
        # that cannot import auvsmc fails here, with its error).
        client.run(importlib.import_module, "auvsmc.sim._preload")
        yield client.get_executor()
