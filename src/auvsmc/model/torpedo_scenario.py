"""The torpedo family's spec and test condition (SPEC §11): names and units, vehicle preset,
guidance, rudder, current.

:class:`TorpedoScenario` is what a scenario file with ``vehicle = "remus100"`` (or
``family = "torpedo"``) validates into: a preset of :mod:`auvsmc.model.torpedo` at a nominal
speed, the waypoint guidance of :class:`~auvsmc.model.paths.GuidanceSpec`, the heading
controller's surface and nominal model (:class:`HeadingSettings`), the one rudder's actuator
model (:class:`OneRudder`, the channels of SPEC §9 for one input), an ocean current, the
measurement noise and the sampling. Everything is in SI: s, m, rad, m/s.
"""

from __future__ import annotations

import difflib
import math
import warnings
from functools import cached_property
from typing import Any, Literal

from pydantic import Field, model_validator

from auvsmc.errors import InputError
from auvsmc.model.bounds import BIG, Finite, PositiveOrInfinite, StrictModel
from auvsmc.model.paths import GuidanceSpec
from auvsmc.model.spec import ModelSpec, register_spec
from auvsmc.model.torpedo import PRESETS, TorpedoPreset, preset

__all__ = [
    "PUBLISHED_GAINS",
    "TORPEDO_SPEC",
    "BaselineGains",
    "HeadingSettings",
    "OneRudder",
    "TorpedoCurrent",
    "TorpedoScenario",
    "TorpedoStart",
]


_UNITS = {
    "t": "s",
    "u": "m/s",
    "v": "m/s",
    "r": "rad/s",
    "x_n": "m",
    "y_e": "m",
    "psi": "rad",
    "s": "rad/s",
    "delta": "rad",
    "psi_ref": "rad",
    "r_d": "rad/s",
    "cross_track": "m",
    "leg": "1",
}

#: The torpedo family's names, units and checks (SPEC §10-11), registered with the model
#: layer so that a study's table names its family in any process.
TORPEDO_SPEC = register_spec(
    ModelSpec(
        family="torpedo",
        title="3-DOF torpedo AUV with one rudder, heading control and LOS guidance (SPEC §11)",
        states=("u", "v", "r", "x_n", "y_e", "psi"),
        inputs=("delta",),
        input_keys=("r",),
        outputs=("psi",),
        surfaces=("s",),
        disturbances=(),
        units=_UNITS,
        labels={
            "u": "u (m/s)",
            "v": "v (m/s)",
            "r": "r (rad/s)",
            "x_n": "north (m)",
            "y_e": "east (m)",
            "psi": "ψ (rad)",
            "s": "s (rad/s)",
            "delta": "δ (rad)",
            "cross_track": "cross-track error (m)",
        },
        symbols={"psi": "ψ", "delta": "δ"},
        descriptions={
            "psi_ref": "heading commanded by the guidance law",
            "cross_track": "cross-track error to the active leg",
            "leg": "active leg (0: first waypoint to the second)",
        },
        titles={"delta": "Rudder δ"},
        path=("x_n", "y_e"),
        time_label="t (s)",
        divergence_bound=1e6,
        singular_checks=("the nominal model's input gain is zero or negative",),
        unit_system="SI",
    )
)


class OneRudder(StrictModel):
    """The rudder as an actuator (SPEC §9, one channel): the preset's limit and servo unless
    given. The chain is the paper's: quantum, dead band, delay, saturation, then an ideal
    rudder's rate limit or a first-order servo."""

    max_angle: float = Field(
        math.radians(15.0),
        gt=0,
        le=math.pi / 2,
        description="rudder limit (rad, > 0; in a scenario: default the preset's)",
    )
    max_rate: PositiveOrInfinite = Field(
        math.inf, description="rudder rate limit (rad/s, > 0; inf: none)"
    )
    time_constant: float = Field(
        0.1, ge=0, le=BIG, description="servo time constant (s, >= 0; in a scenario: the preset's)"
    )
    delay: int = Field(0, ge=0, le=10_000, description="transport delay (whole samples)")
    dead_band: float = Field(0.0, ge=0, le=math.pi, description="dead band (rad)")
    quantum: float = Field(0.0, ge=0, le=math.pi, description="command resolution (rad; 0: none)")


