"""Scenario: everything about a run except the controller (SPEC §1, §4).

A :class:`Scenario` is an immutable, validated model; each test condition of the paper is a
composable part that can be switched off (``None``) or replaced: the reference, the initial
state, the parameter variation, the disturbances, the ocean current, the measurement noise and
the rudder limits. :func:`paper_scenario` builds the paper's scenario. Models turn themselves
into the packed arrays of the compiled loop (:meth:`Scenario.packed`), the only place that knows
those layouts besides the kernels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cached_property
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from auvsmc.model.coefficients import (
    HYDRODYNAMIC_NAMES,
    MATRIX_NAMES,
    CoefficientSource,
    HydrodynamicCoefficients,
    PlantCoefficients,
    plant_coefficients,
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
    reference_mean_square,
    time_tables,
)
from auvsmc.model.plant import STATE_NAMES, VARY_HYDRODYNAMIC, VARY_MATRICES

__all__ = [
    "ChannelNoise",
    "ConstantTerm",
    "InitialState",
    "Noise",
    "OceanCurrent",
    "PackedScenario",
    "ParameterVariation",
    "RandomDisturbance",
    "Reference",
    "RudderLimits",
    "Scenario",
    "SineDisturbance",
    "SinusoidTerm",
    "SmoothRampTerm",
    "SmoothStepTerm",
    "StepDisturbance",
    "paper_scenario",
]


class _Model(BaseModel):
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


class SinusoidTerm(_Model):
    """``amplitude sin(omega t + phase) + offset``."""

    kind: Literal["sinusoid"] = "sinusoid"
    amplitude: float = 1.0
    omega: float = Field(1.0, description="angular frequency (rad per normalized time)")
    phase: float = Field(0.0, description="phase (rad)")
    offset: float = 0.0

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SINUSOID, self.amplitude, self.omega, self.phase, self.offset]


class ConstantTerm(_Model):
    """A constant value."""

    kind: Literal["constant"] = "constant"
    value: float = 0.0

    def row(self, channel: int) -> list[float]:
        return [channel, REF_CONSTANT, self.value, 0.0, 0.0, 0.0]


class SmoothStepTerm(_Model):
    """A step of ``height`` from ``start``, rising over ``rise`` with a quintic (C2 smooth)."""

    kind: Literal["smooth_step"] = "smooth_step"
    height: float = 1.0
    start: float = 0.0
    rise: float = Field(1.0, gt=0, description="rise time (> 0)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SMOOTH_STEP, self.height, self.start, self.rise, 0.0]


class SmoothRampTerm(_Model):
    """A ramp of ``slope`` from ``start``, its slope rising over ``rise`` (C2 smooth)."""

    kind: Literal["smooth_ramp"] = "smooth_ramp"
    slope: float = 1.0
    start: float = 0.0
    rise: float = Field(1.0, gt=0, description="time over which the slope rises (> 0)")

    def row(self, channel: int) -> list[float]:
        return [channel, REF_SMOOTH_RAMP, self.slope, self.start, self.rise, 0.0]


ReferenceTerm = Annotated[
    SinusoidTerm | ConstantTerm | SmoothStepTerm | SmoothRampTerm, Field(discriminator="kind")
]


class Reference(_Model):
    """Desired outputs ``y_d(t)``, ``psi_d(t)``, each a sum of terms (derivatives analytic).

    Default: the paper's ``[y_d, psi_d] = [2 sin t, sin t]``.
    """

    y: tuple[ReferenceTerm, ...] = (SinusoidTerm(amplitude=2.0),)
    psi: tuple[ReferenceTerm, ...] = (SinusoidTerm(amplitude=1.0),)

    def terms(self) -> NDArray[np.float64]:
        rows = [t.row(0) for t in self.y] + [t.row(1) for t in self.psi]
        return np.array(rows, dtype=np.float64).reshape(-1, 6)


# --- plant -----------------------------------------------------------------------------------


class InitialState(_Model):
    """Initial state; default the paper's ``v = r = 0, psi = -pi/6, x_n = 0, y = 0.8``."""

    v: float = 0.0
    r: float = 0.0
    psi: float = Field(-math.pi / 6, description="heading (rad)")
    x_n: float = 0.0
    y: float = 0.8

    def as_array(self) -> NDArray[np.float64]:
        return np.array([getattr(self, n) for n in STATE_NAMES], dtype=np.float64)


class CoefficientVariation(_Model):
    """Variation of one coefficient: ``p (1 + offset + amplitude sin(omega t + phase))``."""

    amplitude: float = Field(0.5, description="relative amplitude a/p")
    omega: float = Field(0.5, ge=0, description="angular frequency (rad per normalized time)")
    phase: float = 0.0
    offset: float = Field(0.0, description="relative constant offset")


