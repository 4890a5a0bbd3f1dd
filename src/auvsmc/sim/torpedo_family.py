"""The torpedo family (SPEC §11): heading control with LOS guidance of a one-rudder AUV.

Owns the family's compiled closed loop, its result and its registration (its
:class:`~auvsmc.model.spec.ModelSpec`, :data:`~auvsmc.model.torpedo_scenario.TORPEDO_SPEC`,
is the model layer's). One controller sample ``t_k`` (sample time ``Ts``, SI):

1. the measurement (state plus noise on heading, yaw rate and position);
2. the guidance on the active leg (:func:`~auvsmc.control.guidance.guidance_step`: LOS, ILOS
   or ALOS) gives the commanded heading, then the leg switch;
3. the heading controller: the run's reaching law on the heading surface with the nominal
   model's equivalent control (:func:`~auvsmc.control.heading.heading_command`, fed by the
   third-order reference model's ``psi_d, r_d, r_d'``), or a baseline autopilot with its own
   reference model (PythonVehicleSimulator's ``integralSMC``, MSS ``SIMremus100``'s PID);
4. the rudder's actuator model (SPEC §9 on one channel: quantum, dead band, delay,
   saturation, rate limit or servo);
5. RK4 of :func:`~auvsmc.model.torpedo_dynamics.torpedo_derivative` over the sample with the
   rudder held (a servo's position integrated with the plant), the controller's, guidance's
   and reference model's states by forward Euler at ``Ts`` (as MSS does).

The controller works in steering coordinates: ``delta = sign * delta'`` with ``sign`` the
preset's ``rudder_sign``, so that a positive ``delta'`` turns to starboard on every preset
(the NPS AUV II's rudder turns to port for a positive angle).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit, jit_inline
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.guidance import (
    GUIDANCE_LAW_IDS,
    guidance_step,
    leg_geometry,
    reference_model_step,
    wrap_angle,
)
from auvsmc.control.heading import (
    SURFACE_INTEGRAL,
    SURFACE_PLAIN,
    AutopilotState,
    HeadingNominal,
    IntegralSMCParams,
    MssPIDParams,
    heading_command,
    integral_smc_step,
    nomoto_nominal,
    pid_heading_step,
    sway_yaw_nominal,
)
from auvsmc.control.laws import LAW_NONE
from auvsmc.model.actuators import servo_rate
from auvsmc.model.torpedo import TorpedoCoefficients
from auvsmc.model.torpedo_dynamics import nomoto, sway_yaw_linear, torpedo_derivative
from auvsmc.model.torpedo_scenario import TORPEDO_SPEC, TorpedoScenario
from auvsmc.sim.families import Episode, Family, RunRequest, register_family
from auvsmc.sim.kernel import params_tuple
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.metrics import register_family_metrics
from auvsmc.sim.path_metrics import path_metrics
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.rudders import one_rudder

__all__ = ["TORPEDO_FAMILY", "TORPEDO_SPEC", "run_torpedo"]

STATUS_OK, STATUS_SINGULAR, STATUS_DIVERGED, STATUS_NOT_FINITE = 0, 1, 2, 3
_STATUS = {0: "ok", 1: "singular", 2: "diverged", 3: "not_finite"}
AUTOPILOT_SMC, AUTOPILOT_ISMC, AUTOPILOT_PID, AUTOPILOT_FIXED, AUTOPILOT_ZIGZAG = 0, 1, 2, 3, 4
_AUTOPILOTS = {
    "smc": AUTOPILOT_SMC,
    "integral-smc": AUTOPILOT_ISMC,
    "mss-pid": AUTOPILOT_PID,
    "fixed-rudder": AUTOPILOT_FIXED,
    "zigzag": AUTOPILOT_ZIGZAG,
}

State6 = tuple[float, float, float, float, float, float]
State7 = tuple[float, float, float, float, float, float, float]


class HeadingLaw(NamedTuple):
    """The heading controller of a run (fixed over it)."""

    autopilot: int
    law: int
    params: NDArray[np.float64]
    state0: NDArray[np.float64]
    lam: float
    surface: int
    nominal: HeadingNominal
    #: +1 if a positive rudder turns to starboard, -1 if to port (the preset's).
    sign: float
    #: A manoeuvre's (first) rudder angle (rad, the vehicle's sign) and a zig-zag's heading
    #: change that reverses it (rad).
    angle: float
    switch: float


class Baselines(NamedTuple):
    """The two baseline autopilots' gains (one is used when ``autopilot`` says so)."""

    ismc: IntegralSMCParams
    pid: MssPIDParams


