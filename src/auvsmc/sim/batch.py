"""Many runs at once: :func:`simulate_many` (scenarios x controllers x seeds), one row per run."""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import numbers
import os
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import pandas as pd

from auvsmc.control.controllers import SlidingModeController
from auvsmc.model.scenario import Scenario
from auvsmc.sim.engine import Workspace, simulate
from auvsmc.sim.metrics import summary
from auvsmc.sim.result import SimulationResult

__all__ = ["gc_paused", "simulate_many", "worker_pool"]

#: Runs per task sent to a worker: large enough that task overhead is small against the
#: few-millisecond runs, small enough to balance the load.
CHUNK_SIZE = 250

_WORKER: dict[str, Any] = {}


def _as_list(value: Any, kind: type, name: str) -> list[Any]:
    items = [value] if isinstance(value, kind) else list(value)
    if not items:
        raise ValueError(f"{name}: give at least one")
    for item in items:
        if not isinstance(item, kind):
            raise TypeError(f"{name}: expected {kind.__name__} objects, got {type(item).__name__}")
    return items


def _seeds(seeds: int | Iterable[int]) -> list[int]:
    if isinstance(seeds, numbers.Integral) and not isinstance(seeds, bool):
        seeds = int(seeds)
        if seeds < 1:
            raise ValueError(f"seeds: a count must be >= 1, got {seeds}")
        return list(range(seeds))
    out = [int(s) for s in seeds]  # type: ignore[union-attr]
    if not out or min(out) < 0:
        raise ValueError("seeds: give at least one seed, each a non-negative integer")
    return out


def _mp_context() -> multiprocessing.context.BaseContext:
    """Where available, a fork server that has imported auvsmc: workers start in milliseconds.

    Forking this (possibly multi-threaded) process directly would be unsafe; the fork server
    is a fresh single-threaded process. Elsewhere, "spawn": a clean interpreter per worker.
    """
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(
            ["auvsmc.sim.batch", "auvsmc.studies.study", "auvsmc.sim._preload"]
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
    workers: int, initializer: Any = None, initargs: tuple[Any, ...] = ()
) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` single-threaded processes that have imported auvsmc."""
    # Workers are single-threaded: BLAS threads would only spin against each other.
    with (
        _environment(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1"),
        ProcessPoolExecutor(
            workers, mp_context=_mp_context(), initializer=initializer, initargs=initargs
        ) as pool,
    ):
        yield pool


def _init_worker(scenarios: list[Scenario], controllers: list[SlidingModeController]) -> None:
    _WORKER["scenarios"] = scenarios
    _WORKER["controllers"] = controllers


def _run_chunk(
    specs: Sequence[tuple[int, int, int, int]],
    trajectories: bool,
    scenarios: list[Scenario] | None = None,
    controllers: list[SlidingModeController] | None = None,
) -> list[tuple[int, dict[str, Any], SimulationResult | None]]:
    scenarios = scenarios if scenarios is not None else _WORKER["scenarios"]
    controllers = controllers if controllers is not None else _WORKER["controllers"]
    with gc_paused():
        return _run_specs(specs, trajectories, scenarios, controllers)


def _run_specs(
    specs: Sequence[tuple[int, int, int, int]],
    trajectories: bool,
    scenarios: list[Scenario],
    controllers: list[SlidingModeController],
) -> list[tuple[int, dict[str, Any], SimulationResult | None]]:
    out = []
    workspace = None if trajectories else Workspace()
    for run, si, ci, seed in specs:
        ctrl = controllers[ci]
        res = simulate(scenarios[si], ctrl, seed=seed, workspace=workspace)
        row: dict[str, Any] = {
            "run": run,
            "scenario": si,
            "controller": ctrl.display_name,
            "seed": seed,
        }
        row.update(summary(res))
        row["message"] = res.message
        row["failure_time"] = res.failure_time
        out.append((run, row, res if trajectories else None))
    return out


def simulate_many(
    scenarios: Scenario | Sequence[Scenario],
    controllers: SlidingModeController | Sequence[SlidingModeController],
    seeds: int | Iterable[int] = 1,
    workers: int | None = None,
    trajectories: bool = False,
    chunk_size: int = CHUNK_SIZE,
) -> pd.DataFrame:
    """Run every scenario with every controller and every seed; one metrics row per run.

    Parameters
    ----------
    scenarios : Scenario or sequence of Scenario
        Test conditions; the row's ``scenario`` column is the index in this list.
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
    scenario_list = _as_list(scenarios, Scenario, "scenarios")
    controller_list = _as_list(controllers, SlidingModeController, "controllers")
    seed_list = _seeds(seeds)
    if workers is not None and workers < 1:
        raise ValueError(f"workers: must be >= 1 or None (all cores), got {workers}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size: must be >= 1, got {chunk_size}")
    specs = [
        (i, si, ci, seed)
        for i, (si, ci, seed) in enumerate(
            (si, ci, seed)
            for si in range(len(scenario_list))
            for ci in range(len(controller_list))
            for seed in seed_list
        )
    ]
    chunks = [specs[i : i + chunk_size] for i in range(0, len(specs), chunk_size)]
    n_workers = min(workers or os.cpu_count() or 1, len(chunks))
    results: list[tuple[int, dict[str, Any], SimulationResult | None]] = []
    if n_workers == 1:
        for chunk in chunks:
            results += _run_chunk(chunk, trajectories, scenario_list, controller_list)
    else:
        with worker_pool(n_workers, _init_worker, (scenario_list, controller_list)) as pool:
            for part in pool.map(_run_chunk, chunks, [trajectories] * len(chunks)):
                results += part
    results.sort(key=lambda item: item[0])
    frame = pd.DataFrame([row for _, row, _ in results])
    if trajectories:
        frame["result"] = pd.Series([res for _, _, res in results], dtype=object)
    return frame
