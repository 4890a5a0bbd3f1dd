"""The vehicle families the simulation knows: each family's spec, scenario type and engine.

A family (SPEC §10) is registered once, with :func:`register_family`: its
:class:`~auvsmc.model.spec.ModelSpec` (names, units, checks), the scenario class it runs and
the function that runs one simulation of it (packing the scenario into its kernel's inputs,
running the kernel and assembling the :class:`~auvsmc.sim.result.SimulationResult`).
:func:`auvsmc.simulate`, batches, studies and the Gymnasium environment find the family of a
scenario here (:func:`family_of`), so adding a family touches only its own modules and that
one registration. The paper's model registers itself in :mod:`auvsmc.sim.paper_engine`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from pydantic import BaseModel

from auvsmc.errors import InputError, InputTypeError
from auvsmc.model.spec import ModelSpec, register_spec, spec_of

if TYPE_CHECKING:
    from collections.abc import Sequence

    from auvsmc.control.controllers import SlidingModeController
    from auvsmc.sim.lanes import LaneRun, MetricRow
    from auvsmc.sim.metrics import MetricSettings
    from auvsmc.sim.result import SimulationResult
    from auvsmc.sim.workspace import Workspace

__all__ = [
    "Episode",
    "Family",
    "LaneEngine",
    "RunRequest",
    "SeedLike",
    "families",
    "family_named",
    "family_of",
    "register_family",
    "seed_sequence",
    "spec_for",
]

SeedLike = int | np.random.SeedSequence | None


def seed_sequence(seed: SeedLike) -> np.random.SeedSequence:
    """The ``SeedSequence`` of a seed (``None``: fresh entropy).

    Raises
    ------
    ValueError
        If ``seed`` is neither a non-negative integer, a SeedSequence nor None.
    """
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is not None and (not isinstance(seed, int | np.integer) or seed < 0):
        raise InputError(f"seed: must be a non-negative integer or a SeedSequence, got {seed!r}")
    return np.random.SeedSequence(seed)


class RunRequest(NamedTuple):
    """One run, as :func:`auvsmc.simulate` hands it to a family's engine."""

    #: The family's scenario (an instance of :attr:`Family.scenario_type`).
    scenario: Any
    controller: SlidingModeController
    #: The seed sequence of the measurement noise.
    sequence: np.random.SeedSequence
    #: Output arrays to reuse, or None for fresh ones.
    workspace: Workspace | None
    #: Run the kernel in the interpreter (a plug-in law or ``engine="python"``).
    use_python: bool


class Episode(ABC):
    """The plant of one scenario stepped one controller sample at a time (the Gymnasium
    environment's view of a family): what a family provides for :meth:`Family.episode`.

    Attributes
    ----------
    state : ndarray
        The plant state (the family's ``spec.states`` order) at the current sample.
    k : int
        Index of the current sample.
    rudders : ndarray
        The applied input positions after the last step (the family's ``spec.inputs``).
    """

    state: np.ndarray
    k: int
    rudders: np.ndarray

    @abstractmethod
    def step(self, command: np.ndarray) -> None:
        """Apply ``command`` (one value per input) through the actuators for one sample."""

    @abstractmethod
    def observe(self, lam: tuple[float, ...]) -> np.ndarray:
        """The family's ``spec.observation`` from the measurement at the current sample, with
        the surface slopes ``lam`` (one per surface)."""

    @abstractmethod
    def reference(self) -> tuple[float, ...]:
        """The desired outputs and their derivatives at the current sample."""

    @property
    @abstractmethod
    def done(self) -> bool:
        """True after the last sample of the scenario."""


@dataclass(frozen=True, eq=False)
class LaneEngine:
    """A family's lane engine (:mod:`auvsmc.sim.lanes`): its metric-only runs in batches.

    Attributes
    ----------
    ready : callable
        ``ready(scenario, controller) -> bool``: a lane can hold this run (what it cannot
        hold runs on :attr:`Family.run`).
    batch_key : callable
        ``batch_key(scenario) -> tuple``: runs with equal keys may share a batch (the same
        sample grid and duration, so the same metric windows).
    run : callable
        ``run(runs: Sequence[LaneRun], settings: MetricSettings | None) -> list[MetricRow]``:
        one batch, each run's row as :func:`auvsmc.sim.metrics.summary` of its result gives
        it, with its message and failure time.
    """

    ready: Callable[[Any, SlidingModeController], bool]
    batch_key: Callable[[Any], tuple[Any, ...]]
    run: Callable[[Sequence[LaneRun], MetricSettings | None], list[MetricRow]]


