"""Robust tuning of a controller's gains under Monte Carlo with optuna (``auvsmc tune``).

Owns the ``[tune]`` section (:mod:`~auvsmc.tuning.settings`), the scoring of gains on common
Monte Carlo samples (:mod:`~auvsmc.tuning.evaluate`), the resumable ask-and-tell loop
(:mod:`~auvsmc.tuning.runner`), the study in memory written through to its optuna RDB storage
(:mod:`~auvsmc.tuning.storage`), the best trial, Pareto front and knee
(:mod:`~auvsmc.tuning.results`), the output files and figures (:mod:`~auvsmc.tuning.outputs`,
:mod:`~auvsmc.tuning.figures`) and the comparison of several laws' fronts
(:mod:`~auvsmc.tuning.compare`). Above ``studies`` (it runs their chunks), below ``cli``.
"""

from auvsmc.tuning.api import TuneConfigError, load_settings, tune
from auvsmc.tuning.storage import TuneStorageError

__all__ = ["TuneConfigError", "TuneStorageError", "load_settings", "tune"]
