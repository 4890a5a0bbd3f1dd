"""The public names of :mod:`auvsmc.studies` (what its ``__init__`` imports on first use; the
type checkers' view of the package)."""

from .compare import Comparison as Comparison
from .definition import StudyDefinition as StudyDefinition
from .drivers import failure_drivers as failure_drivers
from .executors import dask_executor as dask_executor
from .plan import PlannedRun as PlannedRun
from .plan import Study as Study
from .report import write_report as write_report
from .runner import StudyOutcome as StudyOutcome
from .runner import check_study_run as check_study_run
from .runner import run_study as run_study
from .statistics import failures as failures
from .statistics import rank_probabilities as rank_probabilities
from .statistics import wilson_interval as wilson_interval
from .storage import StudyMismatchError as StudyMismatchError
from .storage import count_stored as count_stored
from .storage import read_results as read_results
from .sweep_plot import sweep_curves as sweep_curves
from .sweep_plot import sweep_figure as sweep_figure
from .trajectories import read_trajectories as read_trajectories
