"""The parts of a scenario (SPEC §1, §4): validated, immutable models of each test condition.

The reference terms, the initial state, the parameter variation, the disturbances, the ocean
current and the measurement noise (the rudders are in :mod:`auvsmc.model.actuators`). Each
can be switched off (``None``, or ``false`` in a file) or replaced;
:class:`auvsmc.model.scenario.Scenario` composes them.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from auvsmc.model.coefficients import (
    HYDRODYNAMIC_NAMES,
    MATRIX_NAMES,
)
from auvsmc.model.inputs import (
    DIST_SINE,
    DIST_STEP,
    ENTRY_ACCELERATION,
    ENTRY_OUTPUT,
    ENTRY_RUDDER,
    REF_CONSTANT,
    REF_SINUSOID,
    REF_SMOOTH_RAMP,
    REF_SMOOTH_STEP,
)
from auvsmc.model.plant import STATE_NAMES

__all__ = [
    "ChannelNoise",
    "ConstantTerm",
    "Disturbance",
    "InitialState",
    "Noise",
    "OceanCurrent",
    "Off",
    "ParameterVariation",
    "RandomDisturbance",
    "Reference",
    "SineDisturbance",
    "SinusoidTerm",
    "SmoothRampTerm",
    "SmoothStepTerm",
    "StepDisturbance",
]


#: Bound of every amplitude, offset, initial state and time (normalized units): far beyond any
#: physical value, small enough that the tables and the RK4 steps stay finite.
BIG = 1e9
#: Bound of every angular frequency (rad per normalized time).
MAX_FREQUENCY = 1e6
#: Bound of a relative amplitude or offset of a coefficient variation.
MAX_RELATIVE = 1e3
#: Range of a signal-to-noise ratio (dB): beyond it, 10^(SNR/10) under- or overflows.
MIN_SNR_DB, MAX_SNR_DB = -100.0, 300.0
#: Bounded float: a channel weight of a disturbance.
Weight = Annotated[float, Field(ge=-BIG, le=BIG)]


class StrictModel(BaseModel):
    # NaN and infinity are rejected except where a field says so (limits and end times).
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


def _not_nan(value: float) -> float:
    if math.isnan(value):
        raise ValueError("must be a number, not NaN")
    return value


def _false_is_off(value: Any) -> Any:
    # In a scenario file (TOML has no null), `false` switches a part off.
    return None if value is False else value


#: A float that may be infinite (no limit, never ends) but not NaN.
MaybeInfinite = Annotated[float, Field(allow_inf_nan=True), AfterValidator(_not_nan)]
#: A positive float that may be infinite.
PositiveOrInfinite = Annotated[float, Field(gt=0, allow_inf_nan=True), AfterValidator(_not_nan)]
#: Marks an optional part that ``false`` switches off.
Off = BeforeValidator(_false_is_off)


# --- reference -------------------------------------------------------------------------------


class SinusoidTerm(StrictModel):
    """``amplitude sin(omega t + phase) + offset``."""

    kind: Literal["sinusoid"] = Field("sinusoid", description="kind of term or disturbance")
    amplitude: float = Field(
        1.0, ge=-BIG, le=BIG, description="amplitude (normalized length for y, rad for psi)"
    )
    omega: float = Field(
        1.0,
        ge=-MAX_FREQUENCY,
        le=MAX_FREQUENCY,
        description="angular frequency (rad per normalized time)",
    )
    phase: float = Field(0.0, ge=-BIG, le=BIG, description="phase (rad)")
    offset: float = Field(0.0, ge=-BIG, le=BIG, description="constant offset (as the amplitude)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SINUSOID, self.amplitude, self.omega, self.phase, self.offset]


class ConstantTerm(StrictModel):
    """A constant value."""

    kind: Literal["constant"] = Field("constant", description="kind of term or disturbance")
    value: float = Field(
        0.0, ge=-BIG, le=BIG, description="constant value (normalized length for y, rad for psi)"
    )

    def row(self, channel: int) -> list[float]:
        return [channel, REF_CONSTANT, self.value, 0.0, 0.0, 0.0]


class SmoothStepTerm(StrictModel):
    """A step of ``height`` from ``start``, rising over ``rise`` with a quintic (C2 smooth)."""

    kind: Literal["smooth_step"] = Field("smooth_step", description="kind of term or disturbance")
    height: float = Field(
        1.0, ge=-BIG, le=BIG, description="step height (normalized length for y, rad for psi)"
    )
    start: float = Field(0.0, ge=-BIG, le=BIG, description="start of the rise (normalized time)")
    rise: float = Field(1.0, gt=0, le=BIG, description="rise time (normalized time, > 0)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SMOOTH_STEP, self.height, self.start, self.rise, 0.0]


class SmoothRampTerm(StrictModel):
    """A ramp of ``slope`` from ``start``, its slope rising over ``rise`` (C2 smooth)."""

    kind: Literal["smooth_ramp"] = Field("smooth_ramp", description="kind of term or disturbance")
    slope: float = Field(1.0, ge=-BIG, le=BIG, description="final slope (per normalized time)")
    start: float = Field(0.0, ge=-BIG, le=BIG, description="start of the rise (normalized time)")
    rise: float = Field(
        1.0, gt=0, le=BIG, description="time over which the slope rises (normalized time, > 0)"
    )

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SMOOTH_RAMP, self.slope, self.start, self.rise, 0.0]


ReferenceTerm = Annotated[
    SinusoidTerm | ConstantTerm | SmoothStepTerm | SmoothRampTerm, Field(discriminator="kind")
]


class Reference(StrictModel):
    """Desired outputs ``y_d(t)``, ``psi_d(t)``, each a sum of terms (derivatives analytic).

    Default: the paper's ``[y_d, psi_d] = [2 sin t, sin t]``.
    """

    y: tuple[ReferenceTerm, ...] = Field(
        (SinusoidTerm(amplitude=2.0),), description="terms of y_d (normalized length)"
    )
    psi: tuple[ReferenceTerm, ...] = Field(
        (SinusoidTerm(amplitude=1.0),), description="terms of psi_d (rad)"
    )

    def terms(self) -> NDArray[np.float64]:
        rows = [t.row(0) for t in self.y] + [t.row(1) for t in self.psi]
        return np.array(rows, dtype=np.float64).reshape(-1, 6)


# --- plant -----------------------------------------------------------------------------------


class InitialState(StrictModel):
    """Initial state; default the paper's ``v = r = 0, psi = -pi/6, x_n = 0, y = 0.8``."""

    v: float = Field(0.0, ge=-BIG, le=BIG, description="sway speed v (normalized)")
    r: float = Field(0.0, ge=-BIG, le=BIG, description="yaw rate r (rad per normalized time)")
    psi: float = Field(-math.pi / 6, ge=-BIG, le=BIG, description="heading psi (rad)")
    x_n: float = Field(
        0.0, ge=-BIG, le=BIG, description="position along the path x_n (normalized length)"
    )
    y: float = Field(0.8, ge=-BIG, le=BIG, description="cross-track position y (normalized length)")

    def as_array(self) -> NDArray[np.float64]:
        return np.array([getattr(self, n) for n in STATE_NAMES], dtype=np.float64)