@dataclass(frozen=True, eq=False)
class Family:
    """A registered vehicle family.

    Attributes
    ----------
    spec : ModelSpec
        Names, units and checks.
    scenario_type : type
        The family's scenario class (a pydantic model): what a scenario file of the family
        validates into, and what :func:`family_of` recognizes.
    run : callable
        ``run(request: RunRequest) -> SimulationResult``: one simulation.
    sampling_warnings : callable
        ``sampling_warnings(scenario) -> list of str``: what the scenario's sampling makes
        doubtful (e.g. a rudder servo faster than the integrator), warned before a run.
    episode : callable or None
        ``episode(scenario, sequence) -> Episode`` for the Gymnasium environment; None if the
        family does not provide one.
    lanes : LaneEngine or None
        The family's lane engine; None: its runs go one by one (:attr:`run`).
    """

    spec: ModelSpec
    scenario_type: type[BaseModel]
    run: Callable[[RunRequest], SimulationResult]
    sampling_warnings: Callable[[Any], list[str]] = lambda scenario: []
    episode: Callable[[Any, np.random.SeedSequence], Episode] | None = None
    lanes: LaneEngine | None = None


_FAMILIES: dict[str, Family] = {}


def _builtin() -> dict[str, Family]:
    # The registered families, the paper's and the torpedo's always among them: their modules
    # register them on import, and they import this one, so they are imported on first use.
    if "paper" not in _FAMILIES:
        import auvsmc.sim.paper_family
    if "torpedo" not in _FAMILIES:
        import auvsmc.sim.torpedo_family  # noqa: F401
    return _FAMILIES


def register_family(family: Family) -> Family:
    """Register a vehicle family (its spec too); the one registration a new family needs.

    Raises
    ------
    ValueError
        If another family already has that name or that scenario type.
    """
    name = family.spec.family
    known = _FAMILIES.get(name)
    if known is not None and known is not family:
        raise InputError(f"family: {name!r} is already registered")
    for other in _FAMILIES.values():
        if other.spec.family != name and other.scenario_type is family.scenario_type:
            raise InputError(
                f"family: {family.scenario_type.__name__} already belongs to {other.spec.family!r}"
            )
    register_spec(family.spec)
    _FAMILIES[name] = family
    return family


def family_named(name: str) -> Family:
    """The registered family ``name``; a ValueError for another name lists the known ones."""
    registered = _builtin()
    if name not in registered:
        spec_of(name)  # an unknown name: the error names the known families
        raise InputError(f"family: {name!r} has a spec but no engine (register_family)")
    return registered[name]


def family_of(scenario: object) -> Family:
    """The family whose scenario type ``scenario`` is.

    Raises
    ------
    TypeError
        If ``scenario`` is no registered family's scenario.
    """
    for family in _builtin().values():
        if isinstance(scenario, family.scenario_type):
            return family
    kinds = ", ".join(f.scenario_type.__name__ for f in _FAMILIES.values())
    raise InputTypeError(f"scenario: expected a {kinds}, got {type(scenario).__name__}")


def families() -> tuple[Family, ...]:
    """Every registered family, the paper's first."""
    return tuple(_builtin().values())


def spec_for(scenario: object) -> ModelSpec:
    """The spec of a scenario's family in the scenario's units (its ``vehicle.units``, SPEC
    §10b; a family without a ``vehicle`` part is in its spec's own units)."""
    from auvsmc.model.units import Vehicle, spec_view

    spec = family_of(scenario).spec
    vehicle = getattr(scenario, "vehicle", None)
    return spec_view(spec, vehicle) if isinstance(vehicle, Vehicle) else spec
