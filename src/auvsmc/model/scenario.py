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
from collections.abc import Mapping, Sequence
from functools import cached_property
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, Field, model_validator

from auvsmc.errors import InputError, InputTypeError
from auvsmc.model.actuators import RudderLimits
from auvsmc.model.bounds import FromList
from auvsmc.model.coefficients import (
    TABLE1,
    CoefficientSource,
    HydrodynamicCoefficients,
    PlantCoefficients,
    plant_coefficients,
)
from auvsmc.model.drag import CrossFlowDrag
from auvsmc.model.inputs import TABLE_U, reference_mean_square
from auvsmc.model.packing import PackedScenario
from auvsmc.model.parts import (
    ChannelNoise,
    ConstantTerm,
    Disturbance,
    InitialState,
    Noise,
    OceanCurrent,
    Off,
    ParameterVariation,
    RandomDisturbance,
    Reference,
    ReferenceTerm,
    SineDisturbance,
    SinusoidTerm,
    SmoothRampTerm,
    SmoothStepTerm,
    StepDisturbance,
    StrictModel,
)
from auvsmc.model.units import Vehicle, fold_thruster_derivatives, fold_thrusters, si_defaults
from auvsmc.model.vehicle_checks import VehicleCheck, check_vehicle

__all__ = [
    "ChannelNoise",
    "ConstantTerm",
    "CrossFlowDrag",
    "InitialState",
    "Noise",
    "OceanCurrent",
    "PackedScenario",
    "ParameterVariation",
    "RandomDisturbance",
    "Reference",
    "Scenario",
    "SineDisturbance",
    "SinusoidTerm",
    "SmoothRampTerm",
    "SmoothStepTerm",
    "StepDisturbance",
    "Vehicle",
    "paper_scenario",
]

# -------------------------------------------------------------------------------


#: Most RK4 steps in one run: the time tables hold 2 rows of 21 floats per step (336 MB here).
MAX_PLANT_STEPS = 1_000_000