class CoefficientVariation(StrictModel):
    """Variation of one coefficient: ``p (1 + offset + amplitude sin(omega t + phase))``."""

    amplitude: float = Field(
        0.5, ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative amplitude a/p (1)"
    )
    omega: float = Field(
        0.5, ge=0, le=MAX_FREQUENCY, description="angular frequency (rad per normalized time)"
    )
    phase: float = Field(0.0, ge=-BIG, le=BIG, description="phase (rad)")
    offset: float = Field(
        0.0, ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative constant offset (1)"
    )


class ParameterVariation(StrictModel):
    """Time variation of the true plant's coefficients (eq. (39)); the controller keeps nominal.

    Parameters
    ----------
    target : {"matrices", "table1"}
        Vary the eight a_ij, b_ij (paper) or the Table-1 quantities, re-deriving A and B through
        eqs. (1)-(2) at every stage (needs Table-1 coefficients in the scenario).
    amplitude, omega, phase, offset
        Default variation of every coefficient: ``a/p = 50 %``, ``omega = 0.5``.
    coefficients : tuple of str or None
        Names to vary (``a11`` ... ``b22``, or ``m``, ``Iz``, ``Yv`` ... for ``table1``);
        ``None``: all.
    per_coefficient : dict
        Name -> :class:`CoefficientVariation`, overriding the default for that coefficient.
    """

    target: Literal["matrices", "table1"] = Field(
        "matrices", description="what varies: the a_ij, b_ij or the Table-1 quantities"
    )
    amplitude: float = Field(
        0.5, ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative amplitude a/p (1)"
    )
    omega: float = Field(
        0.5, ge=0, le=MAX_FREQUENCY, description="angular frequency (rad per normalized time)"
    )
    phase: float = Field(0.0, ge=-BIG, le=BIG, description="phase (rad)")
    offset: float = Field(
        0.0, ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative constant offset (1)"
    )
    coefficients: tuple[str, ...] | None = Field(
        None, description="names of the coefficients to vary (not set: all)"
    )
    per_coefficient: dict[str, CoefficientVariation] = Field(
        default_factory=dict, description="name -> its own variation"
    )

    @property
    def names(self) -> tuple[str, ...]:
        return MATRIX_NAMES if self.target == "matrices" else HYDRODYNAMIC_NAMES

    @model_validator(mode="after")
    def _known_names(self) -> ParameterVariation:
        for field in ("coefficients", "per_coefficient"):
            for name in getattr(self, field) or ():
                if name not in self.names:
                    raise ValueError(
                        f"{field}: unknown coefficient {name!r} for target {self.target!r}; "
                        f"allowed: {', '.join(self.names)}"
                    )
        return self

    def tables(
        self,
    ) -> tuple[
        NDArray[np.int64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
    ]:
        """``(osc_index, amplitude, offset, osc_omega, osc_phase)`` for the kernel."""
        default = CoefficientVariation(
            amplitude=self.amplitude, omega=self.omega, phase=self.phase, offset=self.offset
        )
        chosen = set(self.names if self.coefficients is None else self.coefficients)
        oscillators: list[tuple[float, float]] = []
        index, amp, off = [], [], []
        for name in self.names:
            var = self.per_coefficient.get(name, default if name in chosen else None)
            if var is None:
                index.append(-1)
                amp.append(0.0)
                off.append(0.0)
                continue
            key = (var.omega, var.phase)
            if key not in oscillators:
                oscillators.append(key)
            index.append(oscillators.index(key))
            amp.append(var.amplitude)
            off.append(var.offset)
        w = np.array([o[0] for o in oscillators], dtype=np.float64)
        ph = np.array([o[1] for o in oscillators], dtype=np.float64)
        return np.array(index, dtype=np.int64), np.array(amp), np.array(off), w, ph


# --- disturbances ----------------------------------------------------------------------------

_ENTRIES = {"acceleration": ENTRY_ACCELERATION, "rudder": ENTRY_RUDDER, "output": ENTRY_OUTPUT}
Entry = Literal["acceleration", "rudder", "output"]


class _Windowed(StrictModel):
    """A disturbance active on ``start <= t < stop``."""

    @model_validator(mode="after")
    def _window(self) -> _Windowed:
        start, stop = getattr(self, "start"), getattr(self, "stop")  # noqa: B009
        if not start < stop:
            raise ValueError(f"stop: must be after start = {start:g}, got {stop:g}")
        return self


class StepDisturbance(_Windowed):
    """A step of ``amplitude`` on ``start <= t < stop``.

    ``entry``: ``acceleration`` (added to v', r'), ``rudder`` (added to delta_s, delta_b) or
    ``output`` (added to y'', psi''); ``channels`` weights the two channels of the entry
    (``(1, 1)``: both, matched, as in the paper; ``(1, 0)``: the first only).
    """

    kind: Literal["step"] = Field("step", description="kind of term or disturbance")
    amplitude: float = Field(
        0.5, ge=-BIG, le=BIG, description="step height (per entry: acceleration, rad or output)"
    )
    start: float = Field(5.0, ge=-BIG, le=BIG, description="start time (normalized time)")
    stop: MaybeInfinite = Field(10.0, description="end time (normalized time; inf: never)")
    entry: Entry = Field(
        "acceleration", description="where it enters: acceleration, rudder, output"
    )
    channels: tuple[Weight, Weight] = Field(
        (1.0, 1.0), description="weights of the two channels of the entry (1)"
    )

    def rows(self) -> list[list[float]]:
        return [
            [
                DIST_STEP,
                _ENTRIES[self.entry],
                self.amplitude,
                self.start,
                self.stop,
                0.0,
                0.0,
                *self.channels,
            ]
        ]


class SineDisturbance(_Windowed):
    """``amplitude sin(omega t + phase)`` on ``start <= t < stop``; entry, channels: as a step."""

    kind: Literal["sine"] = Field("sine", description="kind of term or disturbance")
    amplitude: float = Field(
        0.5, ge=-BIG, le=BIG, description="amplitude (per entry: acceleration, rad or output)"
    )
    omega: float = Field(
        1.0,
        ge=-MAX_FREQUENCY,
        le=MAX_FREQUENCY,
        description="angular frequency (rad per normalized time)",
    )
    phase: float = Field(0.0, ge=-BIG, le=BIG, description="phase (rad)")
    start: float = Field(0.0, ge=-BIG, le=BIG, description="start time (normalized time)")
    stop: MaybeInfinite = Field(math.inf, description="end time (normalized time; inf: never)")
    entry: Entry = Field(
        "acceleration", description="where it enters: acceleration, rudder, output"
    )
    channels: tuple[Weight, Weight] = Field(
        (1.0, 1.0), description="weights of the two channels of the entry (1)"
    )

    def rows(self) -> list[list[float]]:
        return [
            [
                DIST_SINE,
                _ENTRIES[self.entry],
                self.amplitude,
                self.start,
                self.stop,
                self.omega,
                self.phase,
                *self.channels,
            ]
        ]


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
        description="highest angular frequency (rad per normalized time, > 0)",
    )
    components: int = Field(32, ge=1, le=1024, description="number of sinusoids (1..1024)")
    seed: int = Field(
        0, ge=0, le=2**63 - 1, description="seed of the frequencies and phases (>= 0)"
    )
    start: float = Field(0.0, ge=-BIG, le=BIG, description="start time (normalized time)")
    stop: MaybeInfinite = Field(math.inf, description="end time (normalized time; inf: never)")
    entry: Entry = Field(
        "acceleration", description="where it enters: acceleration, rudder, output"
    )
    channels: tuple[Weight, Weight] = Field(
        (1.0, 1.0), description="weights of the two channels of the entry (1)"
    )

    def rows(self) -> list[list[float]]:
        rng = np.random.default_rng(self.seed)
        omegas = rng.uniform(0.0, self.bandwidth, self.components)
        phases = rng.uniform(0.0, 2.0 * math.pi, self.components)
        amp = self.std * math.sqrt(2.0 / self.components)
        return [
            [DIST_SINE, _ENTRIES[self.entry], amp, self.start, self.stop, w, ph, *self.channels]
            for w, ph in zip(omegas, phases, strict=True)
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

    x: float = Field(0.0, ge=-BIG, le=BIG, description="constant part along x_n (normalized speed)")
    y: float = Field(
        0.0, ge=-BIG, le=BIG, description="constant part across, along y (normalized speed)"
    )
    amplitude_x: float = Field(
        0.0, ge=-BIG, le=BIG, description="amplitude of the variation along x_n (normalized speed)"
    )
    amplitude_y: float = Field(
        0.0, ge=-BIG, le=BIG, description="amplitude of the variation along y (normalized speed)"
    )
    omega: float = Field(
        0.0,
        ge=0,
        le=MAX_FREQUENCY,
        description="angular frequency of the variation (rad per normalized time, >= 0)",
    )
    phase: float = Field(0.0, ge=-BIG, le=BIG, description="phase of the variation (rad)")

    def as_array(self) -> NDArray[np.float64]:
        return np.array(
            [self.x, self.y, self.amplitude_x, self.amplitude_y, self.omega, self.phase]
        )


# --- measurement -----------------------------------------------------------------------------


class ChannelNoise(StrictModel):
    """White Gaussian noise on one measured channel: an SNR or an explicit standard deviation.

    With ``snr_db`` the variance is the mean square of the channel's reference over the sample
    grid divided by ``10^(snr_db / 10)`` (only y and psi have a reference).
    """

    snr_db: float | None = Field(
        None, ge=MIN_SNR_DB, le=MAX_SNR_DB, description="signal-to-noise ratio (dB, -100..300)"
    )
    std: float | None = Field(
        None, ge=0, le=BIG, description="standard deviation (channel unit, >= 0)"
    )

    @model_validator(mode="after")
    def _one_of(self) -> ChannelNoise:
        if (self.snr_db is None) == (self.std is None):
            raise ValueError("give exactly one of snr_db and std")
        return self


class Noise(StrictModel):
    """Measurement noise per channel; default the paper's 40 dB on y and psi, v and r clean."""

    v: Annotated[ChannelNoise | None, Off] = Field(
        None, description="noise on the measured v (normalized speed); false: none"
    )
    r: Annotated[ChannelNoise | None, Off] = Field(
        None, description="noise on the measured r (rad per normalized time); false: none"
    )
    psi: Annotated[ChannelNoise | None, Off] = Field(
        ChannelNoise(snr_db=40.0), description="noise on the measured psi (rad); false: none"
    )
    x_n: Annotated[ChannelNoise | None, Off] = Field(
        None, description="noise on the measured x_n (normalized length); false: none"
    )
    y: Annotated[ChannelNoise | None, Off] = Field(
        ChannelNoise(snr_db=40.0),
        description="noise on the measured y (normalized length); false: none",
    )

    @model_validator(mode="after")
    def _snr_needs_reference(self) -> Noise:
        if self.x_n is not None:
            raise ValueError(
                "x_n: the controller does not measure x_n (eqs. (19)-(21) use v, r, "
                "psi and y), so noise on it would change nothing; remove it"
            )
        for name in ("v", "r"):
            channel = getattr(self, name)
            if channel is not None and channel.snr_db is not None:
                raise ValueError(
                    f"{name}.snr_db: an SNR needs a reference signal, which only y and psi "
                    f"have; give {name}.std instead"
                )
        return self
