"""Running a controller on a scenario: :func:`simulate` (SPEC §4-§5), for every vehicle family.

:func:`simulate` checks its arguments, warns about the sampling and hands the run to the
engine of the scenario's family (:func:`auvsmc.sim.families.family_of`); the paper's family
(:mod:`auvsmc.sim.paper_family`) is imported here, so that it is always registered.
"""

from __future__ import annotations

import warnings
from typing import Any, Literal

# Imported for its registration: the paper's family is always known to family_of.
import auvsmc.sim.paper_family  # noqa: F401
from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import InputError, InputTypeError, SamplingWarning
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import Family, RunRequest, SeedLike, family_of, seed_sequence
from auvsmc.sim.paper_engine import (
    PackedRun,
    kernel_limits,
    measurement_noise,
    pack_run,
)
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.workspace import Workspace

__all__ = [
    "PackedRun",
    "Workspace",
    "check_run",
    "kernel_limits",
    "measurement_noise",
    "pack_run",
    "simulate",
]

Engine = Literal["auto", "compiled", "python"]


def simulate(
    scenario: Scenario | Any,
    controller: SlidingModeController,
    seed: SeedLike = None,
    *,
    engine: Engine = "auto",
    workspace: Workspace | None = None,
) -> SimulationResult:
    """Run ``controller`` on ``scenario`` and return every signal of SPEC §5.

    Parameters
    ----------
    scenario : Scenario or another family's scenario
        Test condition (see :func:`auvsmc.paper_scenario`); its class names its vehicle
        family (:mod:`auvsmc.sim.families`), whose engine runs it.
    controller : SlidingModeController
        A controller (see :func:`auvsmc.controller`).
    seed : int or numpy.random.SeedSequence, optional
        Seed of the measurement noise; the same seed gives the same run. ``None`` draws fresh
        entropy, recorded in ``result.seed``.
    engine : {"auto", "compiled", "python"}
        ``compiled``: the numba loop (built-in laws only); ``python``: the same loop run by the
        interpreter (any law, slower); ``auto``: compiled when possible.
    workspace : Workspace, optional
        Reuse these output arrays (the result's signals then live only until the next run
        with the same workspace); default: fresh arrays.

    Raises
    ------
    TypeError
        If ``scenario`` is no registered family's scenario or ``controller`` no controller.

    Warns
    -----
    SamplingWarning
        If ``scenario.ts`` is too coarse for the law (e.g. BLC with ``k Ts / Phi >= 1``).

    Returns
    -------
    SimulationResult
        Status ``ok``, or ``singular``/``diverged`` with the time, state and reason; the
        samples computed before a failure are kept.

    Examples
    --------
    >>> from auvsmc import controller, paper_scenario, simulate
    >>> res = simulate(paper_scenario(), controller("asmc"), seed=1)
    >>> res.status, len(res), round(float(res.t[-1]), 3)
    ('ok', 20001, 20.0)
    """
    family = family_of(scenario)
    use_python = check_run(family, scenario, controller, engine)
    request = RunRequest(scenario, controller, seed_sequence(seed), workspace, use_python)
    return family.run(request)


def check_run(
    family: Family, scenario: Any, controller: SlidingModeController, engine: Engine
) -> bool:
    """Validate the arguments of :func:`simulate`, warn about the sampling; True: interpreted."""
    if not isinstance(controller, SlidingModeController):
        raise InputTypeError(
            f"controller: expected a SlidingModeController, got {type(controller).__name__}"
        )
    if engine not in ("auto", "compiled", "python"):
        raise InputError(f"engine: must be 'auto', 'compiled' or 'python', got {engine!r}")
    own_law = controller.has_own_law
    if engine == "compiled" and own_law:
        raise InputError(
            f"engine: 'compiled' needs a built-in law; {type(controller).__name__} writes its "
            "own reach/rate in plain Python, use engine='python' or 'auto'"
        )
    # A scenario whose controller does not steer (a torpedo's baseline autopilot or
    # manoeuvre, ``runs_law``) has no warnings of the controller's sampling.
    law_warnings = controller.sampling_warnings(scenario.ts) if _runs_law(scenario) else []
    for reason in law_warnings:
        warnings.warn(reason, SamplingWarning, stacklevel=3)
    for reason in family.sampling_warnings(scenario):
        warnings.warn(reason, SamplingWarning, stacklevel=3)
    return engine == "python" or own_law


def _runs_law(scenario: object) -> bool:
    """False for a scenario whose controller does not steer (its ``runs_law``)."""
    return bool(getattr(scenario, "runs_law", True))
