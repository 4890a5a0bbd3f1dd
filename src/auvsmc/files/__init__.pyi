"""The public names of :mod:`auvsmc.files` (what its ``__init__`` imports on first use; the
type checkers' view of the package)."""

from .distributions import Choice as Choice
from .distributions import Distribution as Distribution
from .distributions import Normal as Normal
from .distributions import TruncatedNormal as TruncatedNormal
from .distributions import Uniform as Uniform
from .reading import UnreadableFileError as UnreadableFileError
from .scenario_file import ConfigError as ConfigError
from .scenario_file import ScenarioFile as ScenarioFile
from .scenario_file import load as load
from .scenario_file import loads as loads
from .scenario_file import paper_file as paper_file
from .scenario_file import read_document as read_document
from .scenario_file import validate as validate
from .sections import StudySettings as StudySettings
from .sections import SweepAxis as SweepAxis
from .sections import parse_set as parse_set
