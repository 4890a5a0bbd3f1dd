"""Studies: Monte Carlo and sweeps over a scenario file, their storage and reports.

Owns the study plan (grid points x samples x controllers, seeded from one SeedSequence), the
chunked runner on any executor, the Parquet/Zarr storage that loses nothing, and reports.

May import: :mod:`auvsmc.files`, :mod:`auvsmc.sim`, :mod:`auvsmc.control`,
:mod:`auvsmc.model` and the top-level helpers; not the paper, interfaces or CLI.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.sim.batch import CHUNK_SIZE
    from auvsmc.studies.compare import Comparison
    from auvsmc.studies.definition import StudyDefinition
    from auvsmc.studies.executors import dask_executor
    from auvsmc.studies.plan import PlannedRun, Study
    from auvsmc.studies.report import write_report
    from auvsmc.studies.runner import StudyOutcome, check_study_run, run_study
    from auvsmc.studies.storage import StudyMismatchError, count_stored, read_results
    from auvsmc.studies.sweep_plot import sweep_curves, sweep_figure
    from auvsmc.studies.trajectories import read_trajectories

__all__ = [
    "CHUNK_SIZE",
    "Comparison",
    "PlannedRun",
    "Study",
    "StudyDefinition",
    "StudyMismatchError",
    "StudyOutcome",
    "check_study_run",
    "count_stored",
    "dask_executor",
    "read_results",
    "read_trajectories",
    "run_study",
    "sweep_curves",
    "sweep_figure",
    "write_report",
]

_EXPORTS = {
    "PlannedRun": "auvsmc.studies.plan",
    "Study": "auvsmc.studies.plan",
    "StudyDefinition": "auvsmc.studies.definition",
    "StudyOutcome": "auvsmc.studies.runner",
    "check_study_run": "auvsmc.studies.runner",
    "run_study": "auvsmc.studies.runner",
    "dask_executor": "auvsmc.studies.executors",
    "StudyMismatchError": "auvsmc.studies.storage",
    "count_stored": "auvsmc.studies.storage",
    "read_results": "auvsmc.studies.storage",
    "read_trajectories": "auvsmc.studies.trajectories",
    "write_report": "auvsmc.studies.report",
    "Comparison": "auvsmc.studies.compare",
    "sweep_curves": "auvsmc.studies.sweep_plot",
    "sweep_figure": "auvsmc.studies.sweep_plot",
    "CHUNK_SIZE": "auvsmc.sim.batch",
}

# The decision-grade report's statistics (``auvsmc report``).
if TYPE_CHECKING:
    from auvsmc.studies.drivers import failure_drivers
    from auvsmc.studies.statistics import failures, rank_probabilities, wilson_interval
__all__ += [
    "failure_drivers",
    "failures",
    "rank_probabilities",
    "wilson_interval",
]
_EXPORTS.update(
    {
        "failures": "auvsmc.studies.statistics",
        "rank_probabilities": "auvsmc.studies.statistics",
        "wilson_interval": "auvsmc.studies.statistics",
        "failure_drivers": "auvsmc.studies.drivers",
    }
)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