class Guidance(NamedTuple):
    """The guidance law, its path and the reference model."""

    law: int
    waypoints: NDArray[np.float64]
    lookahead: float
    gain: float
    switching_radius: float
    omega_n: float
    zeta: float
    r_max: float


class TorpedoPlant(NamedTuple):
    coeffs: TorpedoCoefficients
    #: ``(V_c, beta_c)``: current speed (m/s) and direction it flows to (rad).
    current: tuple[float, float]
    x0: NDArray[np.float64]
    #: The servo's time constant (s; 0: an ideal rudder) and its rate limit (rad/s).
    time_constant: float
    rate_max: float
    bound: float


class TorpedoTimes(NamedTuple):
    #: Noise on ``r, psi, x_n, y_e`` at every ``t_k``, shape (N+1, 4).
    noise: NDArray[np.float64]
    ts: float
    n_sub: int


class TorpedoOutputs(NamedTuple):
    x: NDArray[np.float64]
    #: ``s, delta (held), delta_act, saturated, psi_ref, psi_d, r_d, cross_track, leg``.
    log: NDArray[np.float64]
    state: NDArray[np.float64]


_LOG = ("s", "delta", "delta_act", "saturated", "psi_ref", "psi_d", "r_d", "cross_track", "leg")


@jit_inline
def _derivative7(x: State7, held: float, plant: TorpedoPlant) -> State7:
    # The plant with the rudder: a servo's position is the seventh state.
    tau = plant.time_constant
    delta = x[6] if tau > 0.0 else held
    d = torpedo_derivative((x[0], x[1], x[2], x[3], x[4], x[5]), delta, plant.current, plant.coeffs)
    rate = servo_rate(held, x[6], tau, plant.rate_max) if tau > 0.0 else 0.0
    return (d[0], d[1], d[2], d[3], d[4], d[5], rate)


@jit_inline
def _axpy(x: State7, a: float, k: State7) -> State7:
    return (
        x[0] + a * k[0],
        x[1] + a * k[1],
        x[2] + a * k[2],
        x[3] + a * k[3],
        x[4] + a * k[4],
        x[5] + a * k[5],
        x[6] + a * k[6],
    )


@jit_inline
def rk4_step(x: State7, held: float, plant: TorpedoPlant, h: float) -> State7:
    k1 = _derivative7(x, held, plant)
    k2 = _derivative7(_axpy(x, 0.5 * h, k1), held, plant)
    k3 = _derivative7(_axpy(x, 0.5 * h, k2), held, plant)
    k4 = _derivative7(_axpy(x, h, k3), held, plant)
    k = (
        k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0],
        k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1],
        k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2],
        k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3],
        k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4],
        k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5],
        k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6],
    )
    return _axpy(x, h / 6.0, k)


@jit_inline
def _manoeuvre(
    law: HeadingLaw, psi: float, ap: AutopilotState
) -> tuple[float, float, float, float, AutopilotState]:
    # The validation's open-loop rudder, in steering coordinates (the loop multiplies by the
    # sign): a turning circle holds it; a zig-zag reverses it when the heading change from the
    # start reaches the switch in the turn's direction (tested at every sample, as the PVS
    # anchor's rule). The state: e_int the rudder's direction (±1), psi_d the start heading.
    first = law.sign * law.angle
    if law.autopilot == AUTOPILOT_FIXED:
        return 0.0, first, 0.0, 0.0, ap
    direction = ap.e_int if ap.e_int != 0.0 else math.copysign(1.0, first)
    if direction * (psi - ap.psi_d) >= law.switch:
        direction = -direction
    return 0.0, direction * abs(first), 0.0, 0.0, AutopilotState(direction, ap.psi_d, 0.0, 0.0)


