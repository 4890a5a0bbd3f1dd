"""Where a tuning study is kept: its optuna RDB storage, and the copy in memory that samples.

The study the sampler reads lives in optuna's in-memory storage, and every trial is written
through to the RDB (SQLite at ``DIR/study.db``, or any ``--storage`` URL) when it starts and
when it ends. The RDB therefore always holds every finished trial and the parameters of every
running one, which is all that resuming needs, at a third of optuna's own cost: optuna on an
RDB runs a transaction for every parameter and attribute and re-reads the running trial from
the database for each, about 43 ms of SQLAlchemy per trial of three parameters on this
project's 2-core machine, against about 15 ms for the writes of :class:`WriteThrough` (8 ms
when the workers leave the core alone; docs/performance.md). One process works on a study at
a time (the ``DIR`` lock; ``--resume`` treats running trials as interrupted), so the copy in
memory is the study, not a cache that could go stale.

A storage that fails (a full disk, a corrupt file) raises :class:`TuneStorageError`, one line
naming the storage and SQLite's reason: the trials stored before are kept, and ``--resume``
continues from them once the storage works again.
"""

from __future__ import annotations

import copy
import sqlite3
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import optuna
import sqlalchemy
from optuna.trial import FrozenTrial, TrialState

from auvsmc.errors import TuneStorageError

__all__ = [
    "TuneStorageError",
    "WriteThrough",
    "open_storage",
    "replica",
    "sqlite_url",
    "storage_errors",
]


def sqlite_url(path: str | Path) -> str:
    """The SQLAlchemy URL of the SQLite file ``path``, escaped: a ``?``, ``%`` or ``#`` in the
    path stays part of the file name (optuna formats the URL, so braces are escaped too).

    Examples
    --------
    >>> sqlite_url("/data/x?mode=ro/study.db")
    'sqlite:////data/x%3Fmode%3Dro/study.db'
    """
    url = sqlalchemy.engine.URL.create("sqlite", database=str(path))
    rendered = url.render_as_string(hide_password=False)
    return rendered.replace("{", "%7B").replace("}", "%7D")


def _reason(exc: BaseException) -> str:
    """The driver's own words for a storage failure (``database or disk is full``)."""
    cause: BaseException | None = exc
    while cause is not None:
        orig = getattr(cause, "orig", None)
        if isinstance(orig, BaseException):
            return " ".join(str(orig).split())[:200]
        if isinstance(cause, sqlite3.Error):
            return " ".join(str(cause).split())[:200]
        cause = cause.__cause__ or cause.__context__
    return " ".join(str(exc).split())[:200]


#: What a failing storage raises: optuna wraps SQLAlchemy's errors, not all of them.
STORAGE_ERRORS = (
    optuna.exceptions.StorageInternalError,
    sqlalchemy.exc.SQLAlchemyError,
    sqlite3.Error,
)


@contextmanager
def storage_errors(where: str, kept: Callable[[], str]) -> Iterator[None]:
    """Turn a storage failure in the block into :class:`TuneStorageError`:
    ``where: the storage failed (reason); kept()`` (what is left of the study)."""
    try:
        yield
    except STORAGE_ERRORS as exc:
        raise TuneStorageError(f"{where}: the storage failed ({_reason(exc)}); {kept()}") from None


def open_storage(url: str, label: str | None = None) -> optuna.storages.RDBStorage:
    """An optuna RDB storage at ``url``; :class:`TuneStorageError` naming it (``label``, or
    ``--storage URL``) if it cannot be opened."""
    try:
        storage = optuna.storages.RDBStorage(url)
    except Exception as exc:  # any driver or connection error: the URL is what is wrong
        reason = _reason(exc) if isinstance(exc, STORAGE_ERRORS) else " ".join(str(exc).split())
        raise TuneStorageError(
            f"{label or f'--storage {url!r}'}: cannot open the storage "
            f"({type(exc).__name__}: {reason[:300]})"
        ) from None
    if storage.engine.name == "sqlite":
        _fast_sqlite(storage.engine)
    return storage


def _fast_sqlite(engine: sqlalchemy.engine.Engine) -> None:
    """Write-ahead log and no fsync per commit for the SQLite file of a study.

    With SQLite's default (an fsync each commit), a trial's writes cost tens of milliseconds on
    a busy disk. In WAL mode with ``synchronous=NORMAL`` a commit survives the process being
    killed (only a power cut can lose the last trials) and the file is never corrupted.
    """

    def pragmas(dbapi_connection: Any, _record: Any) -> None:
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    engine.dispose()  # pooled connections were opened without the pragmas
    sqlalchemy.event.listen(engine, "connect", pragmas)


def replica(stored: optuna.Study, sampler: optuna.samplers.BaseSampler) -> optuna.Study:
    """An in-memory study holding the finished trials of the ``stored`` study, in order.

    Trials still running or waiting in the storage are left out: the tuning loop marks running
    ones failed before (an interrupted process), and it never writes waiting ones.
    """
    memory = optuna.create_study(directions=stored.directions, sampler=sampler)
    memory.add_trials(
        [t for t in stored.get_trials(deepcopy=False) if t.state.is_finished()],
    )
    return memory


class WriteThrough:
    """Writes the trials of an in-memory study into the RDB copy of the study as they go.

    :meth:`started` stores a trial once its parameters are drawn (state ``RUNNING``, with its
    parameters and attributes, one transaction); :meth:`finished` stores what changed since
    (attributes, state, values).
    """

    def __init__(self, storage: optuna.storages.BaseStorage, study_name: str) -> None:
        self.storage = storage
        self.study_id = storage.get_study_id_from_name(study_name)
        #: Trials stored so far by this writer (0: the storage holds none of this run's).
        self.written = 0
        #: Running trials: number in memory -> (trial id in the storage, what it holds).
        self._running: dict[int, tuple[int, FrozenTrial]] = {}

    def started(self, trial: FrozenTrial) -> None:
        """Store a trial that has just drawn its parameters."""
        template = copy.deepcopy(trial)
        template.state = TrialState.RUNNING
        trial_id = self.storage.create_new_trial(self.study_id, template_trial=template)
        self._running[trial.number] = (trial_id, template)
        self.written += 1

    def finished(self, trial: FrozenTrial) -> None:
        """Store the end of a trial (whole, in one transaction, if :meth:`started` did not)."""
        if trial.number not in self._running:
            self.storage.create_new_trial(self.study_id, template_trial=trial)
            self.written += 1
            return
        trial_id, stored = self._running.pop(trial.number)
        for key, value in trial.user_attrs.items():
            if key not in stored.user_attrs or stored.user_attrs[key] != value:
                self.storage.set_trial_user_attr(trial_id, key, value)
        for key, value in trial.system_attrs.items():
            if key not in stored.system_attrs or stored.system_attrs[key] != value:
                self.storage.set_trial_system_attr(trial_id, key, value)
        self.storage.set_trial_state_values(trial_id, trial.state, trial.values)
