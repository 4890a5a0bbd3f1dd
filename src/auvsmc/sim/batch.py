"""Many runs at once: the chunked runner shared by every batch of runs, and
:func:`simulate_many` (scenarios x controllers x seeds, one row per run) built on it.

:func:`run_chunks` is the one place that splits runs into tasks, checks the worker and chunk
counts (:func:`check_parallelism`), keeps a bounded number of tasks in flight on a process
pool (or any :class:`concurrent.futures.Executor`) and hands each finished chunk to the caller;
Monte Carlo studies (:mod:`auvsmc.studies.runner`) use it too. Worker processes die with
the command that started them (:mod:`auvsmc.sim.pool_lifetime`), so a killed command leaves
no process behind, and ignore Ctrl-C, which the command handles.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import numbers
import os
import signal
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from typing import TYPE_CHECKING, Any, Literal, TypeVar

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import InputError, InputTypeError
from auvsmc.sim.defaults import CHUNK_SIZE, DEFAULT_LANES
from auvsmc.sim.engine import simulate
from auvsmc.sim.families import families
from auvsmc.sim.lanes import LaneRun, MetricRow, check_lanes, lane_ready, run_lanes
from auvsmc.sim.metrics import MetricSettings, summary
from auvsmc.sim.pool_lifetime import POOL_OWNER, arm_worker
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.workspace import Workspace

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "CHUNK_SIZE",
    "DEFAULT_LANES",
    "BatchEngine",
    "check_engine",
    "check_parallelism",
    "gc_paused",
    "ignore_interrupts",
    "run_chunks",
    "simulate_many",
    "worker_pool",
]


_Payload = TypeVar("_Payload")
_Result = TypeVar("_Result")


def _is_integer(value: object) -> bool:
    # An integer (Python's or numpy's), not a bool: 1.5 or True as a count or a seed is a
    # caller's mistake, not something to round.
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_engine(engine: object, lanes: object) -> None:
    """Check a batch engine's name and its lanes per batch.

    Raises
    ------
    InputError
        Naming the argument and its allowed values.
    """
    if engine not in ("lanes", "scalar"):
        raise InputError(f"engine: must be 'lanes' or 'scalar', got {engine!r}")
    check_lanes(lanes)


def check_parallelism(workers: int | None, chunk_size: int) -> None:
    """Check a worker count (``None``: every core) and a chunk size.

    Raises
    ------
    ValueError
        Naming the argument and its allowed range (positive integers).
    """
    if workers is not None and not (_is_integer(workers) and workers >= 1):
        raise InputError(
            f"workers: must be a positive integer or None (all cores), got {workers!r}"
        )
    if not (_is_integer(chunk_size) and chunk_size >= 1):
        raise InputError(f"chunk_size: must be a positive integer, got {chunk_size!r}")


def _scenario_list(value: Any) -> list[Any]:
    """The scenarios of a batch: one or a sequence, each of a registered family (a batch may
    mix families; each run's row has its family's metrics)."""
    kinds = tuple(family.scenario_type for family in families())
    items = [value] if isinstance(value, kinds) else list(value)
    if not items:
        raise InputError("scenarios: give at least one")
    for index, item in enumerate(items):
        if not isinstance(item, kinds):
            names = " or ".join(kind.__name__ for kind in kinds)
            raise InputTypeError(
                f"scenarios[{index}]: expected a {names}, got {type(item).__name__}"
            )
    return items


def _as_list(value: Any, kind: type, name: str) -> list[Any]:
    items = [value] if isinstance(value, kind) else list(value)
    if not items:
        raise InputError(f"{name}: give at least one")
    for item in items:
        if not isinstance(item, kind):
            raise InputTypeError(
                f"{name}: expected {kind.__name__} objects, got {type(item).__name__}"
            )
    return items


def _seeds(seeds: int | Iterable[int]) -> list[int]:
    if _is_integer(seeds):
        count = int(seeds)  # type: ignore[arg-type]
        if count < 1:
            raise InputError(f"seeds: a count must be >= 1, got {count}")
        return list(range(count))
    if isinstance(seeds, str | bytes) or not isinstance(seeds, Iterable):
        raise InputError(
            "seeds: must be a count (an integer >= 1) or an iterable of non-negative "
            f"integers, got {seeds!r}"
        )
    out = []
    for seed in seeds:
        if not (_is_integer(seed) and seed >= 0):
            raise InputError(f"seeds: each seed must be a non-negative integer, got {seed!r}")
        out.append(int(seed))
    if not out:
        raise InputError("seeds: give at least one seed, each a non-negative integer")
    return out


def ignore_interrupts() -> None:
    """Ignore SIGINT in this (worker) process: its parent stops it.

    Ctrl-C in a terminal reaches every process of the command's group. A worker waiting for
    its next chunk would die of the KeyboardInterrupt, and the pool would then be broken: the
    command would fail with ``BrokenProcessPool`` instead of stopping at its next safe point.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_start(initializer: Callable[..., object] | None, *initargs: Any) -> None:
    arm_worker()
    ignore_interrupts()
    if initializer is not None:
        initializer(*initargs)