@jit_inline
def autopilot_command(
    law: HeadingLaw,
    baselines: Baselines,
    measured: tuple[float, float, float],
    ref: tuple[float, float, float],
    psi_target: float,
    memory: tuple[float, float, AutopilotState],
    h: float,
) -> tuple[float, float, float, float, AutopilotState]:
    # ``(s, delta'_c, c0', z', baseline state')`` in steering coordinates.
    z, c0, ap = memory
    if law.autopilot >= AUTOPILOT_FIXED:
        return _manoeuvre(law, measured[2], ap)
    if law.autopilot == AUTOPILOT_SMC:
        p = params_tuple(law.params)
        s, cmd, rate0, z_rate = heading_command(
            law.surface, law.lam, law.law, p, law.nominal, measured, ref, (z, c0)
        )
        return s, cmd, rate0, z_rate, ap
    psi, r = measured[2], measured[1]
    # The baselines' reference models take the target unwrapped about their psi_d (PVS's does
    # not wrap): the short way round, as the guidance means it.
    target = ap.psi_d + wrap_angle(psi_target - ap.psi_d)
    if law.autopilot == AUTOPILOT_ISMC:
        cmd, ap = integral_smc_step(baselines.ismc, ap, psi, r, target, h)
    else:
        cmd, ap = pid_heading_step(baselines.pid, ap, psi, r, target, h)
    s = (r - ap.r_d) + law.lam * wrap_angle(psi - ap.psi_d)
    return s, cmd, 0.0, 0.0, ap


@jit
def torpedo_loop(
    law: HeadingLaw,
    baselines: Baselines,
    guidance: Guidance,
    plant: TorpedoPlant,
    limits: LimitInputs,
    times: TorpedoTimes,
    out: TorpedoOutputs,
) -> tuple[int, int]:
    """The torpedo family's closed loop (module docstring); ``(status, last sample)``."""
    n = out.x.shape[0]
    n_state = law.state0.shape[0]
    c0 = law.state0[0] if n_state > 0 else 0.0
    x0 = plant.x0
    x = (x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], 0.0)
    psi0 = x0[5]
    ref = (psi0, 0.0, 0.0)
    ap = AutopilotState(0.0, psi0, 0.0, 0.0)
    z = g_state = 0.0
    leg = 0
    queue = np.zeros((limits.delay[0] + 1, 1))
    previous = 0.0
    h = times.ts / times.n_sub
    for k in range(n):
        for i in range(6):
            out.x[k, i] = x[i]
        if n_state > 0:
            out.state[k, 0] = c0
        noise = times.noise[k]
        north, east = x[3] + noise[2], x[4] + noise[3]
        measured = (x[1], x[2] + noise[0], x[5] + noise[1])
        psi_target, g_rate, next_leg = guidance_step(
            guidance.law,
            guidance.waypoints,
            leg,
            north,
            east,
            guidance.lookahead,
            guidance.gain,
            guidance.switching_radius,
            g_state,
        )
        s, cmd, rate0, z_rate, next_ap = autopilot_command(
            law, baselines, measured, ref, psi_target, (z, c0, ap), times.ts
        )
        out.log[k, 0] = s
        out.log[k, 4] = psi_target
        out.log[k, 5] = ref[0] if law.autopilot == AUTOPILOT_SMC else ap.psi_d
        out.log[k, 6] = ref[1] if law.autopilot == AUTOPILOT_SMC else ap.r_d
        out.log[k, 7] = leg_geometry(guidance.waypoints, leg, x[3], x[4])[2]
        out.log[k, 8] = leg
        if math.isnan(cmd):  # before the saturation, which would hide it
            out.log[k, 1] = out.log[k, 2] = out.log[k, 3] = math.nan
            return STATUS_SINGULAR, k
        held, act, limited = one_rudder(
            law.sign * cmd, k, queue, 0, limits, previous, x[6], times.ts
        )
        previous = held
        out.log[k, 1] = held
        out.log[k, 2] = act if plant.time_constant > 0.0 else held
        out.log[k, 3] = 1.0 if limited else 0.0
        if k == n - 1:
            break
        c0 += times.ts * rate0
        z += times.ts * z_rate
        g_state += times.ts * g_rate
        leg = next_leg
        ap = next_ap
        ref = reference_model_step(
            ref, psi_target, guidance.omega_n, guidance.zeta, guidance.r_max, times.ts
        )
        for _ in range(times.n_sub):
            x = rk4_step(x, held, plant, h)
        big = max(abs(x[0]), abs(x[1]), abs(x[2]), abs(x[3]), abs(x[4]), abs(c0))
        if not big <= plant.bound:
            return STATUS_NOT_FINITE if math.isnan(big) else STATUS_DIVERGED, k
    return STATUS_OK, n - 1


