"""The tuning loop: optuna asks for gains, the evaluator scores them, optuna is told; resumable.

Trials are asked and told in a fixed order from one process, two at a time: trial ``k`` is
asked while trial ``k - 1`` runs, so the workers always have the next trial's runs queued, and
its parameters are drawn from the trials ``0 .. k - 2`` (the running one is not yet known, as
with two optuna workers). The order of asks and tells is the same for any number of workers
(without a pool the runs of a trial run when it is told), so with the same seed the table of
trials is too. The sampler is made afresh for each trial, seeded from ``(seed, index)``: it
keeps no state outside the study, so a resumed study asks exactly what an uninterrupted one
would have asked.

An interrupted trial (Ctrl-C, or a process that died: a trial still ``RUNNING`` in the storage
on resume) is marked failed with the user attribute ``interrupted``; it does not count, and its
parameters run again under its index. ``--resume`` refuses a study whose definition (the
file's document, ``[uncertainty]``, metric settings and the ``[tune]`` keys that decide trials)
differs from the stored one, naming the first differing field. The study is sampled in memory
and written through to its storage (:mod:`auvsmc.tuning.storage`).
"""

from __future__ import annotations

import json
import math
import warnings
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import optuna
from optuna.trial import FrozenTrial, TrialState

from auvsmc.errors import TuneMismatchError
from auvsmc.tuning.evaluate import Evaluator, PendingScore, Score
from auvsmc.tuning.settings import TuneSettings
from auvsmc.tuning.storage import WriteThrough, replica

__all__ = ["INDEX", "RESULT", "STUDY_NAME", "TrialLoop", "TuneMismatchError", "result_of"]

STUDY_NAME = "auvsmc-tune"
_DEFINITION = "auvsmc_definition"
#: The user attribute of a trial holding its score (see :func:`result_of`).
RESULT = "auvsmc"
#: The user attribute of a trial holding its index: its place in the order of trials.
INDEX = "auvsmc_index"
#: Trials asked and not yet told: the one running and the next, whose runs wait in the queue.
IN_FLIGHT = 2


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


def index_of(trial: FrozenTrial) -> int:
    """A trial's index (its place in the order of trials); its number if it has none."""
    return int(trial.user_attrs.get(INDEX, trial.number))


def counted(study: optuna.Study) -> list[FrozenTrial]:
    """The finished trials that count (not interrupted), by index."""
    trials = [
        t
        for t in study.get_trials(deepcopy=False)
        if t.state in (TrialState.COMPLETE, TrialState.FAIL) and not t.user_attrs.get("interrupted")
    ]
    return sorted(trials, key=index_of)


def result_of(trial: FrozenTrial) -> dict[str, Any]:
    """What a trial scored (failure_rate, feasible, reason, stats); ``{}`` if none."""
    return dict(trial.user_attrs.get(RESULT, {}))


@dataclass
class _Asked:
    """A trial that is asked and not yet told, and its runs once they are sent."""

    trial: optuna.Trial
    pending: PendingScore | None = None