class Scenario(StrictModel):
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
        The rudders as actuators: saturation, rate limit, servo lag, delay, dead band and
        quantisation (paper: ideal rudders without limits).
    drag : CrossFlowDrag
        The hull's cross-flow drag d1, d2 of eqs. (1)-(2) (SPEC §10a; paper: none, Remark 1,
        ``scale = 0``) and whether the controller models it.
    duration, ts, n_sub
        Duration T (20), controller sample time Ts (1e-3, zero-order hold), RK4 steps per
        sample (1). ``duration`` must be an integer multiple of ``ts``.
    singular_tol : float
        The run stops as ``singular`` when ``|cos psi_m|`` is below this (1e-3).
    divergence_bound : float
        The run stops as ``diverged`` when a state magnitude exceeds this (1e6) or is not finite.
    """

    vehicle: Vehicle = Field(
        Vehicle(), description="unit system: 'normalized' (the paper's) or SI with L, U, rho"
    )
    coefficients: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients = Field(
        "printed",
        description="plant coefficients (prime system): 'printed', 'table1' or a set of values",
    )
    surge_speed: float = Field(
        3.0, gt=0, le=1e6, description="surge speed u (normalized, or m/s in SI: default U)"
    )
    surge_profile: Annotated[tuple[ReferenceTerm, ...], FromList] = Field(
        (), description="terms added to surge_speed over time, u(t) (SPEC §10c); none: constant"
    )
    reference: Reference = Field(Reference(), description="desired outputs y_d, psi_d")
    initial_state: InitialState = Field(InitialState(), description="state at t = 0")
    variation: Annotated[ParameterVariation | None, Off] = Field(
        ParameterVariation(), description="time variation of the true plant; false: none"
    )
    disturbances: Annotated[tuple[Disturbance, ...], FromList] = Field(
        (StepDisturbance(),), description="disturbances (summed)"
    )
    current: Annotated[OceanCurrent | None, Off] = Field(
        None, description="ocean current; false or not set: none"
    )
    noise: Annotated[Noise | None, Off] = Field(
        Noise(), description="measurement noise; false: none"
    )
    rudders: RudderLimits = Field(RudderLimits(), description="rudder angle and rate limits")
    drag: CrossFlowDrag = Field(
        CrossFlowDrag(),
        description="cross-flow drag d1, d2 of eqs. (1)-(2); scale = 0 (default): none",
    )
    duration: float = Field(20.0, gt=0, description="duration T (normalized time or s, > 0)")
    ts: float = Field(1e-3, gt=0, description="controller sample time Ts (normalized or s, > 0)")
    n_sub: int = Field(1, ge=1, le=1000, description="RK4 steps per sample (1..1000)")
    singular_tol: float = Field(1e-3, gt=0, lt=1, description="|cos psi| tolerance (0..1)")
    divergence_bound: float = Field(
        1e6, gt=0, le=1e100, description="state magnitude bound (state units, 0..1e100)"
    )

    @model_validator(mode="before")
    @classmethod
    def _unit_defaults(cls, data: Any) -> Any:
        # An SI vehicle's own defaults: surge speed U, the default hull in metres.
        return si_defaults(data)

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        steps = self.duration / self.ts
        if not math.isfinite(steps) or steps * self.n_sub > 2 * MAX_PLANT_STEPS:
            raise InputError(
                f"duration / ts * n_sub: at most {MAX_PLANT_STEPS:.0e} RK4 steps, got "
                f"{steps * self.n_sub:.3g}"
            )
        if round(steps) < 1:
            raise InputError(
                f"duration: must be at least one sample time ts = {self.ts}, got {self.duration}"
            )
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
            raise InputError(
                f"duration: must be an integer multiple of ts = {self.ts}, got {self.duration}"
            )
        if round(steps) * self.n_sub > MAX_PLANT_STEPS:
            raise InputError(
                f"duration / ts * n_sub: at most {MAX_PLANT_STEPS:.0e} RK4 steps, got "
                f"{steps * self.n_sub:.3g}"
            )
        servo_errors = self.rudders.step_errors(self.ts, self.n_sub)
        if servo_errors:
            raise InputError(servo_errors[0])
        if (
            self.variation is not None
            and self.variation.target == "table1"
            and not isinstance(self.coefficients, HydrodynamicCoefficients)
            and self.coefficients != "table1"
        ):
            raise InputError(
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
                    raise InputError(
                        f"noise.{name}.snr_db: the reference {name}_d is 0 over the run, so an "
                        f"SNR defines no noise; give noise.{name}.std instead"
                    )
        _ = self.vehicle_check  # M positive definite, B invertible, thrusters with an arm
        if self.surge_profile:
            self._check_surge_profile()
        return self

    def _check_surge_profile(self) -> None:
        # u(t) > 0 on every RK4 node (eqs. (3)-(7) divide by nothing, but B_n is u² B: a zero
        # speed is a singular controller; a thruster's column is moved to u(t) over u(t)²).
        u = self.packed.table[:, TABLE_U]
        if not (u > 0.0).all():
            at = int(np.argmin(u))
            raise InputError(
                f"surge_profile: the surge speed u(t) must stay > 0; it reaches {u[at]:.4g} at "
                f"t = {at * 0.5 * self.ts / self.n_sub:g}"
            )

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
        """The nominal matrices A, B of eqs. (3)-(4), in the scenario's units (SPEC §10b), a
        thruster's column of B over ``u²`` (SPEC §10c)."""
        c, vehicle = self.coefficients, self.vehicle
        if isinstance(c, HydrodynamicCoefficients) or c == "table1":
            return self.hydrodynamic_set.to_plant()
        plant = plant_coefficients(c)
        if vehicle.si:
            plant = plant.dimensional(vehicle.scale_length)
        return fold_thrusters(plant, vehicle.thrusters, self.surge_speed)

    @cached_property
    def vehicle_check(self) -> VehicleCheck:
        """The coefficients' checks (SPEC §10c): B's condition number and the straight-line
        stability; raises :class:`InputError` for a vehicle that cannot be (M not positive
        definite, B singular, a thruster without an arm, an SI-form set on a normalized one)."""
        c, vehicle = self.coefficients, self.vehicle
        if isinstance(c, HydrodynamicCoefficients) and c.form == "SI" and not vehicle.si:
            raise InputError("coefficients.form: 'SI' needs [vehicle] units = 'SI' with L and U")
        table = isinstance(c, HydrodynamicCoefficients) or c == "table1"
        hydro = self.hydrodynamic_set if table else None
        length = vehicle.scale_length
        si_form = hydro is not None and hydro.form == "SI"
        c_factor = (0.5 * vehicle.density) ** 2 * length**6 if si_form else 1.0
        rows = (length, length**2)
        return check_vehicle(self.plant_coefficients, hydro, rows, vehicle.thrusters, c_factor)

    @property
    def hydrodynamic_set(self) -> HydrodynamicCoefficients:
        """The scenario's Table-1 set (Table 1 itself for matrices given directly), in its
        units: the mass matrix of the drag and the quantities ``variation.target = "table1"``
        varies."""
        c, vehicle = self.coefficients, self.vehicle
        hydro = c if isinstance(c, HydrodynamicCoefficients) else TABLE1
        if vehicle.si and hydro.form == "prime":
            hydro = hydro.dimensional(vehicle.scale_length, vehicle.density)
        return fold_thruster_derivatives(hydro, vehicle.thrusters, self.surge_speed)

    @cached_property
    def packed(self) -> PackedScenario:
        """The arrays of the compiled loop (computed once per scenario object)."""
        return PackedScenario(self)

    # The caches are not part of the scenario: a copy (which may change fields) recomputes
    # them, and a pickle (e.g. sent to a worker process) does not carry megabytes of tables.
    _CACHES = ("packed", "reference_power", "vehicle_check")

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