#: The baselines' published gains (control/heading.py cites the code and lines):
#: PythonVehicleSimulator's integralSMC, and MSS SIMremus100's heading autopilot (K_sigma = 0).
PUBLISHED_GAINS = {
    "integral-smc": {"gain": 0.25, "time_constant": 1.0, "lam": 0.1, "phi_b": 0.1, "k_d": 0.5,
                     "k_sigma": 0.05},
    "mss-pid": {"gain": 0.25, "time_constant": 1.0, "lam": 0.1, "phi_b": 0.1, "k_d": 0.5,
                "k_sigma": 0.0},
}  # fmt: skip


class BaselineGains(StrictModel):
    """A baseline autopilot's gains (Fossen 2021 eq. 16.479; in a scenario: default the
    published ones of its ``autopilot``): Nomoto ``K, T``, ``lam``, ``phi_b``, ``K_d``,
    ``K_sigma``."""

    gain: float = Field(0.25, gt=0, le=BIG, description="the autopilot's Nomoto gain K (1/s)")
    time_constant: float = Field(1.0, gt=0, le=BIG, description="its Nomoto T (s)")
    lam: float = Field(0.1, gt=0, le=BIG, description="surface slope lam (1/s)")
    phi_b: float = Field(0.1, gt=0, le=BIG, description="boundary layer phi_b (rad/s)")
    k_d: float = Field(0.5, ge=0, le=BIG, description="gain K_d on sigma (1/s)")
    k_sigma: float = Field(0.05, ge=0, le=BIG, description="switching gain K_sigma (rad/s²)")


class HeadingSettings(StrictModel):
    """The heading controller (SPEC §11): surface, nominal model, a baseline autopilot, or an
    open-loop manoeuvre (the validation's turning circle and zig-zag)."""

    autopilot: Literal["smc", "integral-smc", "mss-pid", "fixed-rudder", "zigzag"] = Field(
        "smc",
        description=(
            "'smc': the run's reaching law on the heading surface; 'integral-smc': "
            "PythonVehicleSimulator's integralSMC; 'mss-pid': MSS SIMremus100's heading PID; "
            "'fixed-rudder': rudder_angle held (a turning circle); 'zigzag': rudder_angle "
            "reversed at ±switch_heading"
        ),
    )
    baseline: BaselineGains = Field(
        default_factory=BaselineGains, description="the baseline autopilot's gains"
    )
    rudder_angle: float = Field(
        0.0, ge=-math.pi / 2, le=math.pi / 2, description="a manoeuvre's (first) rudder (rad)"
    )
    switch_heading: float = Field(
        math.radians(20.0), gt=0, le=math.pi, description="a zig-zag's heading change (rad)"
    )
    surface: Literal["plain", "integral"] = Field(
        "plain", description="s = r~ + lam psi~, or sigma = r~ + 2 lam psi~ + lam² ∫psi~"
    )
    nominal: Literal["nomoto", "sway_yaw"] = Field(
        "nomoto", description="the controller's model: first-order Nomoto or sway-yaw linear"
    )