@dataclass
class TrialLoop:
    """Asks, runs and tells trials of one optuna study until ``settings.trials`` count.

    ``study`` is in memory; ``stored`` writes its trials through to the RDB storage (``None``:
    the study is only in memory).
    """

    study: optuna.Study
    stored: WriteThrough | None
    settings: TuneSettings
    evaluator: Evaluator
    #: Called after each trial as ``progress(done, total, best, runs)``.
    progress: Callable[[int, int, float, int], None] | None = None
    _best: float | None = None
    #: Parameters of interrupted trials to run again, by index.
    _reruns: dict[int, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def open(
        cls,
        storage: optuna.storages.BaseStorage | None,
        definition: Mapping[str, Any],
        settings: TuneSettings,
        evaluator: Evaluator,
        resume: bool,
    ) -> TrialLoop:
        """Create the study (refused if it exists), or load it to resume (refused if changed).

        ``storage`` is an RDB storage, or ``None`` for a study in memory only.
        """
        directions: list[Literal["minimize", "maximize"]] = ["minimize"] * len(settings.objectives)
        sampler = _sampler(settings, 0)
        if storage is None:
            if resume:
                raise TuneMismatchError("--resume: the storage holds no tuning study to continue")
            study = optuna.create_study(sampler=sampler, directions=directions)
            return cls(study, None, settings, evaluator)
        names = {s.study_name for s in storage.get_all_studies()}
        if STUDY_NAME in names and not resume:
            raise FileExistsError(
                "the storage already holds a tuning study; use --resume to continue it or "
                "--force to start again"
            )
        if resume and STUDY_NAME not in names:
            raise TuneMismatchError("--resume: the storage holds no tuning study to continue")
        if resume:
            stored = optuna.load_study(study_name=STUDY_NAME, storage=storage)
            old = json.loads(stored.user_attrs.get(_DEFINITION, "{}"))
            diff = first_difference(old, json.loads(json.dumps(definition, default=str)))
            if diff:
                raise TuneMismatchError(
                    f"--resume: the file differs from the one the study was started from: {diff}; "
                    "use --force to start again"
                )
            _mark_running_interrupted(storage)
        else:
            stored = optuna.create_study(
                study_name=STUDY_NAME, storage=storage, sampler=sampler, directions=directions
            )
            stored.set_user_attr(_DEFINITION, json.dumps(definition, default=str))
        loop = cls(
            replica(stored, sampler),
            WriteThrough(storage, STUDY_NAME),
            settings,
            evaluator,
        )
        loop._reruns = _reruns(loop.study, len(counted(loop.study)), len(settings.space))
        return loop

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
        """Run trials until ``settings.trials`` count; returns how many ran now.

        Once a trial is told (in memory), the next one is asked and its runs are sent before
        either is written to the storage: the workers get new runs as soon as possible, and
        the writes overlap them.
        """
        done = len(counted(self.study))
        start = done
        asked: deque[_Asked] = deque()
        runs = 0
        try:
            self._store(None, self._fill(asked, done))
            while asked:
                head = asked[0]
                assert head.pending is not None
                self._tell(head.trial, head.pending.result())
                asked.popleft()
                done += 1
                self._store(head.trial, self._fill(asked, done))
                runs += self.settings.samples
                if self.progress:
                    self.progress(done, self.settings.trials, self.best(), runs)
        except KeyboardInterrupt:
            for item in asked:
                if item.pending is not None:
                    item.pending.cancel()
            for item in asked:
                self._interrupted(item.trial)
            raise
        return done - start

    def _fill(self, asked: deque[_Asked], done: int) -> list[optuna.Trial]:
        """Ask trials until ``IN_FLIGHT`` are asked (or all are) and send their runs."""
        fresh = []
        while len(asked) < IN_FLIGHT and done + len(asked) < self.settings.trials:
            item = _Asked(self._ask(done + len(asked)))
            asked.append(item)
            item.pending = self.evaluator.submit(item.trial.params, self.evaluator.tuning_samples())
            fresh.append(item.trial)
        return fresh

    def _store(self, told: optuna.Trial | None, fresh: list[optuna.Trial]) -> None:
        """Write a told trial and newly asked ones through to the storage."""
        if self.stored is None:
            return
        if told is not None:
            self.stored.finished(self._frozen(told))
        for trial in fresh:
            self.stored.started(self._frozen(trial))

    def _ask(self, index: int) -> optuna.Trial:
        """Ask trial ``index`` (an interrupted one's parameters again, if it has some)."""
        self.study.sampler = _sampler(self.settings, index)
        if index in self._reruns:
            self.study.enqueue_trial(self._reruns.pop(index), skip_if_exists=False)
        trial = self.study.ask()
        trial.set_user_attr(INDEX, index)
        for p in self.settings.space:
            trial.suggest_float(p.name, p.low, p.high, log=p.log)
        return trial

    def _frozen(self, trial: optuna.Trial) -> FrozenTrial:
        """The stored state of an asked trial (optuna has no public reader of one trial; the
        study's storage is in memory, so this is a lookup)."""
        return self.study._storage.get_trial(trial._trial_id)

    def _interrupted(self, trial: optuna.Trial) -> None:
        """Mark an asked trial failed and ``interrupted`` (unless it was told already)."""
        if self._frozen(trial).state.is_finished():
            return
        trial.set_user_attr("interrupted", True)
        self.study.tell(trial, state=TrialState.FAIL)
        if self.stored is not None:
            self.stored.finished(self._frozen(trial))

    def _tell(self, trial: optuna.Trial, score: Score) -> None:
        """Tell a trial its score, in memory (:meth:`_store` writes it through)."""
        feasible = score.feasible(self.settings.max_failure_rate)
        # One attribute: one row to write through to the storage.
        record = {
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


def _mark_running_interrupted(storage: optuna.storages.BaseStorage) -> None:
    """Mark the trials a process left running in the storage (it died) failed, interrupted."""
    study_id = storage.get_study_id_from_name(STUDY_NAME)
    for trial in storage.get_all_trials(study_id, deepcopy=False, states=(TrialState.RUNNING,)):
        # A storage addresses trials by their id, which FrozenTrial keeps private.
        storage.set_trial_user_attr(trial._trial_id, "interrupted", True)
        storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)


def _reruns(study: optuna.Study, done: int, n_params: int) -> dict[int, dict[str, Any]]:
    """Parameters of the interrupted trials with an index not yet done (the last of each)."""
    out: dict[int, dict[str, Any]] = {}
    for trial in study.get_trials(deepcopy=False, states=(TrialState.FAIL,)):
        index = index_of(trial)
        if trial.user_attrs.get("interrupted") and index >= done and len(trial.params) == n_params:
            out[index] = dict(trial.params)
    return out
