"""``tune()``: read the file and its ``[tune]`` section, check everything, open the storage and
the output directory (one writer), run the trials and write the outputs."""

from __future__ import annotations

import contextlib
import json
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import optuna
import pandas as pd

from auvsmc.files.scenario_file import ConfigError, ScenarioFile, validate
from auvsmc.io import OutputExistsError, exclusive_writer
from auvsmc.tuning.evaluate import Evaluator, executor_for
from auvsmc.tuning.outputs import OUTPUT_FILES, write_outputs
from auvsmc.tuning.runner import STUDY_NAME, TrialLoop, TuneMismatchError
from auvsmc.tuning.settings import TuneSettings, parse_tune
from auvsmc.tuning.storage import open_storage

__all__ = ["TuneConfigError", "load_settings", "tune"]


class TuneConfigError(ConfigError):
    """A ``[tune]`` section (or option) that is not valid; every error, one line each."""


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
        try:
            text = Path(source).read_text(encoding="utf-8")
            document = tomllib.loads(text)
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ConfigError([f"cannot read the file: {exc}"], name) from None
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


@contextlib.contextmanager
def _directory(out: Path | None, resume: bool, force: bool) -> Iterator[None]:
    if out is None:
        yield
        return
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"{out} exists and is not a directory")
    with exclusive_writer(out):
        if not (resume or force) and any((out / f).exists() for f in ("study.db", *OUTPUT_FILES)):
            raise OutputExistsError(
                f"{out} holds a tuning run; use --resume to continue it or --force to start again"
            )
        if force:
            for name in OUTPUT_FILES:
                (out / name).unlink(missing_ok=True)
        yield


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
        Output directory (trials.csv, best.toml, figures, report.md); ``None``: no files.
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
    """
    if resume and force:
        raise TuneConfigError(["--resume and --force: give one (continue, or start again)"])
    if workers < 1:
        raise TuneConfigError([f"--workers: must be >= 1, got {workers}"])
    overrides = {"controller": controller, "trials": trials, "samples": samples, **settings}
    spec, tune_settings, text, name = load_settings(source, overrides)
    out_dir = Path(out) if out is not None else None
    if storage is None and out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        storage = f"sqlite:///{(out_dir / 'study.db').resolve()}"
    with _directory(out_dir, resume, force):
        try:
            store = open_storage(storage) if storage else None
        except ValueError as exc:
            raise TuneConfigError([str(exc)], name) from None
        if store and force and STUDY_NAME in {s.study_name for s in store.get_all_studies()}:
            optuna.delete_study(study_name=STUDY_NAME, storage=store)
        with executor_for(workers) as executor:
            evaluator = Evaluator(spec, tune_settings, executor, workers)
            try:
                loop = TrialLoop.open(
                    store, _definition(spec, tune_settings), tune_settings, evaluator, resume
                )
            except TuneMismatchError as exc:
                raise TuneConfigError([str(exc)], name) from None
            except FileExistsError as exc:
                raise OutputExistsError(str(exc)) from None
            loop.progress = progress
            if on_ready:
                on_ready(tune_settings)
            loop.run()
            # The outputs are read back from the storage: what they show is what it holds.
            study = optuna.load_study(study_name=STUDY_NAME, storage=store) if store else loop.study
            if out_dir is None:
                from auvsmc.tuning.results import trials_frame

                return study, trials_frame(study, tune_settings)
            frame, _ = write_outputs(out_dir, study, tune_settings, evaluator, text, name)
    return study, frame