class TorpedoCurrent(StrictModel):
    """A constant, irrotational ocean current in the earth frame: its speed and the direction
    it flows to (MSS's form), or the paper's ``[current]`` components ``x`` (north) and ``y``
    (east) in m/s (constant: the torpedo loop has no oscillating current)."""

    speed: float = Field(0.0, ge=0, le=50, description="current speed V_c (m/s)")
    direction: Finite = Field(0.0, description="direction the current flows to (rad from north)")
    x: float | None = Field(
        None, ge=-50, le=50, description="or: north component (m/s), with y; sets speed, direction"
    )
    y: float | None = Field(
        None, ge=-50, le=50, description="or: east component (m/s), with x; sets speed, direction"
    )

    @model_validator(mode="after")
    def _components(self) -> TorpedoCurrent:
        if self.x is None and self.y is None:
            return self
        if "speed" in self.model_fields_set or "direction" in self.model_fields_set:
            raise InputError("current: give speed and direction, or x and y, not both")
        north, east = self.x or 0.0, self.y or 0.0
        # Frozen: the derived fields set once, here; the components then become speed and
        # direction (x, y None), so that the scenario's document validates again as it is.
        object.__setattr__(self, "speed", math.hypot(north, east))
        object.__setattr__(self, "direction", math.atan2(east, north))
        object.__setattr__(self, "x", None)
        object.__setattr__(self, "y", None)
        return self


class TorpedoStart(StrictModel):
    """Where the run starts: on a straight line at the nominal speed through the water."""

    north: Finite = Field(0.0, description="north position (m)")
    east: Finite = Field(0.0, description="east position (m)")
    psi: Finite = Field(0.0, description="heading (rad)")


def _published_gains(data: Any) -> Any:
    # A baseline's gains default to the published ones of the scenario's autopilot.
    heading = data.get("heading", {}) if isinstance(data, dict) else None
    if not isinstance(heading, dict):
        return data
    autopilot = heading.get("autopilot", "smc")
    published = PUBLISHED_GAINS.get(autopilot, PUBLISHED_GAINS["integral-smc"])
    baseline = heading.get("baseline", {})
    if not isinstance(baseline, dict):
        return data
    return {**data, "heading": {**heading, "baseline": {**published, **baseline}}}


def _preset_rudder(data: Any) -> Any:
    # The rudder's limit and servo default to the preset's, written into the scenario (so
    # that a study can draw or sweep them as numbers, and the file says what ran).
    if not isinstance(data, dict):
        return data
    name = data.get("vehicle", "remus100")
    rudder = data.get("rudder", {})
    if not isinstance(name, str) or name not in PRESETS or not isinstance(rudder, dict):
        return data  # the field validators name what is wrong
    vessel = PRESETS[name]()
    filled = {"max_angle": vessel.rudder_limit, "time_constant": vessel.servo_time_constant}
    return {**data, "rudder": {**filled, **rudder}}