def _mp_context() -> multiprocessing.context.BaseContext:
    """Where available, a fork server that has imported auvsmc: workers start in milliseconds.

    Forking this (possibly multi-threaded) process directly would be unsafe; the fork server
    is a fresh single-threaded process. Elsewhere, "spawn": a clean interpreter per worker.
    """
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(
            [
                "auvsmc.sim._forkserver",
                "auvsmc.sim.batch",
                "auvsmc.studies.chunks",
                "auvsmc.sim._preload",
            ]
        )
        return context
    return multiprocessing.get_context("spawn")


@contextlib.contextmanager
def _environment(**values: str) -> Iterator[None]:
    """Set environment variables for the processes started inside the block."""
    saved = {key: os.environ.get(key) for key in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for key, old in saved.items():
            if old is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = old


@contextlib.contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector for a chunk of runs.

    Runs make no reference cycles; the collector's passes over their many short-lived objects
    only cost time (about 8 % of a chunk).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


@contextlib.contextmanager
def worker_pool(
    workers: int, initializer: Callable[..., object] | None = None, initargs: tuple[Any, ...] = ()
) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` single-threaded processes that have imported auvsmc and die with
    this process."""
    # Workers are single-threaded: BLAS threads would only spin against each other.
    with (
        _environment(
            OPENBLAS_NUM_THREADS="1",
            OMP_NUM_THREADS="1",
            MKL_NUM_THREADS="1",
            **{POOL_OWNER: str(os.getpid())},
        ),
        ProcessPoolExecutor(
            workers,
            mp_context=_mp_context(),
            initializer=_worker_start,
            initargs=(initializer, *initargs),
        ) as pool,
    ):
        yield pool


# --- the chunked runner ------------------------------------------------------------------------


def run_chunks(
    task: Callable[[Any, _Payload], _Result],
    context: Any,
    chunks: Sequence[_Payload] | Iterator[_Payload],
    on_result: Callable[[_Result], None],
    *,
    n_chunks: int,
    executor: Executor | None = None,
    workers: int | None = None,
    max_pending: int | None = None,
) -> None:
    """Run ``task(context, chunk)`` for every chunk and pass each result to ``on_result``.

    ``executor=None`` runs on a local pool of ``workers`` processes (``None``: every core),
    or in this process when ``workers == 1`` or there is one chunk. Results arrive in the
    order chunks finish; ``max_pending`` chunks (default twice the workers) are in flight.
    An exception (a failed task, ``KeyboardInterrupt``) cancels the pending chunks and
    propagates; every result handed over before it stays handed over.
    """
    if n_chunks == 0:
        return
    if executor is None and (workers == 1 or n_chunks == 1):
        for chunk in chunks:
            on_result(task(context, chunk))
        return
    if executor is None:
        n = min(workers or os.cpu_count() or 1, n_chunks)
        with worker_pool(n) as pool:
            _drive(pool, task, context, iter(chunks), on_result, max_pending or 2 * n)
        return
    cores = os.cpu_count() or 1
    _drive(executor, task, context, iter(chunks), on_result, max_pending or 2 * cores)


def _drive(
    executor: Executor,
    task: Callable[[Any, Any], Any],
    context: Any,
    chunks: Iterator[Any],
    on_result: Callable[[Any], None],
    max_pending: int,
) -> None:
    """Keep ``max_pending`` chunks in flight; hand each over as it finishes."""
    pending: set[Future[Any]] = set()

    def submit() -> bool:
        chunk = next(chunks, None)
        if chunk is None:
            return False
        pending.add(executor.submit(task, context, chunk))
        return True

    try:
        while len(pending) < max_pending and submit():
            pass
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                pending.discard(future)
                on_result(future.result())
                submit()
    finally:
        for future in pending:
            future.cancel()


# --- simulate_many ------------------------------------------------------------------------------

#: One run of simulate_many: (run id, scenario index, controller index, seed).
_Run = tuple[int, int, int, int]
#: What every chunk of simulate_many needs: scenarios, controllers, windows, keep results,
#: the engine ("lanes" or "scalar") and the lanes per batch.
_Context = tuple[list[Any], list[SlidingModeController], MetricSettings | None, bool, str, int]
#: The engines of :func:`simulate_many` and the studies: the lane engine for metric-only
#: runs a lane can hold (:mod:`auvsmc.sim.lanes`), or every run on its own.
BatchEngine = Literal["lanes", "scalar"]


def _run_chunk(
    context: _Context, runs: Sequence[_Run]
) -> list[tuple[int, dict[str, Any], SimulationResult | None]]:
    scenarios, controllers, metrics, trajectories, engine, lanes = context
    out: list[tuple[int, dict[str, Any], SimulationResult | None]] = []
    workspace = None if trajectories else Workspace()
    on_lanes = [
        run
        for run in runs
        if engine == "lanes"
        and not trajectories
        and lane_ready(scenarios[run[1]], controllers[run[2]])
    ]
    with gc_paused():
        lane_rows = run_lanes(
            [LaneRun(scenarios[si], controllers[ci], seed) for _, si, ci, seed in on_lanes],
            metrics,
            lanes,
        )
        for (run, si, ci, seed), result in zip(on_lanes, lane_rows, strict=True):
            head = _head(run, si, controllers[ci], seed)
            out.append((run, {**head, **result.metrics, **_tail(result)}, None))
        on_lane_ids = {run[0] for run in on_lanes}
        for run, si, ci, seed in runs:
            if run in on_lane_ids:
                continue
            ctrl = controllers[ci]
            res = simulate(scenarios[si], ctrl, seed=seed, workspace=workspace)
            row = _head(run, si, ctrl, seed)
            row.update(summary(res) if metrics is None else metrics.summary(res))
            row.update(_tail(res))
            out.append((run, row, res if trajectories else None))
    return out


def _head(run: int, si: int, ctrl: SlidingModeController, seed: int) -> dict[str, Any]:
    return {"run": run, "scenario": si, "controller": ctrl.display_name, "seed": seed}


def _tail(result: SimulationResult | MetricRow) -> dict[str, Any]:
    return {"message": result.message, "failure_time": result.failure_time}


def simulate_many(
    scenarios: Any,
    controllers: SlidingModeController | Sequence[SlidingModeController],
    seeds: int | Iterable[int] = 1,
    workers: int | None = None,
    trajectories: bool = False,
    chunk_size: int = CHUNK_SIZE,
    metrics: MetricSettings | None = None,
    engine: BatchEngine = "lanes",
    lanes: int = DEFAULT_LANES,
) -> pd.DataFrame:
    """Run every scenario with every controller and every seed; one metrics row per run.

    Parameters
    ----------
    scenarios : Scenario, TorpedoScenario, or a sequence of them
        Test conditions, of any registered family (the rows of a torpedo run add its path
        metrics); the row's ``scenario`` column is the index in this list.
    controllers : SlidingModeController or sequence of them
        Controllers; the row's ``controller`` column is the ``display_name``.
    seeds : int or iterable of int
        Noise seeds; an integer ``n`` means seeds ``0 .. n-1``.
    workers : int, optional
        Worker processes; ``None`` uses every core, 1 runs in this process. A run depends only
        on its scenario, controller and seed, so the table is bit-identical for any number of
        workers.
    trajectories : bool
        Also keep every run's :class:`~auvsmc.sim.result.SimulationResult` in a ``result`` column
        (memory grows by about 3 MB per 20 s run).
    chunk_size : int
        Runs per task sent to a worker.
    metrics : MetricSettings, optional
        Metric windows and tolerances (a scenario file's ``[metrics]``); ``None``: SPEC §6's
        defaults (RMS over ``[15, T]``, chattering over ``[12, T]``), which are empty for a
        run shorter than 12 s: give ``MetricSettings(steady_start=..., chattering_start=...)``.
    engine : {"lanes", "scalar"}
        ``lanes`` (default): the runs whose signals are not kept and that a lane can hold
        (:func:`auvsmc.sim.lanes.lane_ready`: a built-in law, on the paper's vehicle with ideal
        rudders or on a torpedo AUV) run ``lanes`` at a time on the lane engine, their metrics
        accumulated in the loop; every other run, and every run with ``scalar``, runs with
        :func:`auvsmc.simulate`. The two agree to 1e-10 (tests), not to the bit.
    lanes : int
        Runs per lane batch (docs/performance.md has the measured sweep).

    Notes
    -----
    Worker processes come from a fork server (``spawn`` where there is none), so a script that
    calls this with ``workers != 1`` should guard its entry point with
    ``if __name__ == "__main__":``, as for any multiprocessing code.

    Returns
    -------
    pandas.DataFrame
        One row per run, ordered scenario-major then controller then seed: ``run``,
        ``scenario``, ``controller``, ``seed``, ``status``, every SPEC §6 metric of
        :func:`auvsmc.sim.metrics.summary`, ``message``, ``failure_time`` (and ``result``).
        Failed runs (``singular``, ``diverged``) are rows with their status, never dropped.
    """
    scenario_list = _scenario_list(scenarios)
    controller_list = _as_list(controllers, SlidingModeController, "controllers")
    seed_list = _seeds(seeds)
    check_parallelism(workers, chunk_size)
    check_engine(engine, lanes)
    if metrics is not None and not isinstance(metrics, MetricSettings):
        raise InputTypeError(f"metrics: expected MetricSettings, got {type(metrics).__name__}")
    runs: list[_Run] = [
        (i, si, ci, seed)
        for i, (si, ci, seed) in enumerate(
            (si, ci, seed)
            for si in range(len(scenario_list))
            for ci in range(len(controller_list))
            for seed in seed_list
        )
    ]
    chunks = [runs[i : i + chunk_size] for i in range(0, len(runs), chunk_size)]
    results: list[tuple[int, dict[str, Any], SimulationResult | None]] = []
    context: _Context = (scenario_list, controller_list, metrics, trajectories, engine, lanes)
    run_chunks(_run_chunk, context, chunks, results.extend, n_chunks=len(chunks), workers=workers)
    results.sort(key=lambda item: item[0])
    import pandas as pd  # here, not with ``import auvsmc`` (about half a second)

    frame = pd.DataFrame([row for _, row, _ in results])
    if trajectories:
        frame["result"] = pd.Series([res for _, _, res in results], dtype=object)
    return frame
