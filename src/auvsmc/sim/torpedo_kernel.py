"""The torpedo family's compiled closed loop (SPEC §11): one controller sample after another.

Owns :func:`torpedo_loop` and the named tuples it reads (:class:`HeadingLaw`,
:class:`Baselines`, :class:`Guidance`, :class:`TorpedoPlant`, :class:`TorpedoTimes`,
:class:`TorpedoOutputs`), its RK4 step with the rudder servo as a seventh state, the
autopilots' command (the heading law, the two baselines, the validation's manoeuvres) and the
status codes. The packing of a scenario into these inputs, the result and the registration
are :mod:`auvsmc.sim.torpedo_family`'s. One sample ``t_k`` (sample time ``Ts``, SI):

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
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.control.guidance import guidance_step, leg_geometry, reference_model_step, wrap_angle
from auvsmc.control.heading import (
    AutopilotState,
    HeadingNominal,
    IntegralSMCParams,
    MssPIDParams,
    heading_command,
    integral_smc_step,
    pid_heading_step,
)
from auvsmc.model.actuators import servo_rate
from auvsmc.model.torpedo import TorpedoCoefficients
from auvsmc.model.torpedo_dynamics import torpedo_derivative
from auvsmc.sim.kernel import params_tuple
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.rudders import one_rudder
from auvsmc.sim.sample_step import axpy7

__all__ = [
    "AUTOPILOTS",
    "AUTOPILOT_FIXED",
    "AUTOPILOT_ISMC",
    "AUTOPILOT_PID",
    "AUTOPILOT_SMC",
    "AUTOPILOT_ZIGZAG",
    "LOG",
    "STATUS",
    "Baselines",
    "Guidance",
    "HeadingLaw",
    "State7",
    "TorpedoOutputs",
    "TorpedoPlant",
    "TorpedoTimes",
    "autopilot_command",
    "guide",
    "next_reference",
    "rk4_step",
    "torpedo_loop",
]

STATUS_OK, STATUS_SINGULAR, STATUS_DIVERGED, STATUS_NOT_FINITE = 0, 1, 2, 3
STATUS = {0: "ok", 1: "singular", 2: "diverged", 3: "not_finite"}
AUTOPILOT_SMC, AUTOPILOT_ISMC, AUTOPILOT_PID, AUTOPILOT_FIXED, AUTOPILOT_ZIGZAG = 0, 1, 2, 3, 4
AUTOPILOTS = {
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


LOG = ("s", "delta", "delta_act", "saturated", "psi_ref", "psi_d", "r_d", "cross_track", "leg")


@jit_inline
def _derivative7(x: State7, held: float, plant: TorpedoPlant) -> State7:
    # The plant with the rudder: a servo's position is the seventh state.
    tau = plant.time_constant
    delta = x[6] if tau > 0.0 else held
    d = torpedo_derivative((x[0], x[1], x[2], x[3], x[4], x[5]), delta, plant.current, plant.coeffs)
    rate = servo_rate(held, x[6], tau, plant.rate_max) if tau > 0.0 else 0.0
    return (d[0], d[1], d[2], d[3], d[4], d[5], rate)


@jit_inline
def rk4_step(x: State7, held: float, plant: TorpedoPlant, h: float) -> State7:
    k1 = _derivative7(x, held, plant)
    k2 = _derivative7(axpy7(x, 0.5 * h, k1), held, plant)
    k3 = _derivative7(axpy7(x, 0.5 * h, k2), held, plant)
    k4 = _derivative7(axpy7(x, h, k3), held, plant)
    k = (
        k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0],
        k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1],
        k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2],
        k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3],
        k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4],
        k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5],
        k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6],
    )
    return axpy7(x, h / 6.0, k)


@jit_inline
def guide(
    guidance: Guidance, leg: int, north: float, east: float, state: float
) -> tuple[float, float, int]:
    """The guidance law on the active leg at the measured position, then the leg switch:
    ``(psi_target, state', next_leg)`` (:func:`~auvsmc.control.guidance.guidance_step`)."""
    return guidance_step(
        guidance.law,
        guidance.waypoints,
        leg,
        north,
        east,
        guidance.lookahead,
        guidance.gain,
        guidance.switching_radius,
        state,
    )


@jit_inline
def next_reference(
    guidance: Guidance, ref: tuple[float, float, float], psi_target: float, ts: float
) -> tuple[float, float, float]:
    """The reference model's ``(psi_d, r_d, r_d')`` one sample on, towards ``psi_target``."""
    return reference_model_step(
        ref, psi_target, guidance.omega_n, guidance.zeta, guidance.r_max, ts
    )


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
        psi_target, g_rate, next_leg = guide(guidance, leg, north, east, g_state)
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
        ref = next_reference(guidance, ref, psi_target, times.ts)
        for _ in range(times.n_sub):
            x = rk4_step(x, held, plant, h)
        big = max(abs(x[0]), abs(x[1]), abs(x[2]), abs(x[3]), abs(x[4]), abs(c0))
        if not big <= plant.bound:
            return STATUS_NOT_FINITE if math.isnan(big) else STATUS_DIVERGED, k
    return STATUS_OK, n - 1
