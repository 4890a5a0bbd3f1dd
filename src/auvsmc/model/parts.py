"""The parts of a scenario (SPEC §1, §4): validated, immutable models of each test condition.

The reference terms, the initial state, the parameter variation and the measurement noise
(the disturbances and the ocean current are in :mod:`auvsmc.model.disturbances`, re-exported
here; the rudders are in :mod:`auvsmc.model.actuators`). Each can be switched off (``None``,
or ``false`` in a file) or replaced;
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
    MAX_RELATIVE,
    MAX_SNR_DB,
    MIN_SNR_DB,
    AngularFrequency,
    Finite,
    FromList,
    Off,
    Phase,
    StrictModel,
)
from auvsmc.model.coefficients import (
    HYDRODYNAMIC_NAMES,
    MATRIX_NAMES,
)
from auvsmc.model.disturbances import (
    Disturbance,
    OceanCurrent,
    RandomDisturbance,
    SineDisturbance,
    StepDisturbance,
)
from auvsmc.model.inputs import (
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


# --- reference -------------------------------------------------------------------------------


class SinusoidTerm(StrictModel):
    """``amplitude sin(omega t + phase) + offset``."""

    kind: Literal["sinusoid"] = Field("sinusoid", description="kind of term or disturbance")
    amplitude: Finite = Field(1.0, description="amplitude (normalized length for y, rad for psi)")
    omega: AngularFrequency = 1.0
    phase: Phase = 0.0
    offset: Finite = Field(0.0, description="constant offset (as the amplitude)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SINUSOID, self.amplitude, self.omega, self.phase, self.offset]


class ConstantTerm(StrictModel):
    """A constant value."""

    kind: Literal["constant"] = Field("constant", description="kind of term or disturbance")
    value: Finite = Field(0.0, description="constant value (normalized length for y, rad for psi)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_CONSTANT, self.value, 0.0, 0.0, 0.0]


class SmoothStepTerm(StrictModel):
    """A step of ``height`` from ``start``, rising over ``rise`` with a quintic (C2 smooth)."""

    kind: Literal["smooth_step"] = Field("smooth_step", description="kind of term or disturbance")
    height: Finite = Field(1.0, description="step height (normalized length for y, rad for psi)")
    start: Finite = Field(0.0, description="start of the rise (time: normalized or s)")
    rise: float = Field(1.0, gt=0, le=BIG, description="rise time (time: normalized or s, > 0)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SMOOTH_STEP, self.height, self.start, self.rise, 0.0]


class SmoothRampTerm(StrictModel):
    """A ramp of ``slope`` from ``start``, its slope rising over ``rise`` (C2 smooth)."""

    kind: Literal["smooth_ramp"] = Field("smooth_ramp", description="kind of term or disturbance")
    slope: Finite = Field(1.0, description="final slope (per time unit)")
    start: Finite = Field(0.0, description="start of the rise (time: normalized or s)")
    rise: float = Field(
        1.0,
        gt=0,
        le=BIG,
        description="time over which the slope rises (time: normalized or s, > 0)",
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

    y: Annotated[tuple[ReferenceTerm, ...], FromList] = Field(
        (SinusoidTerm(amplitude=2.0),), description="terms of y_d (normalized length)"
    )
    psi: Annotated[tuple[ReferenceTerm, ...], FromList] = Field(
        (SinusoidTerm(amplitude=1.0),), description="terms of psi_d (rad)"
    )

    def terms(self) -> NDArray[np.float64]:
        rows = [t.row(0) for t in self.y] + [t.row(1) for t in self.psi]
        return np.array(rows, dtype=np.float64).reshape(-1, 6)


# --- plant -----------------------------------------------------------------------------------


class InitialState(StrictModel):
    """Initial state; default the paper's ``v = r = 0, psi = -pi/6, x_n = 0, y = 0.8``."""

    v: Finite = Field(0.0, description="sway speed v (normalized)")
    r: Finite = Field(0.0, description="yaw rate r (rad per time unit)")
    psi: Finite = Field(-math.pi / 6, description="heading psi (rad)")
    x_n: Finite = Field(0.0, description="position along the path x_n (normalized length)")
    y: Finite = Field(0.8, description="cross-track position y (normalized length)")

    def as_array(self) -> NDArray[np.float64]:
        return np.array([getattr(self, n) for n in STATE_NAMES], dtype=np.float64)


#: Fields of a coefficient variation (eq. (39)): relative to the coefficient, frequency >= 0.
RelativeAmplitude = Annotated[
    float, Field(ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative amplitude a/p (1)")
]
RelativeOffset = Annotated[
    float, Field(ge=-MAX_RELATIVE, le=MAX_RELATIVE, description="relative constant offset (1)")
]
VariationFrequency = Annotated[
    float, Field(ge=0, le=MAX_FREQUENCY, description="angular frequency (rad per time unit)")
]


class CoefficientVariation(StrictModel):
    """Variation of one coefficient: ``p (1 + offset + amplitude sin(omega t + phase))``."""

    amplitude: RelativeAmplitude = 0.5
    omega: VariationFrequency = 0.5
    phase: Phase = 0.0
    offset: RelativeOffset = 0.0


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
    amplitude: RelativeAmplitude = 0.5
    omega: VariationFrequency = 0.5
    phase: Phase = 0.0
    offset: RelativeOffset = 0.0
    coefficients: Annotated[tuple[str, ...], FromList] | None = Field(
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
                    raise InputError(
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
            raise InputError("give exactly one of snr_db and std")
        return self


class Noise(StrictModel):
    """Measurement noise per channel; default the paper's 40 dB on y and psi, v and r clean."""

    v: Annotated[ChannelNoise | None, Off] = Field(
        None, description="noise on the measured v (normalized speed); false: none"
    )
    r: Annotated[ChannelNoise | None, Off] = Field(
        None, description="noise on the measured r (rad per time unit); false: none"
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
            raise InputError(
                "x_n: the controller does not measure x_n (eqs. (19)-(21) use v, r, "
                "psi and y), so noise on it would change nothing; remove it"
            )
        for name in ("v", "r"):
            channel = getattr(self, name)
            if channel is not None and channel.snr_db is not None:
                raise InputError(
                    f"{name}.snr_db: an SNR needs a reference signal, which only y and psi "
                    f"have; give {name}.std instead"
                )
        return self