def heading_nominal(sc: TorpedoScenario) -> HeadingNominal:
    """The controller's nominal model of the scenario's vehicle, in steering coordinates (a
    positive command turns to starboard): Nomoto's ``(K, T)`` or the sway-yaw ``A, b``."""
    vessel = sc.vessel
    sign = vessel.rudder_sign
    if sc.heading.nominal == "nomoto":
        gain, time_constant = nomoto(vessel.coeffs, vessel.speed)
        return nomoto_nominal(sign * gain, time_constant)
    a, b = sway_yaw_linear(vessel.coeffs, vessel.speed)
    return sway_yaw_nominal(a, sign * np.asarray(b))


def torpedo_noise(sc: TorpedoScenario, sequence: np.random.SeedSequence) -> NDArray[np.float64]:
    # Channels r, psi, north, east, each from its own child of the run's seed sequence.
    stds = (sc.noise_r, sc.noise_psi, sc.noise_position, sc.noise_position)
    noise = np.zeros((sc.n_samples, 4))
    for i, std in enumerate(stds):
        if std > 0.0:
            child = np.random.SeedSequence(
                sequence.entropy, spawn_key=(*sequence.spawn_key, i), pool_size=sequence.pool_size
            )
            noise[:, i] = std * np.random.default_rng(child).standard_normal(sc.n_samples)
    return noise


def _start(sc: TorpedoScenario) -> NDArray[np.float64]:
    # Straight running at U through the water: over ground, U plus the current.
    vc, beta = sc.current.speed, sc.current.direction
    psi = sc.start.psi
    u0 = sc.vessel.speed + vc * math.cos(beta - psi)
    v0 = vc * math.sin(beta - psi)
    return np.array([u0, v0, 0.0, sc.start.north, sc.start.east, psi])


def loop_inputs(
    sc: TorpedoScenario, ctrl: SlidingModeController
) -> tuple[HeadingLaw, Baselines, Guidance, TorpedoPlant, LimitInputs]:
    n_state = min(len(ctrl.state_names), 1)
    law = HeadingLaw(
        _AUTOPILOTS[sc.heading.autopilot],
        LAW_NONE if ctrl.law_id is None else int(ctrl.law_id),
        ctrl.padded_parameters(),
        np.asarray(ctrl.initial_state(), dtype=np.float64)[:n_state],
        float(ctrl.lam[0]),
        SURFACE_INTEGRAL if sc.heading.surface == "integral" else SURFACE_PLAIN,
        heading_nominal(sc),
        float(sc.vessel.rudder_sign),
        sc.heading.rudder_angle,
        sc.heading.switch_heading,
    )
    g = sc.guidance
    guidance = Guidance(
        GUIDANCE_LAW_IDS[g.law],
        np.ascontiguousarray(g.waypoint_array(), dtype=np.float64),
        g.lookahead,
        g.kappa if g.law == "ilos" else g.gamma,
        g.switching_radius,
        g.omega_n,
        g.zeta,
        g.r_max,
    )
    plant = TorpedoPlant(
        sc.vessel.coeffs,
        (sc.current.speed, sc.current.direction),
        _start(sc),
        sc.time_constant,
        sc.rudder.max_rate,
        sc.divergence_bound,
    )
    r = sc.rudder
    limits = LimitInputs(
        np.array([sc.max_angle]),
        np.array([r.max_rate]),
        0.0,
        sc.divergence_bound,
        np.array([sc.time_constant]),
        np.array([r.delay], dtype=np.int64),
        np.array([r.dead_band]),
        np.array([r.quantum]),
    )
    # The baselines' published gains, their reference model the scenario's ([guidance]
    # omega_n, zeta, r_max): every autopilot follows the same desired heading.
    ref_model = {"wn_d": g.omega_n, "zeta_d": g.zeta, "r_max": g.r_max}
    gains = sc.heading.baseline.model_dump()
    baselines = Baselines(
        IntegralSMCParams(**gains, **ref_model), MssPIDParams(**gains, **ref_model)
    )
    return law, baselines, guidance, plant, limits