class ParameterVariation(_Model):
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

    target: Literal["matrices", "table1"] = "matrices"
    amplitude: float = Field(0.5, description="relative amplitude a/p")
    omega: float = Field(0.5, ge=0, description="angular frequency (rad per normalized time)")
    phase: float = 0.0
    offset: float = Field(0.0, description="relative constant offset")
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


class _Windowed(_Model):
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

    kind: Literal["step"] = "step"
    amplitude: float = 0.5
    start: float = 5.0
    stop: MaybeInfinite = 10.0
    entry: Entry = "acceleration"
    channels: tuple[float, float] = (1.0, 1.0)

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

    kind: Literal["sine"] = "sine"
    amplitude: float = 0.5
    omega: float = Field(1.0, description="angular frequency (rad per normalized time)")
    phase: float = 0.0
    start: float = 0.0
    stop: MaybeInfinite = math.inf
    entry: Entry = "acceleration"
    channels: tuple[float, float] = (1.0, 1.0)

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

    kind: Literal["random"] = "random"
    std: float = Field(0.5, ge=0, description="standard deviation (>= 0)")
    bandwidth: float = Field(5.0, gt=0, description="highest angular frequency (> 0)")
    components: int = Field(32, ge=1, le=1024, description="number of sinusoids (1..1024)")
    seed: int = Field(0, ge=0, description="seed of the frequencies and phases (>= 0)")
    start: float = 0.0
    stop: MaybeInfinite = math.inf
    entry: Entry = "acceleration"
    channels: tuple[float, float] = (1.0, 1.0)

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


class OceanCurrent(_Model):
    """An ocean current in the earth frame (normalized velocity), constant or slowly varying:
    ``[x, y] + [amplitude_x, amplitude_y] sin(omega t + phase)``.

    v and r are the sway and yaw velocities relative to the water, so the current enters
    through the kinematics (6)-(7) (the vehicle moves with the water), the dynamics (3)-(4) do
    not see it, and the controller's ``y' = u sin psi + v cos psi`` misses it.
    """

    x: float = Field(0.0, description="constant part, along x_n")
    y: float = Field(0.0, description="constant part, across (along y)")
    amplitude_x: float = 0.0
    amplitude_y: float = 0.0
    omega: float = Field(0.0, ge=0, description="angular frequency of the variation (>= 0)")
    phase: float = 0.0

    def as_array(self) -> NDArray[np.float64]:
        return np.array(
            [self.x, self.y, self.amplitude_x, self.amplitude_y, self.omega, self.phase]
        )


# --- measurement -----------------------------------------------------------------------------


class ChannelNoise(_Model):
    """White Gaussian noise on one measured channel: an SNR or an explicit standard deviation.

    With ``snr_db`` the variance is the mean square of the channel's reference over the sample
    grid divided by ``10^(snr_db / 10)`` (only y and psi have a reference).
    """

    snr_db: float | None = Field(None, description="signal-to-noise ratio (dB)")
    std: float | None = Field(None, ge=0, description="standard deviation (>= 0)")

    @model_validator(mode="after")
    def _one_of(self) -> ChannelNoise:
        if (self.snr_db is None) == (self.std is None):
            raise ValueError("give exactly one of snr_db and std")
        return self


class Noise(_Model):
    """Measurement noise per channel; default the paper's 40 dB on y and psi, v and r clean."""

    v: Annotated[ChannelNoise | None, Off] = None
    r: Annotated[ChannelNoise | None, Off] = None
    psi: Annotated[ChannelNoise | None, Off] = ChannelNoise(snr_db=40.0)
    x_n: Annotated[ChannelNoise | None, Off] = None
    y: Annotated[ChannelNoise | None, Off] = ChannelNoise(snr_db=40.0)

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


class RudderLimits(_Model):
    """Rudder magnitude and rate limits (rad, rad per normalized time); ``inf``: none."""

    max_angle: tuple[PositiveOrInfinite, PositiveOrInfinite] = (math.inf, math.inf)
    max_rate: tuple[PositiveOrInfinite, PositiveOrInfinite] = (math.inf, math.inf)


# --- scenario --------------------------------------------------------------------------------


#: Most RK4 steps in one run: the time tables hold 2 rows of 18 floats per step (290 MB here).
MAX_PLANT_STEPS = 1_000_000


