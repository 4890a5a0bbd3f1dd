"""Running a study: check everything, take the results directory, run the missing chunks.

:func:`run_study` checks every argument and the results directory first
(:func:`check_study_run`: nothing is created for a command that would be refused, nor a study
too large for the memory or the disk), then holds the writer locks
(:func:`auvsmc.io.exclusive_writer`) of the directory and of the trajectory store for the
whole run, sends lazy chunks of planned runs to an executor through
:func:`auvsmc.sim.batch.run_chunks` (default: a local process pool), and stores each finished
chunk (:mod:`auvsmc.studies.parts`) before it counts as done.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Container, Iterable, Iterator
from concurrent.futures import Executor
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvsmc.errors import InputError
from auvsmc.io import exclusive_writer
from auvsmc.provenance import provenance
from auvsmc.sim.batch import (
    CHUNK_SIZE,
    DEFAULT_LANES,
    BatchEngine,
    check_engine,
    check_parallelism,
    run_chunks,
)
from auvsmc.sim.result import SimulationResult
from auvsmc.studies.budget import Estimate, check_budget
from auvsmc.studies.chunks import ChunkContext, run_chunk
from auvsmc.studies.parts import write_part
from auvsmc.studies.plan import Study
from auvsmc.studies.storage import ResultStore, stored_runs
from auvsmc.studies.trajectories import TRAJECTORY_SIGNALS, TrajectoryStore, check_store_path

__all__ = [
    "StudyOutcome",
    "check_study_budget",
    "check_study_run",
    "missing_chunks",
    "run_study",
]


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


def check_study_run(
    study: Study,
    out: str | Path,
    *,
    workers: int | None = None,
    chunk_size: int = CHUNK_SIZE,
    resume: bool = False,
    force: bool = False,
    trajectories: str | Path | None = None,
    trajectory_samples: Iterable[int] | None = None,
    max_memory: int | None = None,
    max_disk: int | None = None,
) -> None:
    """Check the arguments of :func:`run_study` and its outputs, creating nothing.

    Raises
    ------
    ValueError
        A bad argument (naming it), results that ``resume``/``force`` may not take
        (:class:`~auvsmc.studies.storage.StudyMismatchError`), or a study too large for the
        memory or the disk (:class:`~auvsmc.studies.budget.BudgetError`, with the estimate).
    OutputExistsError
        ``out`` exists and neither ``resume`` nor ``force`` is given.
    """
    check_parallelism(workers, chunk_size)
    if resume and force:
        raise InputError("resume and force: give one (continue the study, or start again)")
    samples = {int(s) for s in trajectory_samples or ()}
    bad = sorted(s for s in samples if not 0 <= s < study.runs)
    if bad:
        raise InputError(
            f"trajectory samples: must be in 0..{study.runs - 1}, got "
            f"{', '.join(map(str, bad[:5]))}"
        )
    if samples and trajectories is None:
        raise InputError("trajectories: give a store (a .zarr path) for the kept trajectories")
    if trajectories is not None and samples:
        check_store_path(Path(trajectories), resume, force, study.definition.study_id)
    ResultStore.check_target(out, study.definition, study.n_runs, resume=resume, force=force)
    check_study_budget(
        study,
        out,
        trajectories,
        len(samples),
        chunk_size=chunk_size,
        max_memory=max_memory,
        max_disk=max_disk,
    )


def check_study_budget(
    study: Study,
    out: str | Path,
    trajectories: str | Path | None,
    n_samples: int,
    *,
    chunk_size: int = CHUNK_SIZE,
    max_memory: int | None = None,
    max_disk: int | None = None,
) -> None:
    """Refuse a study whose table, or the trajectories of ``n_samples`` samples, the memory
    or the disk cannot hold (:func:`auvsmc.studies.budget.check_budget`).

    Raises
    ------
    BudgetError
        With the estimate (rows x bytes per row; trajectories x samples x signals).
    """
    shape: dict[str, int] = {"chunk_size": chunk_size}
    if trajectories is not None and n_samples:
        variables, steps = _trajectory_shape(study)
        per_sample = study.n_points * len(study.labels)
        shape.update(trajectories=n_samples * per_sample, steps=steps, signals=len(variables) + 1)
    estimate = Estimate.of(study.definition, study.n_runs, **shape)
    store = Path(trajectories) if trajectories is not None else None
    check_budget(estimate, Path(out), store, max_memory=max_memory, max_disk=max_disk)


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
    max_memory: int | None = None,
    max_disk: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    max_pending: int | None = None,
    notice: Callable[[str], None] | None = None,
    engine: BatchEngine = "lanes",
    lanes: int = DEFAULT_LANES,
) -> StudyOutcome:
    """Run a study and store every finished chunk in ``out`` (a Parquet dataset directory).

    Parameters
    ----------
    study, out : Study, path
        What to run; the results directory (:mod:`auvsmc.studies.storage`).
    executor : concurrent.futures.Executor, optional
        Where chunks run (a process pool, :func:`~auvsmc.studies.executors.dask_executor`);
        not shut down here. ``None``: ``workers`` processes, or this one if ``workers == 1``.
    workers, chunk_size : int, optional
        Processes of the default pool (``None``: every core); runs per task.
    resume, force : bool
        Continue the same study in ``out`` (its definition is stored; ``runs`` may grow): run
        the runs with no row there, a corrupt part's again. Or replace the study's results.
    trajectories, trajectory_samples : path, iterable of int, optional
        Zarr store for the signals of the runs (every controller and point) of these samples.
    max_memory, max_disk : int, optional
        Bytes the table may take in memory, and the outputs on disk (default: the memory
        available, the free space); a larger study is refused before anything is written.
    progress, notice : callable, optional
        ``progress(done, total)`` at the start and after each stored chunk; ``notice(text)``
        with each message about the stored results (default: standard error).
    max_pending : int, optional
        Chunks submitted ahead of the finished ones (default: twice the workers).
    engine, lanes : {"lanes", "scalar"}, int
        The runs' engine (:func:`auvsmc.sim.batch.simulate_many`'s): ``lanes`` runs the
        metric-only runs a lane can hold ``lanes`` at a time. The table is bit-identical for
        any number of workers and for resume with one engine; the two engines agree to 1e-10.

    Returns
    -------
    StudyOutcome
        The results path and the runs done before and now.

    Raises
    ------
    auvsmc.io.DirectoryLockedError
        Another process is writing ``out`` or the store. Any other exception (Ctrl-C, a dead
        worker) propagates after the pending chunks are cancelled; every stored chunk stays.
    """
    samples = sorted({int(s) for s in trajectory_samples or ()})
    options: dict[str, Any] = {
        "workers": workers,
        "chunk_size": chunk_size,
        "resume": resume,
        "force": force,
        "trajectories": trajectories,
        "trajectory_samples": samples,
        "max_memory": max_memory,
        "max_disk": max_disk,
    }
    check_study_run(study, out, **options)
    check_engine(engine, lanes)
    # The trajectory store is an output as the results are: one writer (and one study) only.
    # Checked again under the locks: the directories may have changed since.
    store_lock = exclusive_writer(trajectories) if trajectories and samples else nullcontext()
    with exclusive_writer(out), store_lock:
        check_study_run(study, out, **options)
        return _run_locked(
            study,
            ResultStore(out),
            options,
            executor=executor,
            progress=progress,
            max_pending=max_pending,
            notice=notice or (lambda text: print(f"auvsmc: {text}", file=sys.stderr)),
            engine=(engine, lanes),
        )


def _run_locked(
    study: Study,
    store: ResultStore,
    options: dict[str, Any],
    *,
    executor: Executor | None,
    progress: Callable[[int, int], None] | None,
    max_pending: int | None,
    notice: Callable[[str], None],
    engine: tuple[str, int],
) -> StudyOutcome:
    """The body of :func:`run_study`, with the writer lock held."""
    definition, total, resume = study.definition, study.n_runs, options["resume"]
    record = provenance(seed=study.seed)
    done: set[int] = set()
    if resume:
        done, messages = stored_runs(store, definition, total)
        for text in messages:
            notice(text)
    store.start(definition, total, record, resume=resume)
    traj_store, keep = _trajectories(study, options)
    outcome = StudyOutcome(store.path, total, len(done))
    context = ChunkContext(
        definition.study_id,
        definition.document,
        study.controllers,
        definition.metrics,
        definition.owners,
        definition.text_columns,
        keep,
        *engine,
    )
    schema = definition.schema()
    if progress:
        progress(outcome.done, total)

    def store_chunk(
        result: tuple[list[dict[str, Any]], list[tuple[int, SimulationResult]]],
    ) -> None:
        rows, kept = result
        if traj_store is not None and kept:
            by_run = {row["run"]: row for row in rows}
            traj_store.write([(by_run[run], res) for run, res in kept])
        write_part(store.path, rows, schema, definition.study_id, record)
        outcome.computed += len(rows)
        if progress:
            progress(outcome.done, total)

    size = options["chunk_size"]
    run_chunks(
        run_chunk,
        context,
        (study.planned_runs(ids) for ids in missing_chunks(total, done, size)),
        store_chunk,
        n_chunks=-(-(total - len(done)) // size),
        executor=executor,
        workers=options["workers"],
        max_pending=max_pending,
    )
    if traj_store is not None:
        traj_store.consolidate()
    store.finish()
    return outcome


def missing_chunks(total: int, done: Container[int], size: int) -> Iterator[list[int]]:
    """The ids of the runs of ``0 .. total-1`` not in ``done``, in chunks of ``size``, made
    as they are consumed (a study of 10**8 runs is never a list of 10**8 ids).

    Examples
    --------
    >>> list(missing_chunks(7, {1, 2}, 2))
    [[0, 3], [4, 5], [6]]
    """
    chunk: list[int] = []
    for run in range(total):
        if run in done:
            continue
        chunk.append(run)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


def _trajectory_shape(study: Study) -> tuple[tuple[str, ...], int]:
    """The variables stored for a trajectory (besides ``t``) and its samples (the longest
    grid point's)."""
    states: list[str] = []
    for ctrl in study.controllers.values():
        states += [n for n in ctrl.state_names if n not in states]
    scenario = study.source.scenario
    steps = max(
        round(point.get("duration", scenario.duration) / point.get("ts", scenario.ts)) + 1
        for point in study.points
    )
    return (*TRAJECTORY_SIGNALS, *states), steps


def _trajectories(
    study: Study, options: dict[str, Any]
) -> tuple[TrajectoryStore | None, frozenset[int]]:
    """The trajectory store (opened) and the runs whose trajectories are still to keep."""
    samples = {int(s) for s in options["trajectory_samples"] or ()}
    if options["trajectories"] is None or not samples:
        return None, frozenset()
    variables, steps = _trajectory_shape(study)
    store = TrajectoryStore(Path(options["trajectories"]), variables, steps)
    store.open(replace=bool(options["force"]), study_id=study.definition.study_id)
    runs = frozenset(
        study.run_id(p, s, c)
        for s in samples
        for p in range(study.n_points)
        for c in range(len(study.labels))
    )
    return store, runs - store.runs()
