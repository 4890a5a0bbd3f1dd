"""Monte Carlo studies and sweeps: many runs of a scenario file, on any executor, losing nothing.

The public entry points, gathered from the modules that own them:

- :class:`Study` (:mod:`auvsmc.studies.plan`): the runs of a study and what each one draws,
  with its typed :class:`~auvsmc.studies.definition.StudyDefinition`;
- :func:`run_study` (:mod:`auvsmc.studies.runner`): check, lock the results directory, run the
  missing chunks and store each as it finishes (:mod:`auvsmc.studies.storage`);
- :func:`dask_executor` (:mod:`auvsmc.studies.executors`): chunks on a Dask cluster.
"""

from auvsmc.sim.batch import CHUNK_SIZE
from auvsmc.studies.definition import StudyDefinition
from auvsmc.studies.executors import dask_executor
from auvsmc.studies.plan import PlannedRun, Study
from auvsmc.studies.runner import StudyOutcome, check_study_run, run_study

__all__ = [
    "CHUNK_SIZE",
    "PlannedRun",
    "Study",
    "StudyDefinition",
    "StudyOutcome",
    "check_study_run",
    "dask_executor",
    "run_study",
]
