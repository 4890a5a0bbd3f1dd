"""``tune()``: read the file and its ``[tune]`` section, check everything, open the storage and
the output directory (one writer), run the trials and write the outputs."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import optuna
import pandas as pd

from auvsmc.errors import TuneConfigError
from auvsmc.files.reading import UnreadableFileError, parse, read_text
from auvsmc.files.scenario_file import ConfigError, ScenarioFile, validate
from auvsmc.io import (
    STUDY_MANIFEST,
    OutputExistsError,
    Provisional,
    check_output_dir,
    mark_output_dir,
    output_owner,
    provisional_writer,
)
from auvsmc.tuning.evaluate import Evaluator, executor_for
from auvsmc.tuning.outputs import OUTPUT_FILES, write_outputs
from auvsmc.tuning.runner import STUDY_NAME, TrialLoop, TuneMismatchError
from auvsmc.tuning.settings import TuneSettings, parse_tune
from auvsmc.tuning.storage import open_storage, sqlite_url, storage_errors

__all__ = ["COMMAND", "TuneConfigError", "load_settings", "tune"]

#: The command named by the marker of a tuning directory.
COMMAND = "tune"
_DB = "study.db"
# The SQLite file of the study and the files SQLite keeps beside it.
_DB_FILES = (_DB, f"{_DB}-wal", f"{_DB}-shm", f"{_DB}-journal")


def load_settings(
    source: str | Path | ScenarioFile, overrides: dict[str, Any] | None = None
) -> tuple[ScenarioFile, TuneSettings, str | None, str]:
    """The validated file, its ``[tune]`` settings (with ``overrides``), its text and name.

    Raises
    ------
    ConfigError
        For an invalid file or ``[tune]`` section, with every error.
    """
    if isinstance(source, ScenarioFile):
        spec, section, text, name = source, {}, None, "a ScenarioFile"
    else:
        name = str(source)
        try:  # within the bounds of every file read (a regular file, 10 MB, 32 levels)
            text = read_text(source)
            document = parse(text)
        except UnreadableFileError as exc:
            raise ConfigError([str(exc)], name) from None
        spec = validate(document, name)
        section = document.get("tune", {})
    settings, errors = parse_tune(section, spec, overrides)
    if errors or settings is None:
        raise TuneConfigError(errors, name)
    return spec, settings, text, name


def _definition(spec: ScenarioFile, settings: TuneSettings) -> dict[str, Any]:
    """What decides the trials, as JSON data; field paths of the file name its parts."""
    return json.loads(
        json.dumps(
            {
                **spec.document(),
                "uncertainty": {p: d.model_dump() for p, d in spec.uncertainty.items()},
                "metrics": spec.metrics.model_dump(),
                "tune": settings.definition(),
            },
            default=str,
        )
    )


def _check_out(out: Path, resume: bool, force: bool, db: Path | None) -> None:
    """Refuse an ``--out`` that is not a tuning run's, or a ``--resume`` without a study,
    before anything is created."""
    legacy = output_owner(out) is None and (out / _DB).is_file()
    if resume and legacy:
        # A run of an auvsmc from before output markers: resumable (never replaced).
        if (out / STUDY_MANIFEST).exists():
            check_output_dir(out, COMMAND)  # raises: a study's results
    elif (
        not (resume or force)
        and output_owner(out) == COMMAND
        and any((out / f).exists() for f in (_DB, *OUTPUT_FILES))
    ):
        raise OutputExistsError(
            f"{out} holds a tuning run; use --resume to continue it or --force to start again"
        )
    else:
        check_output_dir(out, COMMAND, () if resume else (_DB, *OUTPUT_FILES), force)
    if resume and db is not None and not db.is_file():
        raise TuneConfigError(
            [f"--resume: {out} holds no tuning study to continue; start it without --resume"]
        )


@contextlib.contextmanager
def _directory(out: Path | None, resume: bool, force: bool) -> Iterator[Provisional | None]:
    """The output directory, marked as a tuning run's and locked; what the block adds is
    removed if it fails before :meth:`Provisional.keep` (never a resumed study's files)."""
    if out is None:
        yield None
        return
    with provisional_writer(out) as undo:
        if resume:
            undo.protect(*_DB_FILES)
        _check_out(out, resume, force, None)  # again, under the lock
        mark_output_dir(out, COMMAND)
        if force:
            for name in (*_DB_FILES, *OUTPUT_FILES):
                undo.discard(name)
        yield undo


@dataclass
class _Attempt:
    """What one call of :func:`tune` did to the storage: for its error and its clean-up."""

    where: str
    resume: bool
    #: A ``--storage`` URL (not ``OUT/study.db``): its study, not a file, is what was made.
    custom: bool
    progress: Callable[[int, int, float, int], None] | None = None
    on_ready: Callable[[TuneSettings], None] | None = None
    store: optuna.storages.RDBStorage | None = None
    created: bool = False
    loop: TrialLoop | None = None

    @property
    def written(self) -> int:
        """Trials this call stored."""
        return self.loop.stored.written if self.loop and self.loop.stored else 0

    def kept(self) -> str:
        if self.resume or self.written:
            return (
                "the trials stored before are kept; once the storage works again (free space, "
                "or a good copy of the file), run the same command with --resume"
            )
        return "nothing was kept; run the command again once the storage works (free space)"

    def abandon(self, undo: Provisional | None) -> None:
        """After a failure: keep the study if it holds trials, else remove what was made."""
        if self.written:
            if undo is not None:
                undo.keep()
            return
        if self.store is not None:
            if self.created and self.custom:
                with contextlib.suppress(Exception):
                    optuna.delete_study(study_name=STUDY_NAME, storage=self.store)
            with contextlib.suppress(Exception):
                self.store.engine.dispose()  # SQLite then removes its -wal and -shm files


def _start_db(db: Path, resume: bool) -> str:
    """The URL of ``OUT/study.db``, created first (empty) so that its mode follows the umask
    as the other outputs' do (SQLite would create it 0644; its -wal and -shm copy its mode)."""
    if not resume and not db.exists():
        db.touch()
    return sqlite_url(db.resolve())


def tune(
    source: str | Path | ScenarioFile,
    controller: str | None = None,
    *,
    trials: int | None = None,
    samples: int | None = None,
    storage: str | None = None,
    out: str | Path | None = None,
    workers: int = 1,
    resume: bool = False,
    force: bool = False,
    progress: Callable[[int, int, float, int], None] | None = None,
    on_ready: Callable[[TuneSettings], None] | None = None,
    **settings: Any,
) -> tuple[optuna.Study, pd.DataFrame]:
    """Tune a controller's gains under Monte Carlo with optuna (the ``[tune]`` section).

    Parameters
    ----------
    source : path or ScenarioFile
        The scenario file; a :class:`ScenarioFile` has no ``[tune]`` section, so give its keys
        as keyword arguments (``space=``, ``objective=`` ...).
    controller, trials, samples : optional
        Override ``[tune]`` keys; so do the other keyword ``settings`` (``holdout``, ``seed``,
        ``statistic``, ``objective``, ``objectives``, ``space``, ``sampler`` ...).
    storage : str, optional
        An optuna RDB URL; default ``sqlite:///OUT/study.db``, or in memory without ``out``.
    out : path, optional
        Output directory (trials.csv, best.toml, figures, report.md); ``None``: no files. It
        must be new, empty or a tuning run's (its ``_auvsmc_output.json`` says so).
    workers : int
        Processes that run the samples of a trial (the trials themselves are sequential).
    resume, force : bool
        Continue the stored study (refused if the file changed) / replace it.
    progress : callable, optional
        ``progress(done, total, best, runs)`` after each trial.
    on_ready : callable, optional
        Called with the settings once every check passed, before the first trial.

    Returns
    -------
    (optuna.Study, pandas.DataFrame)
        The study and the table of trials (as ``trials.csv``).

    Raises
    ------
    TuneStorageError
        The storage failed (a full disk, a corrupt file); the trials stored before are kept.
        A call that fails before storing a trial leaves nothing behind in ``out``.
    """
    if resume and force:
        raise TuneConfigError(["--resume and --force: give one (continue, or start again)"])
    if workers < 1:
        raise TuneConfigError([f"--workers: must be >= 1, got {workers}"])
    overrides = {"controller": controller, "trials": trials, "samples": samples, **settings}
    spec, tune_settings, text, name = load_settings(source, overrides)
    out_dir = Path(out) if out is not None else None
    db = out_dir / _DB if storage is None and out_dir is not None else None
    if out_dir is not None:
        _check_out(out_dir, resume, force, db)
    with _directory(out_dir, resume, force) as undo:
        where = str(db) if db is not None else f"--storage {storage!r}"
        attempt = _Attempt(where, resume, db is None, progress, on_ready)
        try:
            url = _start_db(db, resume) if db is not None else storage
            with storage_errors(attempt.where, attempt.kept), executor_for(workers) as executor:
                evaluator = Evaluator(spec, tune_settings, executor, workers)
                study = _run(attempt, url, evaluator, spec, tune_settings, name, force)
                if out_dir is None:
                    from auvsmc.tuning.results import trials_frame

                    return study, trials_frame(study, tune_settings)
                frame, _ = write_outputs(out_dir, study, tune_settings, evaluator, text, name)
        except BaseException:
            attempt.abandon(undo)
            raise
    return study, frame


def _run(
    attempt: _Attempt,
    url: str | None,
    evaluator: Evaluator,
    spec: ScenarioFile,
    settings: TuneSettings,
    name: str,
    force: bool,
) -> optuna.Study:
    """Open the storage and the study (``attempt`` records what was made), run the trials and
    return the study as its storage holds it."""
    store = open_storage(url, attempt.where) if url else None
    attempt.store = store
    existed = store is not None and STUDY_NAME in {s.study_name for s in store.get_all_studies()}
    if store is not None and force and existed:
        optuna.delete_study(study_name=STUDY_NAME, storage=store)
        existed = False
    try:
        loop = TrialLoop.open(
            store, _definition(spec, settings), settings, evaluator, attempt.resume
        )
    except TuneMismatchError as exc:
        raise TuneConfigError([str(exc)], name) from None
    except FileExistsError as exc:
        raise OutputExistsError(str(exc)) from None
    attempt.created, attempt.loop = not existed, loop
    loop.progress = attempt.progress
    if attempt.on_ready:
        attempt.on_ready(settings)
    loop.run()
    # The outputs are read back from the storage: what they show is what it holds.
    return optuna.load_study(study_name=STUDY_NAME, storage=store) if store else loop.study
