"""Scenario files: the TOML format, its study sections, error messages and field paths.

Owns loading and validating a scenario file into the models (every error at once, with the
field path and a "did you mean"), the ``[study]``, ``[uncertainty]`` and ``[sweep]`` sections
with their distributions, and dotted paths into a file's document.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control`, :mod:`auvsmc.sim` and the top-level
helpers.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.files.distributions import Choice, Distribution, Normal, TruncatedNormal, Uniform
    from auvsmc.files.reading import UnreadableFileError
    from auvsmc.files.scenario_file import (
        ConfigError,
        ScenarioFile,
        load,
        loads,
        paper_file,
        read_document,
        validate,
    )
    from auvsmc.files.sections import StudySettings, SweepAxis, parse_set

__all__ = [
    "Choice",
    "ConfigError",
    "Distribution",
    "Normal",
    "ScenarioFile",
    "StudySettings",
    "SweepAxis",
    "TruncatedNormal",
    "Uniform",
    "UnreadableFileError",
    "load",
    "loads",
    "paper_file",
    "parse_set",
    "read_document",
    "validate",
]

_EXPORTS = {
    "ConfigError": "auvsmc.files.scenario_file",
    "ScenarioFile": "auvsmc.files.scenario_file",
    "load": "auvsmc.files.scenario_file",
    "loads": "auvsmc.files.scenario_file",
    "paper_file": "auvsmc.files.scenario_file",
    "read_document": "auvsmc.files.scenario_file",
    "validate": "auvsmc.files.scenario_file",
    "StudySettings": "auvsmc.files.sections",
    "SweepAxis": "auvsmc.files.sections",
    "parse_set": "auvsmc.files.sections",
    "Choice": "auvsmc.files.distributions",
    "Distribution": "auvsmc.files.distributions",
    "Normal": "auvsmc.files.distributions",
    "TruncatedNormal": "auvsmc.files.distributions",
    "Uniform": "auvsmc.files.distributions",
    "UnreadableFileError": "auvsmc.files.reading",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