class TorpedoScenario(StrictModel):
    """One run of a torpedo AUV following waypoints (SPEC §11). SI units throughout."""

    vehicle: str = Field("remus100", description="preset: 'remus100' or 'npsauv'")
    speed: float | None = Field(
        None, gt=0, le=20, description="nominal speed U (m/s; default: the preset's)"
    )
    guidance: GuidanceSpec = Field(default_factory=GuidanceSpec, description="waypoint guidance")
    heading: HeadingSettings = Field(default_factory=HeadingSettings, description="controller")
    rudder: OneRudder = Field(default_factory=OneRudder, description="the rudder's actuator")
    current: TorpedoCurrent = Field(default_factory=TorpedoCurrent, description="ocean current")
    start: TorpedoStart = Field(default_factory=TorpedoStart, description="initial pose")
    noise_psi: float = Field(0.0, ge=0, le=1, description="std of the heading noise (rad)")
    noise_r: float = Field(0.0, ge=0, le=1, description="std of the yaw-rate noise (rad/s)")
    noise_position: float = Field(0.0, ge=0, le=100, description="std of the position noise (m)")
    ts: float = Field(0.02, gt=0, le=1, description="controller sample time (s)")
    duration: float = Field(300.0, gt=0, le=1e5, description="duration (s)")
    n_sub: int = Field(1, ge=1, le=100, description="RK4 steps per sample")
    divergence_bound: float = Field(1e6, gt=0, description="|state| that stops a run (SI)")

    @model_validator(mode="before")
    @classmethod
    def _top_level_waypoints(cls, data: Any) -> Any:
        # `[[waypoints]]` at the top of a file is the guidance's (SPEC §11's file form).
        data = _published_gains(_preset_rudder(data))
        if isinstance(data, dict) and "waypoints" in data:
            data = dict(data)
            guidance = dict(data.get("guidance") or {})
            if "waypoints" in guidance:
                raise InputError("waypoints: give them at the top or in [guidance], not both")
            guidance["waypoints"] = data.pop("waypoints")
            data["guidance"] = guidance
        return data

    @model_validator(mode="after")
    def _known_preset(self) -> TorpedoScenario:
        if self.vehicle not in PRESETS:
            near = difflib.get_close_matches(self.vehicle, list(PRESETS), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise InputError(
                f"vehicle: unknown preset {self.vehicle!r} (known: {', '.join(PRESETS)}){hint}"
            )
        if round(self.duration / self.ts) < 1:
            raise InputError(f"duration: must be at least one sample ts = {self.ts:g} s")
        speed = self.vessel.speed
        if self.current.speed >= speed:
            warnings.warn(
                f"current.speed: {self.current.speed:g} m/s is not below the vehicle's "
                f"{speed:g} m/s; it cannot hold a path across the current",
                UserWarning,
                stacklevel=2,
            )
        return self

    @cached_property
    def vessel(self) -> TorpedoPreset:
        """The preset at the scenario's speed (its thrust balanced there)."""
        return preset(self.vehicle, self.speed)

    @property
    def n_steps(self) -> int:
        """Number of controller samples after t = 0."""
        return round(self.duration / self.ts)

    @property
    def n_samples(self) -> int:
        return self.n_steps + 1

    def settings(self) -> dict[str, Any]:
        """Every field as plain data (JSON-compatible), with the family's name (a result
        file's metadata: ``auvsmc plot`` reads the scenario back by it)."""
        return {"family": TORPEDO_SPEC.family, **self.model_dump(mode="json")}

    @property
    def runs_law(self) -> bool:
        """Whether the run's controller steers (``autopilot = "smc"``): a baseline autopilot
        or a manoeuvre does not use it, so its sampling warnings are not the run's."""
        return self.heading.autopilot == "smc"

    def summary_lines(self) -> list[str]:
        """What ``auvsmc validate`` says of the scenario, a line each."""
        v, g, hd = self.vessel, self.guidance, self.heading
        n = len(g.waypoint_array())
        controller = (
            f"{hd.surface} surface, {hd.nominal} nominal model"
            if hd.autopilot == "smc"
            else f"baseline {hd.autopilot}"
        )
        return [
            f"T = {self.duration:g} s, Ts = {self.ts:g} s, n_sub = {self.n_sub}",
            f"vehicle {v.name} (L = {v.length:g} m) at U = {v.speed:g} m/s; rudder "
            f"±{math.degrees(self.max_angle):g}°, servo {self.time_constant:g} s",
            f"guidance {g.law.upper()}: {n} waypoints, lookahead {g.lookahead:g} m, "
            f"switching radius {g.switching_radius:g} m",
            f"heading: {controller}; current {self.current.speed:g} m/s",
        ]

    @property
    def max_angle(self) -> float:
        """The rudder limit (rad): the file's, else the preset's."""
        return self.rudder.max_angle

    @property
    def time_constant(self) -> float:
        """The rudder servo's time constant (s): the file's, else the preset's."""
        return self.rudder.time_constant

    # The cached preset is not part of the scenario: a copy with other fields recomputes it.
    def model_copy(
        self, *, update: Any = None, deep: bool = False
    ) -> TorpedoScenario:  # pragma: no cover - pydantic's, without the cache
        copy = super().model_copy(update=update, deep=deep)
        copy.__dict__.pop("vessel", None)
        return copy