def run_torpedo(request: RunRequest) -> SimulationResult:
    """One simulation of the torpedo family, its signals named by :data:`TORPEDO_SPEC`."""
    sc, ctrl, sequence, _, use_python = request
    law, baselines, guidance, plant, limits = loop_inputs(sc, ctrl)
    noise = torpedo_noise(sc, sequence)
    n, n_state = sc.n_samples, law.state0.shape[0]
    out = TorpedoOutputs(np.empty((n, 6)), np.empty((n, len(_LOG))), np.empty((n, n_state)))
    kernel: Any
    if not use_python:
        kernel = torpedo_loop
    elif ctrl.has_own_law:  # a plug-in law: its own terms in place of the built-in dispatcher
        kernel = interpreted(torpedo_loop, law_terms=ctrl.plugin_law_terms)
    else:
        kernel = interpreted(torpedo_loop)
    code, last = kernel(
        law, baselines, guidance, plant, limits, TorpedoTimes(noise, sc.ts, sc.n_sub), out
    )
    m = int(last) + 1
    spec = TORPEDO_SPEC
    signals: dict[str, NDArray[np.float64]] = {"t": np.arange(m) * sc.ts}
    for i, name in enumerate(spec.states):
        signals[name] = out.x[:m, i]
    log = {name: out.log[:m, i] for i, name in enumerate(_LOG)}
    signals[spec.measured("psi")] = out.x[:m, 5] + noise[:m, 1]
    signals[spec.desired("psi")] = log["psi_d"]
    # psi~ wrapped to (-pi, pi]: a heading error of a full turn is none.
    signals[spec.error("psi")] = np.angle(np.exp(1j * (out.x[:m, 5] - log["psi_d"])))
    signals["s"] = log["s"]
    signals["delta"] = log["delta"]
    for i, name in enumerate(ctrl.state_names[:n_state]):
        signals[name] = out.state[:m, i]
    signals[spec.position("delta")] = log["delta_act"]
    signals[spec.saturated("delta")] = log["saturated"]
    for name in ("psi_ref", "r_d", "cross_track", "leg"):
        signals[name] = log[name]
    status = _STATUS[int(code)]
    end = float(signals["t"][-1])
    reasons = {
        "ok": f"reached t = {end:g} s",
        "singular": f"the nominal input gain is not positive (t = {end:g} s)",
        "diverged": f"the state left |x| <= {sc.divergence_bound:g} after t = {end:g} s",
        "not_finite": f"the state is not finite after t = {end:g} s",
    }
    return SimulationResult(
        signals=signals,
        status=status,
        message=f"{ctrl.display_name}: {reasons[status]}",
        scenario=sc,
        controller=ctrl,
        seed=int(sequence.entropy) if isinstance(sequence.entropy, int) else None,
        engine="python" if use_python else "compiled",
        failure_time=None if status == "ok" else m * sc.ts,
        spec=spec,
    )


def _episode(scenario: TorpedoScenario, sequence: np.random.SeedSequence) -> Episode:
    # The Gymnasium environment's episode; imported here, as it imports this module.
    from auvsmc.sim.torpedo_episode import TorpedoEpisode

    return TorpedoEpisode(scenario, sequence)


#: The torpedo family's registration (:func:`auvsmc.sim.families.register_family`).
TORPEDO_FAMILY = register_family(
    Family(spec=TORPEDO_SPEC, scenario_type=TorpedoScenario, run=run_torpedo, episode=_episode)
)

#: The path metrics of every torpedo run's summary row (SPEC §11; per leg and per waypoint:
#: :func:`auvsmc.sim.path_metrics.path_metrics`, on the result).
PATH_COLUMNS = (
    "cte_rms",
    "cte_max",
    "psi_err_rms",
    "psi_err_max",
    "progress",
    "complete",
    "t_complete",
)


def run_path_metrics(res: SimulationResult) -> dict[str, float]:
    """The path metrics of a torpedo run (:func:`~auvsmc.sim.path_metrics.path_metrics` with
    the logged leg index): cross-track error, heading error, progress, per leg and waypoint."""
    sc = res.scenario
    assert isinstance(sc, TorpedoScenario)
    return path_metrics(
        res.t,
        res.x_n,
        res.y_e,
        res.psi,
        res.psi_ref,
        sc.guidance.waypoint_array(),
        leg=res.leg.astype(np.int64),
        switching_radius=sc.guidance.switching_radius,
    )


register_family_metrics(TORPEDO_SPEC.family, PATH_COLUMNS, run_path_metrics)