def _part(name: str, value: Any, kind: type[BaseModel]) -> Any:
    """A switch (``True``: the paper's part, ``False``/``None``: off) or the part itself."""
    if isinstance(value, kind):
        return value
    if isinstance(value, Mapping):
        return kind.model_validate(value)
    if value is None or isinstance(value, bool):
        return kind() if value else None
    raise InputTypeError(
        f"{name}: give True (the paper's), False (none) or a {kind.__name__}, "
        f"got {type(value).__name__}"
    )


def _disturbances(value: Any) -> tuple[Any, ...]:
    if value is None or isinstance(value, bool):
        return (StepDisturbance(),) if value else ()
    items = (value,) if isinstance(value, BaseModel | Mapping) else tuple(value)
    items = tuple(Scenario.model_validate({"disturbances": items}).disturbances)
    allowed = (StepDisturbance, SineDisturbance, RandomDisturbance)
    if not all(isinstance(item, allowed) for item in items):
        raise InputTypeError(
            "disturbance: give True (the paper's step), False (none), or a StepDisturbance, "
            "SineDisturbance, RandomDisturbance or a sequence of them"
        )
    return items


def paper_scenario(
    noise: bool | Noise | None = True,
    disturbance: bool | Disturbance | Sequence[Disturbance] | None = True,
    variation: bool | ParameterVariation | None = True,
    coefficients: CoefficientSource = "printed",
    duration: float = 20.0,
    ts: float = 1e-3,
    n_sub: int = 1,
    **fields: Any,
) -> Scenario:
    """The paper's scenario (SPEC §4), with each test condition switchable.

    Parameters
    ----------
    noise, disturbance, variation : bool, or the part itself
        40 dB output noise on y and psi; the 0.5 step on v', r' for 5 <= t < 10; the 50 %
        sinusoidal variation of every a_ij, b_ij at omega = 0.5. ``False`` (or ``None``)
        switches the part off; a :class:`Noise`, disturbance (or sequence of them) or
        :class:`ParameterVariation` is used as given.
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
        "noise": _part("noise", noise, Noise),
        "disturbances": _disturbances(disturbance),
        "variation": _part("variation", variation, ParameterVariation),
        "duration": duration,
        "ts": ts,
        "n_sub": n_sub,
    }
    return Scenario(**{**base, **fields})
