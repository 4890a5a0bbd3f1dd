"""One error base: every exception class of the package derives from
:class:`auvsmc.errors.AuvsmcError` and lives in :mod:`auvsmc.errors`, and the command line
reports any of them on one line."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

import pytest

import auvsmc
import auvsmc.errors
from auvsmc.errors import AuvsmcError, ConfigError, InputError, InputTypeError
from in_process import cli


def _subclasses(cls: type) -> set[type]:
    found = set()
    for sub in cls.__subclasses__():
        found |= {sub, *_subclasses(sub)}
    return found


def _package_exceptions() -> set[type[BaseException]]:
    """Every exception (and warning) class created by a module of auvsmc, after importing
    every module: also a class no module binds to a name, such as one defined in a function."""
    for info in pkgutil.walk_packages(auvsmc.__path__, prefix="auvsmc."):
        importlib.import_module(info.name)
    return {c for c in _subclasses(BaseException) if c.__module__.startswith("auvsmc")}


def test_every_error_of_the_package_derives_from_auvsmc_error() -> None:
    errors = {c for c in _package_exceptions() if not issubclass(c, Warning)}
    assert len(errors) >= 21  # the 18 of the modules before auvsmc.errors, the 3 it added
    outside = sorted(c.__qualname__ for c in errors if not issubclass(c, AuvsmcError))
    assert outside == []


def test_only_auvsmc_errors_defines_exception_classes() -> None:
    modules = {c.__module__ for c in _package_exceptions()}
    assert modules == {"auvsmc.errors"}


def test_the_warnings_derive_from_auvsmc_warning() -> None:
    warnings = {c for c in _package_exceptions() if issubclass(c, Warning)}
    assert auvsmc.SamplingWarning in warnings
    assert all(issubclass(c, auvsmc.AuvsmcWarning) for c in warnings)
    assert issubclass(auvsmc.SamplingWarning, UserWarning)


def test_each_error_keeps_its_builtin_base_and_old_import_path() -> None:
    # Old import paths of the classes, and the builtin an ``except`` caught them by before.
    from auvsmc.cli.common import UserError
    from auvsmc.files.scenario_file import ConfigError as OldConfigError
    from auvsmc.interfaces.realtime import NonFiniteControlError, SingularControlError
    from auvsmc.io import DirectoryLockedError, ForeignDirectoryError, OutputExistsError
    from auvsmc.studies.storage import StudyMismatchError
    from auvsmc.tuning.storage import TuneStorageError

    assert OldConfigError is ConfigError
    assert issubclass(ConfigError, ValueError)
    assert issubclass(StudyMismatchError, ValueError)
    assert issubclass(NonFiniteControlError, ValueError)
    assert issubclass(ForeignDirectoryError, OutputExistsError)
    assert issubclass(OutputExistsError, FileExistsError)
    for runtime in (SingularControlError, DirectoryLockedError, TuneStorageError):
        assert issubclass(runtime, RuntimeError)
    assert issubclass(InputError, ValueError)
    assert issubclass(InputTypeError, TypeError)
    assert UserError.__mro__[1:] == (AuvsmcError, Exception, BaseException, object)


def test_every_error_says_when_it_is_raised() -> None:
    for name in auvsmc.errors.__all__:
        cls = getattr(auvsmc.errors, name)
        assert cls.__module__ == "auvsmc.errors"
        assert cls.__doc__ and len(cls.__doc__.split()) >= 5, name


def _error(cls: type[AuvsmcError]) -> AuvsmcError:
    if issubclass(cls, ConfigError):
        return cls(["controllers.asmc.k: must be > 0"], "plant.toml")
    return cls("the reason, on one line")


ERRORS = sorted(
    (getattr(auvsmc.errors, n) for n in auvsmc.errors.__all__),
    key=lambda c: c.__name__,
)


@pytest.mark.parametrize(
    "cls", [c for c in ERRORS if issubclass(c, AuvsmcError)], ids=lambda c: c.__name__
)
def test_cli_reports_any_auvsmc_error_without_a_traceback(
    cls: type[AuvsmcError], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    def fail(*args: object, **kwargs: object) -> None:
        raise _error(cls)

    # Raised from inside the command, where nothing but main() catches it.
    monkeypatch.setattr("auvsmc.sim.engine.simulate", fail)
    code, stdout, stderr = cli(
        "simulate", "--controller", "asmc", "--out", str(tmp_path / "run.csv")
    )
    assert code == 2
    assert stdout == ""
    assert "Traceback" not in stderr
    if issubclass(cls, ConfigError):  # an invalid file: its name, then one line per error
        assert stderr.splitlines() == [
            "auvsmc: error: plant.toml: 1 error:",
            "  controllers.asmc.k: must be > 0",
        ]
    else:
        assert stderr.splitlines() == ["auvsmc: error: the reason, on one line"]


@pytest.mark.parametrize("cls", [ConfigError, auvsmc.errors.TuneConfigError])
def test_a_config_error_survives_pickling(cls: type[ConfigError]) -> None:
    # Worker processes and Dask tasks send their errors pickled: the lines and the source come
    # back, and so does the message the command line prints.
    import pickle

    error = cls(["noise.y.snr_db: must be a number (got 'x')", "seed: must be >= 0"], "a.toml")
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is cls
    assert (back.errors, back.source, str(back)) == (error.errors, error.source, str(error))