class PackedScenario:
    """A scenario as the arrays of the compiled loop (built once per scenario, read-only)."""

    def __init__(self, sc: Scenario) -> None:
        coeffs = sc.plant_coefficients
        self.coef_nominal = coeffs.as_array()
        self.u = float(sc.surge_speed)
        self.ts = float(sc.ts)
        self.n_sub = int(sc.n_sub)
        self.n_samples = sc.n_steps + 1
        if sc.variation is not None and sc.variation.target == "table1":
            self.var_mode = VARY_HYDRODYNAMIC
            hydro = sc.coefficients
            self.var_base = (
                hydro if isinstance(hydro, HydrodynamicCoefficients) else HydrodynamicCoefficients()
            ).as_array()
            self.var_tables = sc.variation.tables()
        else:
            self.var_mode = VARY_MATRICES
            self.var_base = self.coef_nominal
            self.var_tables = (
                sc.variation.tables()
                if sc.variation
                else (
                    np.full(8, -1, dtype=np.int64),
                    np.zeros(8),
                    np.zeros(8),
                    np.zeros(0),
                    np.zeros(0),
                )
            )
        self.ref_terms = sc.reference.terms()
        rows = [row for d in sc.disturbances for row in d.rows()]
        self.dist_terms = np.array(rows, dtype=np.float64).reshape(-1, 9)
        osc_index, amplitude, offset, osc_omega, osc_phase = self.var_tables
        #: Coefficients and disturbance, and the reference, at every RK4 node (time_tables).
        self.current = (sc.current or OceanCurrent()).as_array()
        self.table, self.ref_table = time_tables(
            sc.n_steps,
            self.ts,
            self.n_sub,
            self.u,
            self.var_mode,
            self.var_base,
            osc_index,
            amplitude,
            offset,
            osc_omega,
            osc_phase,
            self.dist_terms,
            self.ref_terms,
            self.current,
        )
        #: The reference at every controller instant t_k, shape (N+1, 6).
        self.ref_grid = self.ref_table[:: 2 * self.n_sub]
        self.x0 = sc.initial_state.as_array()
        self.delta_max = np.array(sc.rudders.max_angle, dtype=np.float64)
        self.rate_max = np.array(sc.rudders.max_rate, dtype=np.float64)
        self.noise_std = np.zeros(5)
        noise = sc.noise
        for i, name in enumerate(STATE_NAMES):
            channel = getattr(noise, name) if noise is not None else None
            if channel is None:
                continue
            if channel.std is not None:
                self.noise_std[i] = channel.std
            else:
                mean_square = sc.reference_power[name]
                self.noise_std[i] = math.sqrt(mean_square / 10.0 ** (channel.snr_db / 10.0))
        self.singular_tol = float(sc.singular_tol)
        self.divergence_bound = float(sc.divergence_bound)
        for array in vars(self).values():
            if isinstance(array, np.ndarray):
                array.setflags(write=False)


