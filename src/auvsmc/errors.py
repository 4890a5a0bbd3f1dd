"""Every exception class of the package, and the base of its warnings.

Each error derives from :class:`AuvsmcError` (``except AuvsmcError`` catches whatever the
package raises on purpose) and from the builtin it has always been (a :class:`ConfigError` is
a ``ValueError``, an :class:`OutputExistsError` a ``FileExistsError``), so that
``except ValueError`` keeps catching it. A bad argument raises :class:`InputError` (a
``ValueError``) or :class:`InputTypeError` (a ``TypeError``).

The module is the lowest layer: it imports nothing of the package, and every module may import
it. The modules that raise an error also export its name (``auvsmc.files.scenario_file``
exports ``ConfigError``, ``auvsmc.io`` exports ``OutputExistsError``, ...).
"""

from __future__ import annotations

__all__ = [
    "AuvsmcError",
    "AuvsmcWarning",
    "BudgetError",
    "ConfigError",
    "DefinitionError",
    "DirectoryLockedError",
    "ForeignDirectoryError",
    "ImportNotAllowedError",
    "InputError",
    "InputTypeError",
    "ManifestError",
    "NonFiniteControlError",
    "OutputExistsError",
    "PartError",
    "PathError",
    "SamplingWarning",
    "SingularControlError",
    "StudyMismatchError",
    "TuneConfigError",
    "TuneMismatchError",
    "TuneStorageError",
    "UnreadableFileError",
    "UserError",
]


class AuvsmcError(Exception):
    """The base of every error the package raises on purpose; its message is one line,
    except a :class:`ConfigError`'s, which lists every problem of a file, one per line.

    A bad field of a pydantic model (``Scenario``, a controller) raises pydantic's own
    ``ValidationError`` (a ``ValueError``), not an :class:`AuvsmcError`.
    """


class AuvsmcWarning(UserWarning):
    """The base of the package's warnings."""


class SamplingWarning(AuvsmcWarning):
    """The controller sample time is too coarse for the law or the rudders: warned by
    ``simulate`` (see ``SlidingModeController.sampling_warnings``)."""


# -- arguments ---------------------------------------------------------------------------


class InputError(AuvsmcError, ValueError):
    """An argument of a function or class of the package with a bad value (out of range, the
    wrong length or shape, not finite, an unknown name)."""


class InputTypeError(AuvsmcError, TypeError):
    """An argument of a function or class of the package of the wrong type."""


# -- files (auvsmc.files, auvsmc.control.plugins) ----------------------------------------


class UnreadableFileError(AuvsmcError, ValueError):
    """A file that is not read: not a regular file, too large, not UTF-8 or TOML, too deep.

    Raised by ``auvsmc.files.reading`` for every file the package reads (scenario files,
    study records).
    """


class ConfigError(AuvsmcError, ValueError):
    """A scenario file that is not valid; ``errors`` lists every problem, one line each.

    Raised when a scenario file is loaded (``auvsmc.files.load``, ``loads``) and by the
    commands that read one.

    Parameters
    ----------
    errors : list of str
        The problems, one line each (``field.path: message``).
    source : str
        The file's name, the start of the message; empty for a file without one.
    """

    def __init__(self, errors: list[str], source: str = "") -> None:
        self.errors = errors
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(
            f"{where}{len(errors)} error{'s' if len(errors) != 1 else ''}:\n"
            + "\n".join(f"  {e}" for e in errors)
        )

    def __reduce__(self) -> tuple[type[ConfigError], tuple[list[str], str]]:
        # Rebuilt from its arguments: the default would call __init__ with the message alone
        # (a worker process that raises one, or a Dask task, sends it pickled).
        return type(self), (self.errors, self.source)


class PathError(AuvsmcError, ValueError):
    """A field path (``noise.y.snr_db``) that does not name a field of the scenario file:
    raised by ``auvsmc.files.fieldpaths`` for a sweep axis or a ``--set``."""


class ImportNotAllowedError(AuvsmcError, ValueError):
    """A scenario file names Python code to import (``law = "module:Class"``), and imports
    were not allowed (no ``--allow-import``, no ``allowing_imports(True)``)."""


# -- outputs (auvsmc.io) -----------------------------------------------------------------


class OutputExistsError(AuvsmcError, FileExistsError):
    """An output file exists and overwriting was not allowed (no ``force=True``, no
    ``--force``)."""


class ForeignDirectoryError(OutputExistsError):
    """An output directory that is not the command's: a study's results, another command's
    outputs, or a user's directory holding files named like the outputs."""


class DirectoryLockedError(AuvsmcError, RuntimeError):
    """Another process is writing into the directory: raised on entering
    ``auvsmc.io.exclusive_writer`` (or ``provisional_writer``) while another writer holds its
    lock."""


# -- the real-time controller (auvsmc.interfaces.realtime) ------------------------------


class SingularControlError(AuvsmcError, RuntimeError):
    """B_n of eq. (18) cannot be inverted at this measurement (|cos psi| too small): raised by
    a step of ``RealTimeController``."""


class NonFiniteControlError(AuvsmcError, ValueError):
    """The step's rudder command or next controller state is not finite.

    Raised by a step of ``RealTimeController`` when the measurement, the reference and the
    controller state are finite but beyond what the law can act on (e.g. a sensor reading of
    1e308 overflows the command to ``inf``, then ``nan``). The controller is left as it was
    before the step.
    """


# -- studies (auvsmc.studies) ------------------------------------------------------------


class DefinitionError(AuvsmcError, ValueError):
    """A stored study definition that cannot be read (missing or malformed field): raised
    when a results directory's ``_study.json`` is read back."""


class ManifestError(AuvsmcError, ValueError):
    """A manifest (``_study.json``) whose fields are missing, malformed or contradict each
    other: raised when a results directory is opened."""


class PartError(AuvsmcError, ValueError):
    """A part file that is not this study's, or two parts with the same runs: raised when a
    results directory's parts are checked."""


class StudyMismatchError(AuvsmcError, ValueError):
    """Results that are not the study asked for (another study, bad parts, no results):
    raised when a study resumes or writes into a directory, and when results are read."""


class BudgetError(AuvsmcError, ValueError):
    """A study that the memory or the disk cannot hold (the message gives the estimate):
    raised before the study starts."""


# -- tuning (auvsmc.tuning) --------------------------------------------------------------


class TuneConfigError(ConfigError):
    """A ``[tune]`` section (or option of ``tune()``) that is not valid; every error, one line
    each."""


class TuneMismatchError(AuvsmcError, ValueError):
    """``--resume`` (``tune(resume=True)``) of a study that was started from a different file
    or ``[tune]``, or of a storage that holds no tuning study."""


class TuneStorageError(AuvsmcError, RuntimeError):
    """The storage of a tuning study failed (full disk, corrupt file); one line, its reason."""


# -- the command line (auvsmc.cli) -------------------------------------------------------


class UserError(AuvsmcError):
    """An error in the command line's arguments: reported on one line, exit code 2."""
