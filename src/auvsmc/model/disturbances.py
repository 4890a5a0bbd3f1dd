"""The disturbances and the ocean current of a scenario (SPEC §4): validated, immutable models.

Step, sine and band-limited random disturbances, each entering at the acceleration, the
rudders or the output, and the ocean current that enters through the kinematics (6)-(7).
Each packs itself into the rows of the kernel's tables (:mod:`auvsmc.model.inputs`);
:class:`auvsmc.model.scenario.Scenario` composes them.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from auvsmc.errors import InputError
from auvsmc.model.bounds import (
    BIG,
    MAX_FREQUENCY,
    AngularFrequency,
    Finite,
    FromList,
    MaybeInfinite,
    Phase,
    StrictModel,
    Weight,
)
from auvsmc.model.inputs import DIST_SINE, DIST_STEP, ENTRY_ACCELERATION, ENTRY_OUTPUT, ENTRY_RUDDER

__all__ = [
    "Disturbance",
    "OceanCurrent",
    "RandomDisturbance",
    "SineDisturbance",
    "StepDisturbance",
]


_ENTRIES = {"acceleration": ENTRY_ACCELERATION, "rudder": ENTRY_RUDDER, "output": ENTRY_OUTPUT}
Entry = Literal["acceleration", "rudder", "output"]
EntryField = Annotated[Entry, Field(description="where it enters: acceleration, rudder, output")]
#: The weights of the two channels of an entry: ``(1, 1)`` both, matched; ``(1, 0)`` the first.
Channels = Annotated[
    tuple[Weight, Weight],
    FromList,
    Field(description="weights of the two channels of the entry (1)"),
]
Start = Annotated[Finite, Field(description="start time (time: normalized or s)")]
Stop = Annotated[MaybeInfinite, Field(description="end time (time: normalized or s; inf: never)")]


class _Windowed(StrictModel):
    """A disturbance active on ``start <= t < stop``."""

    @model_validator(mode="after")
    def _window(self) -> _Windowed:
        start, stop = getattr(self, "start"), getattr(self, "stop")  # noqa: B009
        if not start < stop:
            raise InputError(f"stop: must be after start = {start:g}, got {stop:g}")
        return self


class StepDisturbance(_Windowed):
    """A step of ``amplitude`` on ``start <= t < stop``.

    ``entry``: ``acceleration`` (added to v', r'), ``rudder`` (added to delta_s, delta_b) or
    ``output`` (added to y'', psi''); ``channels`` weights the two channels of the entry
    (``(1, 1)``: both, matched, as in the paper; ``(1, 0)``: the first only).
    """

    kind: Literal["step"] = Field("step", description="kind of term or disturbance")
    amplitude: Finite = Field(
        0.5, description="step height (per entry: acceleration, rad or output)"
    )
    start: Start = 5.0
    stop: Stop = 10.0
    entry: EntryField = "acceleration"
    channels: Channels = (1.0, 1.0)

    def rows(self) -> list[list[float]]:
        return [_row(self, DIST_STEP, self.amplitude, 0.0, 0.0)]


class SineDisturbance(_Windowed):
    """``amplitude sin(omega t + phase)`` on ``start <= t < stop``; entry, channels: as a step."""

    kind: Literal["sine"] = Field("sine", description="kind of term or disturbance")
    amplitude: Finite = Field(0.5, description="amplitude (per entry: acceleration, rad or output)")
    omega: AngularFrequency = 1.0
    phase: Phase = 0.0
    start: Start = 0.0
    stop: Stop = math.inf
    entry: EntryField = "acceleration"
    channels: Channels = (1.0, 1.0)

    def rows(self) -> list[list[float]]:
        return [_row(self, DIST_SINE, self.amplitude, self.omega, self.phase)]


class RandomDisturbance(_Windowed):
    """Band-limited random disturbance: a random-phase multisine, seeded.

    ``std sqrt(2 / n) sum_j sin(omega_j t + phi_j)`` with ``omega_j`` uniform on
    ``(0, bandwidth]`` and ``phi_j`` uniform on ``[0, 2 pi)``, drawn from ``seed``: a smooth,
    approximately Gaussian signal of standard deviation ``std`` with no content above
    ``bandwidth``, active on ``start <= t < stop``. Entry and channels as for a step.
    """

    kind: Literal["random"] = Field("random", description="kind of term or disturbance")
    std: float = Field(0.5, ge=0, le=BIG, description="standard deviation (per entry, >= 0)")
    bandwidth: float = Field(
        5.0,
        gt=0,
        le=MAX_FREQUENCY,
        description="highest angular frequency (rad per time unit, > 0)",
    )
    components: int = Field(32, ge=1, le=1024, description="number of sinusoids (1..1024)")
    seed: int = Field(
        0, ge=0, le=2**63 - 1, description="seed of the frequencies and phases (>= 0)"
    )
    start: Start = 0.0
    stop: Stop = math.inf
    entry: EntryField = "acceleration"
    channels: Channels = (1.0, 1.0)

    def rows(self) -> list[list[float]]:
        rng = np.random.default_rng(self.seed)
        omegas = rng.uniform(0.0, self.bandwidth, self.components)
        phases = rng.uniform(0.0, 2.0 * math.pi, self.components)
        amp = self.std * math.sqrt(2.0 / self.components)
        return [
            _row(self, DIST_SINE, amp, float(w), float(ph))
            for w, ph in zip(omegas, phases, strict=True)
        ]


def _row(
    disturbance: StepDisturbance | SineDisturbance | RandomDisturbance,
    kind: float,
    amplitude: float,
    omega: float,
    phase: float,
) -> list[float]:
    # One row of the disturbance table (layout in auvsmc.model.inputs).
    return [
        kind,
        _ENTRIES[disturbance.entry],
        amplitude,
        disturbance.start,
        disturbance.stop,
        omega,
        phase,
        *disturbance.channels,
    ]


Disturbance = Annotated[
    StepDisturbance | SineDisturbance | RandomDisturbance, Field(discriminator="kind")
]


class OceanCurrent(StrictModel):
    """An ocean current in the earth frame (normalized velocity), constant or slowly varying:
    ``[x, y] + [amplitude_x, amplitude_y] sin(omega t + phase)``.

    v and r are the sway and yaw velocities relative to the water, so the current enters
    through the kinematics (6)-(7) (the vehicle moves with the water), the dynamics (3)-(4) do
    not see it, and the controller's ``y' = u sin psi + v cos psi`` misses it.
    """

    x: Finite = Field(0.0, description="constant part along x_n (normalized speed)")
    y: Finite = Field(0.0, description="constant part across, along y (normalized speed)")
    amplitude_x: Finite = Field(
        0.0, description="amplitude of the variation along x_n (normalized speed)"
    )
    amplitude_y: Finite = Field(
        0.0, description="amplitude of the variation along y (normalized speed)"
    )
    omega: float = Field(
        0.0,
        ge=0,
        le=MAX_FREQUENCY,
        description="angular frequency of the variation (rad per time unit, >= 0)",
    )
    phase: Finite = Field(0.0, description="phase of the variation (rad)")

    def as_array(self) -> NDArray[np.float64]:
        return np.array(
            [self.x, self.y, self.amplitude_x, self.amplitude_y, self.omega, self.phase]
        )