class Scenario(_Model):
    """A complete test condition (SPEC §4); defaults are the paper's scenario.

    Parameters
    ----------
    coefficients : {"printed", "table1"} or PlantCoefficients or HydrodynamicCoefficients
        Plant coefficients (SPEC §1): a named source or an explicit set. The controller uses
        the same nominal values.
    surge_speed : float
        Constant surge speed u (> 0), 3.
    reference, initial_state
        Desired outputs; initial state.
    variation : ParameterVariation or None
        Time variation of the true plant (paper: 50 % at omega = 0.5 on every a_ij, b_ij).
    disturbances : tuple
        Disturbance terms (paper: a 0.5 step on v' and r' for 5 <= t < 10).
    current : OceanCurrent or None
        Ocean current (paper: none).
    noise : Noise or None
        Measurement noise (paper: 40 dB on y and psi).
    rudders : RudderLimits
        Rudder saturation and rate limit (paper: none).
    duration, ts, n_sub
        Duration T (20), controller sample time Ts (1e-3, zero-order hold), RK4 steps per
        sample (1). ``duration`` must be an integer multiple of ``ts``.
    singular_tol : float
        The run stops as ``singular`` when ``|cos psi_m|`` is below this (1e-3).
    divergence_bound : float
        The run stops as ``diverged`` when a state magnitude exceeds this (1e6) or is not finite.
    """

    coefficients: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients = "printed"
    surge_speed: float = Field(3.0, gt=0, description="surge speed u (> 0)")
    reference: Reference = Reference()
    initial_state: InitialState = InitialState()
    variation: Annotated[ParameterVariation | None, Off] = ParameterVariation()
    disturbances: tuple[Disturbance, ...] = (StepDisturbance(),)
    current: Annotated[OceanCurrent | None, Off] = None
    noise: Annotated[Noise | None, Off] = Noise()
    rudders: RudderLimits = RudderLimits()
    duration: float = Field(20.0, gt=0, description="duration T (> 0)")
    ts: float = Field(1e-3, gt=0, description="controller sample time Ts (> 0)")
    n_sub: int = Field(1, ge=1, le=1000, description="RK4 steps per sample (1..1000)")
    singular_tol: float = Field(1e-3, gt=0, lt=1, description="|cos psi| tolerance (0..1)")
    divergence_bound: float = Field(1e6, gt=0, description="state magnitude bound (> 0)")

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        steps = self.duration / self.ts
        if round(steps) < 1:
            raise ValueError(
                f"duration: must be at least one sample time ts = {self.ts}, got {self.duration}"
            )
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
            raise ValueError(
                f"duration: must be an integer multiple of ts = {self.ts}, got {self.duration}"
            )
        if round(steps) * self.n_sub > MAX_PLANT_STEPS:
            raise ValueError(
                f"duration / ts * n_sub: at most {MAX_PLANT_STEPS:.0e} RK4 steps, got "
                f"{steps * self.n_sub:.3g}"
            )
        if (
            self.variation is not None
            and self.variation.target == "table1"
            and not isinstance(self.coefficients, HydrodynamicCoefficients)
            and self.coefficients != "table1"
        ):
            raise ValueError(
                "variation.target: 'table1' varies the Table-1 quantities, so coefficients "
                "must be 'table1' or a HydrodynamicCoefficients set"
            )
        snr_channels = [
            name
            for name in ("y", "psi")
            if self.noise is not None
            and getattr(self.noise, name) is not None
            and getattr(self.noise, name).snr_db is not None
        ]
        if snr_channels:
            power = self.reference_power
            for name in snr_channels:
                if power[name] == 0.0:
                    raise ValueError(
                        f"noise.{name}.snr_db: the reference {name}_d is 0 over the run, so an "
                        f"SNR defines no noise; give noise.{name}.std instead"
                    )
        if self.plant_coefficients.b_determinant == 0.0:
            raise ValueError("coefficients: b11 b22 - b12 b21 = 0, the rudders cannot steer")
        return self

    @cached_property
    def reference_power(self) -> dict[str, float]:
        """Mean square of ``y_d`` and ``psi_d`` over the sample grid (the power of an SNR).

        Computed once per scenario object: validation checks it and packing reuses it.
        """
        ms_y, ms_psi = reference_mean_square(self.reference.terms(), self.ts, self.n_steps + 1)
        return {"y": ms_y, "psi": ms_psi}

    @property
    def n_steps(self) -> int:
        """Number of controller samples after t = 0 (``duration / ts``)."""
        return round(self.duration / self.ts)

    @property
    def plant_coefficients(self) -> PlantCoefficients:
        """The nominal matrices A, B of eqs. (3)-(4)."""
        c = self.coefficients
        if isinstance(c, PlantCoefficients):
            return c
        if isinstance(c, HydrodynamicCoefficients):
            return c.to_plant()
        return plant_coefficients(c)

    @cached_property
    def packed(self) -> PackedScenario:
        """The arrays of the compiled loop (computed once per scenario object)."""
        return PackedScenario(self)

    # The caches are not part of the scenario: a copy (which may change fields) recomputes
    # them, and a pickle (e.g. sent to a worker process) does not carry megabytes of tables.
    _CACHES = ("packed", "reference_power")

    def model_copy(
        self, *, update: Mapping[str, Any] | None = None, deep: bool = False
    ) -> Scenario:
        copy = super().model_copy(update=update, deep=deep)
        for name in self._CACHES:
            copy.__dict__.pop(name, None)
        return copy

    def __getstate__(self) -> dict[Any, Any]:
        state = super().__getstate__()
        state["__dict__"] = {k: v for k, v in state["__dict__"].items() if k not in self._CACHES}
        return state

    def settings(self) -> dict[str, Any]:
        """Every field, as plain data (JSON-compatible)."""
        return self.model_dump(mode="json")


def paper_scenario(
    noise: bool = True,
    disturbance: bool = True,
    variation: bool = True,
    coefficients: CoefficientSource = "printed",
    duration: float = 20.0,
    ts: float = 1e-3,
    n_sub: int = 1,
    **fields: Any,
) -> Scenario:
    """The paper's scenario (SPEC §4), with each test condition switchable.

    Parameters
    ----------
    noise, disturbance, variation : bool
        40 dB output noise on y and psi; the 0.5 step on v', r' for 5 <= t < 10; the 50 %
        sinusoidal variation of every a_ij, b_ij at omega = 0.5.
    coefficients : {"printed", "table1"}
        Plant coefficient source (SPEC §1).
    duration, ts, n_sub
        T, Ts and RK4 steps per sample.
    **fields
        Any :class:`Scenario` field; it replaces what the switches above set.

    Examples
    --------
    >>> sc = paper_scenario(noise=False)
    >>> sc.n_steps, sc.noise is None
    (20000, True)
    """
    base: dict[str, Any] = {
        "coefficients": coefficients,
        "noise": Noise() if noise else None,
        "disturbances": (StepDisturbance(),) if disturbance else (),
        "variation": ParameterVariation() if variation else None,
        "duration": duration,
        "ts": ts,
        "n_sub": n_sub,
    }
    return Scenario(**{**base, **fields})
