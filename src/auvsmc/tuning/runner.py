"""The tuning loop: optuna asks for gains, the evaluator scores them, optuna is told; resumable.

Trials are asked and told one at a time, in order, from one process (the samples of a trial run
in parallel): with the same seed, the table of trials is the same for any number of workers.
The sampler is made afresh for each trial, seeded from ``(seed, index)`` where ``index`` counts
the trials done: it keeps no state outside the storage, so a resumed study asks exactly what an
uninterrupted one would have asked.

An interrupted trial (Ctrl-C, or a process that died: a trial still ``RUNNING`` on resume) is
marked failed with the user attribute ``interrupted`` and its parameters are enqueued again; it
does not count, and its rerun has its index. ``--resume`` refuses a study whose definition (the
file's document, ``[uncertainty]``, metric settings and the ``[tune]`` keys that decide trials)
differs from the stored one, naming the first differing field.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import optuna
import sqlalchemy
from optuna.trial import FrozenTrial, TrialState

from auvsmc.tuning.evaluate import Evaluator, Score
from auvsmc.tuning.settings import TuneSettings

__all__ = ["RESULT", "STUDY_NAME", "TrialLoop", "TuneMismatchError", "open_storage", "result_of"]

STUDY_NAME = "auvsmc-tune"
_DEFINITION = "auvsmc_definition"
#: The user attribute of a trial holding its score (see :func:`result_of`).
RESULT = "auvsmc"


class TuneMismatchError(ValueError):
    """``--resume`` of a study that was started from a different file or ``[tune]``."""


def open_storage(url: str) -> optuna.storages.BaseStorage:
    """An optuna RDB storage at ``url``; :class:`ValueError` naming it if it cannot be opened."""
    try:
        storage = optuna.storages.RDBStorage(url)
    except Exception as exc:  # any driver or connection error: the URL is what is wrong
        reason = " ".join(str(exc).split())[:300]
        raise ValueError(
            f"--storage {url!r}: cannot open the storage ({type(exc).__name__}: {reason})"
        ) from None
    if storage.engine.name == "sqlite":
        _fast_sqlite(storage.engine)
    return storage


def _fast_sqlite(engine: sqlalchemy.engine.Engine) -> None:
    """Write-ahead log and no fsync per commit for the SQLite file of a study.

    Every ask and tell is several transactions; with SQLite's default (an fsync each), they
    cost tens of milliseconds on a busy disk, more than a trial's runs. In WAL mode with
    ``synchronous=NORMAL`` a commit survives the process being killed (only a power cut can
    lose the last trials) and the file is never corrupted.
    """

    def pragmas(dbapi_connection: Any, _record: Any) -> None:
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    engine.dispose()  # pooled connections were opened without the pragmas
    sqlalchemy.event.listen(engine, "connect", pragmas)


def _flat(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, Mapping):
        out: dict[str, Any] = {}
        for key, sub in value.items():
            out.update(_flat(sub, f"{prefix}.{key}" if prefix else str(key)))
        return out or {prefix: {}}
    if isinstance(value, list):
        out = {}
        for i, sub in enumerate(value):
            out.update(_flat(sub, f"{prefix}.{i}"))
        return out or {prefix: []}
    return {prefix: value}


def first_difference(old: Mapping[str, Any], new: Mapping[str, Any]) -> str | None:
    """``path (was X, now Y)`` of the first field that differs, or ``None``."""
    a, b = _flat(old), _flat(new)
    for key in sorted(set(a) | set(b)):
        if a.get(key, "(absent)") != b.get(key, "(absent)"):
            return f"{key} (was {a.get(key, '(absent)')!r}, now {b.get(key, '(absent)')!r})"
    return None


def _sampler(settings: TuneSettings, index: int) -> optuna.samplers.BaseSampler:
    """The sampler of the trial ``index``, seeded from ``(seed, index)``; the failure-rate
    constraint reaches TPE and NSGA-II through ``Trial.set_constraint``."""
    seed = int(np.random.SeedSequence(settings.seed, spawn_key=(index,)).generate_state(1)[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        if settings.sampler == "cmaes":
            return optuna.samplers.CmaEsSampler(seed=seed)
        if settings.sampler == "nsga2":
            return optuna.samplers.NSGAIISampler(population_size=settings.population, seed=seed)
        return optuna.samplers.TPESampler(seed=seed, multivariate=True)


def counted(study: optuna.Study) -> list[FrozenTrial]:
    """The finished trials that count (not interrupted), by index."""
    trials = [
        t
        for t in study.get_trials(deepcopy=False)
        if t.state in (TrialState.COMPLETE, TrialState.FAIL) and not t.user_attrs.get("interrupted")
    ]
    return sorted(trials, key=lambda t: result_of(t).get("index", t.number))


def result_of(trial: FrozenTrial) -> dict[str, Any]:
    """What a trial scored (index, failure_rate, feasible, reason, stats); ``{}`` if none."""
    return dict(trial.user_attrs.get(RESULT, {}))


@dataclass
class TrialLoop:
    """Asks, runs and tells trials of one optuna study until ``settings.trials`` count."""

    study: optuna.Study
    storage: optuna.storages.BaseStorage
    settings: TuneSettings
    evaluator: Evaluator
    #: Called after each trial as ``progress(done, total, best, runs)``.
    progress: Callable[[int, int, float, int], None] | None = None
    _best: float | None = None

    @classmethod
    def open(
        cls,
        storage: optuna.storages.BaseStorage,
        definition: Mapping[str, Any],
        settings: TuneSettings,
        evaluator: Evaluator,
        resume: bool,
    ) -> TrialLoop:
        """Create the study (refused if it exists), or load it to resume (refused if changed)."""
        directions: list[Literal["minimize", "maximize"]] = ["minimize"] * len(settings.objectives)
        names = {s.study_name for s in storage.get_all_studies()}
        if STUDY_NAME in names and not resume:
            raise FileExistsError(
                "the storage already holds a tuning study; use --resume to continue it or "
                "--force to start again"
            )
        if resume and STUDY_NAME not in names:
            raise TuneMismatchError("--resume: the storage holds no tuning study to continue")
        sampler = _sampler(settings, 0)
        if resume:
            study = optuna.load_study(study_name=STUDY_NAME, storage=storage, sampler=sampler)
            stored = json.loads(study.user_attrs.get(_DEFINITION, "{}"))
            diff = first_difference(stored, json.loads(json.dumps(definition, default=str)))
            if diff:
                raise TuneMismatchError(
                    f"--resume: the file differs from the one the study was started from: {diff}; "
                    "use --force to start again"
                )
        else:
            study = optuna.create_study(
                study_name=STUDY_NAME, storage=storage, sampler=sampler, directions=directions
            )
            study.set_user_attr(_DEFINITION, json.dumps(definition, default=str))
        loop = cls(study, storage, settings, evaluator)
        loop.recover()
        return loop

    def recover(self) -> None:
        """Mark trials left running (an interrupted process) failed and enqueue them again."""
        for trial in self.study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            self._interrupted(trial.number, trial.params)

    def _interrupted(self, number: int, params: Mapping[str, Any]) -> None:
        study_id = self.storage.get_study_id_from_name(STUDY_NAME)
        trial_id = self.storage.get_trial_id_from_study_id_trial_number(study_id, number)
        self.storage.set_trial_user_attr(trial_id, "interrupted", True)
        self.study.tell(number, state=TrialState.FAIL)
        if len(params) == len(self.settings.space):
            self.study.enqueue_trial(dict(params), skip_if_exists=False)

    def best(self) -> float:
        """The least first objective of the feasible completed trials so far (NaN if none)."""
        if self._best is None:
            values = [
                t.values[0]
                for t in counted(self.study)
                if t.state == TrialState.COMPLETE and result_of(t).get("feasible", False)
            ]
            self._best = min(values) if values else math.nan
        return self._best

    def run(self) -> int:
        """Run trials until ``settings.trials`` count; returns how many ran now."""
        done = len(counted(self.study))
        ran = 0
        runs = 0
        while done < self.settings.trials:
            self.study.sampler = _sampler(self.settings, done)
            trial = self.study.ask()
            try:
                params = {
                    p.name: trial.suggest_float(p.name, p.low, p.high, log=p.log)
                    for p in self.settings.space
                }
                score = self.evaluator.evaluate(params, self.evaluator.tuning_samples())
            except KeyboardInterrupt:
                self._interrupted(trial.number, trial.params)
                raise
            self._tell(trial, done, score)
            done += 1
            ran += 1
            runs += self.settings.samples
            if self.progress:
                self.progress(done, self.settings.trials, self.best(), runs)
        return ran

    def _tell(self, trial: optuna.Trial, index: int, score: Score) -> None:
        feasible = score.feasible(self.settings.max_failure_rate)
        # One attribute, one write: every storage write is a transaction.
        record = {
            "index": index,
            "failure_rate": score.failure_rate,
            "feasible": feasible,
            "reason": score.reason,
            "stats": {k: v for k, v in score.stats.items() if math.isfinite(v)},
        }
        trial.set_user_attr(RESULT, record)
        if self.settings.sampler != "cmaes":
            trial.set_constraint(
                "failure_rate", score.failure_rate - self.settings.max_failure_rate
            )
        # CMA-ES has no constraints in optuna: an infeasible trial is told as failed instead.
        if not score.valid or (self.settings.sampler == "cmaes" and not feasible):
            self.study.tell(trial, state=TrialState.FAIL)
        else:
            self.study.tell(trial, list(score.values))
            if feasible and self._best is not None:
                self._best = (
                    score.values[0] if math.isnan(self._best) else min(self._best, score.values[0])
                )
