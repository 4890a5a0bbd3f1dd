"""One trial's runs: the tuned gains on the same Monte Carlo samples, in parallel, and their score.

Samples are drawn exactly as in a study (:meth:`auvsmc.studies.study.Study.sample`,
``SeedSequence(seed, spawn_key=(i,))``): every trial runs samples ``0 .. samples-1`` (common
random numbers, so that two trials differ by their gains, not by their noise), and the holdout
check runs samples ``HOLDOUT_START + j``, which no trial has seen. The runs of a trial are split
into a few contiguous chunks per worker and run by :func:`auvsmc.studies.chunks.run_chunk`; a run
depends only on its gains and sample, so the scores are bit-identical for any number of workers.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from auvsmc.files.fieldpaths import lookup
from auvsmc.files.scenario_file import ScenarioFile
from auvsmc.files.sections import SweepAxis
from auvsmc.sim.batch import worker_pool
from auvsmc.studies.chunks import ChunkContext, run_chunk
from auvsmc.studies.plan import Study
from auvsmc.studies.planned_run import PlannedRun
from auvsmc.tuning.settings import TuneSettings

__all__ = ["HOLDOUT_START", "Evaluator", "PendingRows", "PendingScore", "Score"]

#: First sample index of the holdout check: far above any tuning sample.
HOLDOUT_START = 1 << 40
#: Chunks of a trial's runs per worker (see :meth:`Evaluator.rows`).
CHUNKS_PER_WORKER = 2


@dataclass(frozen=True)
class Score:
    """What a set of gains scored on some samples."""

    #: The objectives' values (NaN if a metric's statistic is NaN).
    values: tuple[float, ...]
    #: The statistic of every metric over the runs that ended ``ok``.
    stats: dict[str, float]
    failure_rate: float
    #: The first failure's reason, or "".
    reason: str

    def feasible(self, max_failure_rate: float) -> bool:
        return self.failure_rate <= max_failure_rate

    @property
    def valid(self) -> bool:
        return all(math.isfinite(v) for v in self.values)


def _statistic(values: np.ndarray, statistic: str) -> float:
    if values.size == 0:
        return math.nan
    if statistic == "mean":
        return float(np.mean(values))
    if statistic == "median":
        return float(np.median(values))
    return float(np.percentile(values, 95))


@dataclass
class PendingRows:
    """The chunks of some runs, running on a pool (``futures``) or waiting to run here."""

    context: ChunkContext
    parts: list[list[PlannedRun]]
    futures: list[Future[Any]]

    def rows(self) -> list[dict[str, Any]]:
        """The rows of the runs, in order (waits for the pool; runs them here without one)."""
        if not self.futures:
            return [row for part in self.parts for row in run_chunk(self.context, part)[0]]
        try:
            return [row for future in self.futures for row in future.result()[0]]
        finally:
            self.cancel()

    def cancel(self) -> None:
        """Drop the chunks that have not started (an interrupted trial's)."""
        for future in self.futures:
            future.cancel()


@dataclass
class PendingScore:
    """A trial's runs, sent (:meth:`Evaluator.submit`); :meth:`result` waits and scores them."""

    evaluator: Evaluator
    pending: PendingRows

    def result(self) -> Score:
        return self.evaluator.score(self.pending.rows())

    def cancel(self) -> None:
        self.pending.cancel()


class Evaluator:
    """Runs gains on samples of a scenario file, in this process or on a pool of workers.

    Parameters
    ----------
    spec : ScenarioFile
        The file (scenario, ``[uncertainty]``, controllers, metric settings).
    settings : TuneSettings
        The tuned controller, space, objectives, statistic and seed.
    executor : Executor, optional
        Where chunks run; ``None``: this process.
    workers : int
        Chunks per trial (one per worker).
    """

    def __init__(
        self,
        spec: ScenarioFile,
        settings: TuneSettings,
        executor: Executor | None = None,
        workers: int = 1,
    ) -> None:
        self.settings = settings
        doc = spec.document()
        paths = [p for param in settings.space for p in param.paths]
        # The tuned fields are axes of one point at their nominal values: the study then knows
        # their owner (the controller), and a trial's specs replace the values.
        axes = [SweepAxis((p,), (lookup(doc, p),)) for p in paths]
        self.study = Study(
            spec, runs=1, seed=settings.seed, axes=axes, controllers=[settings.controller]
        )
        self.context = ChunkContext(
            # Workers cache built scenarios by this key: the document decides them.
            study_id="tune-"
            + hashlib.sha256(
                json.dumps(self.study.definition.document, sort_keys=True, default=str).encode()
            ).hexdigest()[:16],
            doc=self.study.definition.document,
            controllers={settings.controller: spec.controllers[settings.controller]},
            metrics=spec.metrics,
            owners=self.study.owners,
        )
        self.nominal = {p: lookup(doc, p) for p in paths}
        self.executor = executor
        self.workers = max(1, workers)
        self._samples: dict[int, tuple[int, dict[str, Any]]] = {}

    def _drawn(self, index: int) -> tuple[int, dict[str, Any]]:
        if index not in self._samples:
            self._samples[index] = self.study.sample(index)
        return self._samples[index]

    def specs(self, params: Mapping[str, float], samples: Sequence[int]) -> list[PlannedRun]:
        """The runs of ``params`` (optuna name -> value) on the given sample indices."""
        values = {
            p: v for param in self.settings.space for p in param.paths for v in [params[param.name]]
        }
        out = []
        for i, index in enumerate(samples):
            noise_seed, drawn = self._drawn(index)
            out.append(
                PlannedRun(i, 0, index, self.settings.controller, noise_seed, {**drawn, **values})
            )
        return out

    def rows(self, specs: Sequence[PlannedRun], chunks: int | None = None) -> list[dict[str, Any]]:
        """One summary row per spec, in the order of ``specs`` (see :meth:`submit_rows`)."""
        return self.submit_rows(specs, chunks).rows()

    def submit_rows(self, specs: Sequence[PlannedRun], chunks: int | None = None) -> PendingRows:
        """Send the runs of ``specs`` to the workers; their rows come from the result.

        The runs are split into ``CHUNKS_PER_WORKER`` contiguous chunks per worker: the pool
        hands a chunk to whichever worker is free, so a worker slowed by another process does
        not hold the trial back by a whole half of its runs. With a pool every chunk goes to it,
        even a single one (this process asks the next trial meanwhile); without one the runs
        wait for :meth:`PendingRows.rows` and run in this process.
        """
        n = max(1, min(len(specs), chunks or self.workers * CHUNKS_PER_WORKER))
        size = math.ceil(len(specs) / n)
        parts = [list(specs[i : i + size]) for i in range(0, len(specs), size)]
        if self.executor is None:
            return PendingRows(self.context, parts, [])
        futures = [self.executor.submit(run_chunk, self.context, part) for part in parts]
        return PendingRows(self.context, parts, futures)

    def score(self, rows: Sequence[Mapping[str, Any]]) -> Score:
        """The objectives, metric statistics and failure rate of a trial's rows."""
        ok = [row for row in rows if row["status"] == "ok"]
        failed = [row for row in rows if row["status"] != "ok"]
        stats = {
            m: _statistic(
                np.array([float(row[m]) for row in ok], dtype=float), self.settings.statistic
            )
            for m in self.settings.metric_columns
        }
        values = tuple(o.value(stats) for o in self.settings.objectives)
        values = tuple(v if math.isfinite(v) else math.nan for v in values)
        reason = f"{failed[0]['status']}: {failed[0]['message']}" if failed else ""
        if not ok:
            reason = reason or "no run"
        return Score(values, stats, len(failed) / max(1, len(rows)), reason)

    def evaluate(self, params: Mapping[str, float], samples: Sequence[int]) -> Score:
        """The score of ``params`` on ``samples``."""
        return self.submit(params, samples).result()

    def submit(self, params: Mapping[str, float], samples: Sequence[int]) -> PendingScore:
        """Start the runs of ``params`` on ``samples``; :meth:`PendingScore.result` scores them."""
        return PendingScore(self, self.submit_rows(self.specs(params, samples)))

    def tuning_samples(self) -> range:
        return range(self.settings.samples)

    def holdout_samples(self) -> range:
        return range(HOLDOUT_START, HOLDOUT_START + self.settings.holdout)

    def nominal_params(self) -> dict[str, float]:
        """The file's own gains, as optuna parameters (a pair's first channel)."""
        return {param.name: float(self.nominal[param.paths[0]]) for param in self.settings.space}

    def with_nominal(self, specs: Sequence[PlannedRun]) -> list[PlannedRun]:
        """``specs`` with the file's own gains (every channel as in the file)."""
        return [replace(s, values={**s.values, **self.nominal}) for s in specs]


@contextlib.contextmanager
def executor_for(workers: int) -> Iterator[Executor | None]:
    """A pool of ``workers`` processes (the studies' fork-server pool), or ``None`` for 1."""
    if workers <= 1:
        yield None
        return
    with worker_pool(workers) as pool:
        # Start the workers now (the fork server loads the kernels), while this process opens
        # the storage and asks the first trials: their runs then find the pool ready.
        for _ in range(workers):
            pool.submit(os.getpid)
        yield pool
