"""Open-loop manoeuvres of the torpedo model, for validation: turning circle and zig-zag.

A fixed-step RK4 (compiled) integrates :func:`~auvsmc.model.torpedo_dynamics.torpedo_derivative`
with a first-order rudder servo ``δ' = (δ_c - δ)/T_δ`` as a seventh state, the command limited
to ``±δ_max`` (so the servo never leaves the limit). The vehicle starts in straight running at
the nominal speed, an equilibrium by the thrust balance, and the rudder is executed at t = 0.

The measures follow the PVS anchor script (``torpedo/pvs_remus_manoeuvres.py`` of the
validation notes, see ``docs/user_guide/torpedo_validation.md``), so the numbers compare:

* turning circle: heading change ``Δψ`` (unwrapped) and the position in the approach frame
  (origin at the execute point, X along the approach heading); the first crossing of
  ``|Δψ| = 90°`` and ``180°``, linearly interpolated between steps, gives the advance (X at
  90°), the transfer (``|Y|`` at 90°) and the tactical diameter (``|Y|`` at 180°); the steady
  yaw rate and speed are means over the last ``steady_window`` seconds;
* zig-zag: rudder ``δ``; when the heading change reaches ``ψ_s`` in the direction of the turn
  (tested at the start of every step, on the step grid) the command reverses. Overshoot =
  extreme heading change beyond ``ψ_s`` between successive reversals; period = time from the
  1st to the 3rd reversal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.errors import InputError
from auvsmc.model.torpedo import TorpedoCoefficients, TorpedoPreset, preset, thrust_for_speed
from auvsmc.model.torpedo_dynamics import torpedo_derivative

__all__ = [
    "Trajectory",
    "TurningCircle",
    "ZigZag",
    "circle_measures",
    "run_open_loop",
    "turning_circle",
    "zigzag",
    "zigzag_measures",
]

FloatArray = NDArray[np.float64]
State7 = tuple[float, float, float, float, float, float, float]


@dataclass(frozen=True)
class Trajectory:
    """A manoeuvre's samples, every step: time (s), ``u, v`` (m/s), ``r`` (rad/s), ``x_n, y_e``
    (m), ``psi`` (rad, unwrapped) and the applied rudder ``delta`` (rad)."""

    t: FloatArray
    u: FloatArray
    v: FloatArray
    r: FloatArray
    x_n: FloatArray
    y_e: FloatArray
    psi: FloatArray
    delta: FloatArray


@dataclass(frozen=True)
class TurningCircle:
    """A turning circle's IMO-style measures (m, rad, rad/s, s) and its trajectory."""

    trajectory: Trajectory
    steady_yaw_rate: float
    steady_speed: float
    steady_drift: float
    advance: float
    transfer: float
    tactical_diameter: float
    time_to_90: float
    time_to_180: float


@dataclass(frozen=True)
class ZigZag:
    """A zig-zag's first and second overshoots (rad), period (s), reversal times (s)."""

    trajectory: Trajectory
    first_overshoot: float
    second_overshoot: float
    period: float
    switch_times: tuple[float, ...]


@jit_inline
def _augmented(
    x: State7,
    command: float,
    current: tuple[float, float],
    coeffs: TorpedoCoefficients,
    t_servo: float,
) -> State7:
    # the plant at the servo's output, and the servo itself (x[6] = applied rudder)
    d = torpedo_derivative((x[0], x[1], x[2], x[3], x[4], x[5]), x[6], current, coeffs)
    return (d[0], d[1], d[2], d[3], d[4], d[5], (command - x[6]) / t_servo)


@jit_inline
def _axpy(a: float, x: State7, y: State7) -> State7:
    return (
        y[0] + a * x[0], y[1] + a * x[1], y[2] + a * x[2], y[3] + a * x[3],
        y[4] + a * x[4], y[5] + a * x[5], y[6] + a * x[6],
    )  # fmt: skip


@jit
def _integrate(
    x0: State7,
    coeffs: TorpedoCoefficients,
    current: tuple[float, float],
    servo: tuple[float, float],
    law: tuple[float, float, float, float],
    h: float,
    n_steps: int,
) -> FloatArray:
    """RK4 over ``n_steps`` steps of ``h`` s. ``servo = (T_δ, δ_max)``; ``law = (δ, ψ_s,
    direction, zigzag)``: a constant command ``δ``, or (``zigzag`` = 1) one reversed when
    ``direction Δψ >= ψ_s``, the direction (+1 heading increasing) reversing with it."""
    out = np.empty((n_steps + 1, 8))
    x = x0
    command, psi_switch, direction, is_zigzag = law
    for k in range(n_steps + 1):
        out[k, 0] = k * h
        for j in range(7):
            out[k, j + 1] = x[j]
        if k == n_steps:
            break
        if is_zigzag > 0.0 and direction * (x[5] - x0[5]) >= psi_switch:
            direction = -direction
            command = -command
        c = min(max(command, -servo[1]), servo[1])
        k1 = _augmented(x, c, current, coeffs, servo[0])
        k2 = _augmented(_axpy(0.5 * h, k1, x), c, current, coeffs, servo[0])
        k3 = _augmented(_axpy(0.5 * h, k2, x), c, current, coeffs, servo[0])
        k4 = _augmented(_axpy(h, k3, x), c, current, coeffs, servo[0])
        x = _axpy(h / 6.0, _axpy(2.0, k2, _axpy(2.0, k3, _axpy(1.0, k4, k1))), x)
    return out


def _resolve(vehicle: str | TorpedoPreset, speed: float | None) -> TorpedoPreset:
    """The preset at ``speed``: a name is built there; a preset's thrust is rebalanced."""
    if isinstance(vehicle, str):
        return preset(vehicle, speed)
    if speed is None or speed == vehicle.speed:
        return vehicle
    coeffs = vehicle.coeffs._replace(thrust=thrust_for_speed(vehicle.coeffs, speed))
    return TorpedoPreset(**{**vehicle.__dict__, "coeffs": coeffs, "speed": speed})


def run_open_loop(
    vehicle: TorpedoPreset,
    law: tuple[float, float, float, float],
    duration: float,
    h: float,
    rudder_limit: float | None = None,
    current: tuple[float, float] = (0.0, 0.0),
) -> Trajectory:
    """Integrate from straight running at ``vehicle.speed`` through the water, heading 0.

    See :func:`_integrate` for ``law``. In a current the start is the same equilibrium in the
    water, so a manoeuvre in a current is the calm one carried by the current.

    Parameters
    ----------
    vehicle
        The preset (its thrust balances ``vehicle.speed``).
    law
        ``(δ (rad), ψ_s (rad), direction (±1), zigzag (0/1))``.
    duration, h
        Length (s) and RK4 step (s).
    rudder_limit
        Rudder limit (rad); None: the preset's.
    current
        ``(V_c (m/s), beta_c (rad))``.
    """
    if not (h > 0.0 and duration > 0.0):
        raise InputError(f"need h > 0 and duration > 0, got h={h}, duration={duration}")
    limit = vehicle.rudder_limit if rudder_limit is None else rudder_limit
    # straight running through the water, heading north: over ground u = U + u_c, v = v_c
    u_c, v_c = current[0] * math.cos(current[1]), current[0] * math.sin(current[1])
    x0 = (vehicle.speed + u_c, v_c, 0.0, 0.0, 0.0, 0.0, 0.0)
    n_steps = round(duration / h)
    servo = (vehicle.servo_time_constant, limit)
    out = _integrate(x0, vehicle.coeffs, current, servo, law, h, n_steps)
    return Trajectory(*(np.ascontiguousarray(out[:, j]) for j in range(8)))


def _first_crossing(f: FloatArray, level: float) -> float | None:
    """Fractional index of the first crossing of ``level`` by ``f`` (linear), or None."""
    idx = np.nonzero((f[:-1] - level) * (f[1:] - level) <= 0.0)[0]
    if idx.size == 0:
        return None
    k = int(idx[0])
    step = f[k + 1] - f[k]
    return k + ((level - f[k]) / step if step != 0.0 else 0.0)


def _at(values: FloatArray, kf: float) -> float:
    k = math.floor(kf)
    a = kf - k
    return float(values[k] * (1.0 - a) + values[min(k + 1, values.size - 1)] * a)


def turning_circle(
    vehicle: str | TorpedoPreset,
    delta: float,
    speed: float | None = None,
    *,
    duration: float = 300.0,
    h: float = 0.02,
    steady_window: float = 60.0,
    rudder_limit: float | None = None,
    current: tuple[float, float] = (0.0, 0.0),
) -> TurningCircle:
    """Turning circle: rudder command ``delta`` held from t = 0, from straight running.

    Parameters
    ----------
    vehicle
        A preset or its name (``"remus100"``, ``"npsauv"``).
    delta
        Rudder command (rad); its sign and the preset's ``rudder_sign`` give the turn's side.
    speed
        Approach speed U (m/s); None: the preset's nominal speed. The thrust balances it.
    duration, h, steady_window
        Length after execute (s), RK4 step (s), averaging window of the steady values (s).
    rudder_limit
        Rudder limit (rad); None: the preset's.
    current
        ``(V_c, beta_c)`` (m/s, rad).

    Returns
    -------
    TurningCircle
        Steady yaw rate (rad/s, signed), speed (m/s), drift ``atan2(v, u)`` (rad); advance,
        transfer, tactical diameter (m), times to 90° and 180° (s); NaN if not reached.
    """
    veh = _resolve(vehicle, speed)
    traj = run_open_loop(veh, (delta, 0.0, 1.0, 0.0), duration, h, rudder_limit, current)
    return circle_measures(traj, steady_window)


def circle_measures(traj: Trajectory, steady_window: float = 60.0) -> TurningCircle:
    """The turning circle's measures of a trajectory that holds the rudder from its start
    (this module's docstring; e.g. a torpedo run with ``autopilot = "fixed-rudder"``)."""
    psi0 = traj.psi[0]
    dx, dy = traj.x_n - traj.x_n[0], traj.y_e - traj.y_e[0]
    along = dx * math.cos(psi0) + dy * math.sin(psi0)
    across = -dx * math.sin(psi0) + dy * math.cos(psi0)
    dpsi = traj.psi - psi0
    side = math.copysign(1.0, dpsi[-1])  # the turn's side, from where the heading went
    found: dict[int, tuple[float, float, float]] = {}
    for angle in (90, 180):
        kf = _first_crossing(side * dpsi, math.radians(angle))
        if kf is not None:
            found[angle] = (_at(traj.t, kf), _at(along, kf), abs(_at(across, kf)))
    nan3 = (math.nan, math.nan, math.nan)
    t90, x90, y90 = found.get(90, nan3)
    t180, _, y180 = found.get(180, nan3)
    steady = traj.t > traj.t[-1] - steady_window
    return TurningCircle(
        trajectory=traj,
        steady_yaw_rate=float(np.mean(traj.r[steady])),
        steady_speed=float(np.mean(np.hypot(traj.u[steady], traj.v[steady]))),
        steady_drift=float(np.mean(np.arctan2(traj.v[steady], traj.u[steady]))),
        advance=x90,
        transfer=y90,
        tactical_diameter=y180,
        time_to_90=t90,
        time_to_180=t180,
    )


def zigzag(
    vehicle: str | TorpedoPreset,
    delta: float,
    psi_switch: float,
    speed: float | None = None,
    *,
    duration: float = 200.0,
    h: float = 0.02,
    rudder_limit: float | None = None,
    current: tuple[float, float] = (0.0, 0.0),
) -> ZigZag:
    """Zig-zag ``delta``/``psi_switch``: first rudder ``delta``, reversed at ``±psi_switch``.

    Parameters
    ----------
    vehicle
        A preset or its name.
    delta
        First rudder command (rad).
    psi_switch
        Heading change that reverses the rudder (rad, > 0).
    speed
        Approach speed U (m/s); None: the preset's nominal speed.
    duration, h
        Length after execute (s), RK4 step (s).
    rudder_limit
        Rudder limit (rad); None: the preset's (a 20°/20° zig-zag of remus100 needs 20°).
    current
        ``(V_c, beta_c)`` (m/s, rad).

    Returns
    -------
    ZigZag
        Overshoots (rad, positive beyond ``psi_switch``; NaN if fewer than 3 reversals), period
        (s, 1st to 3rd reversal), all reversal times (s).
    """
    if not psi_switch > 0.0:
        raise InputError(f"psi_switch must be > 0, got {psi_switch}")
    veh = _resolve(vehicle, speed)
    direction = math.copysign(1.0, delta) * veh.rudder_sign  # +1: the heading first increases
    law = (delta, psi_switch, direction, 1.0)
    traj = run_open_loop(veh, law, duration, h, rudder_limit, current)
    return zigzag_measures(traj, psi_switch, direction)


def zigzag_measures(traj: Trajectory, psi_switch: float, direction: float) -> ZigZag:
    """The zig-zag's overshoots and period of a trajectory (``direction`` +1 if the heading
    first increases), its reversals found again by the loop's rule on the same samples."""
    dpsi = direction * (traj.psi - traj.psi[0])
    switches: list[int] = []
    sense = 1.0
    for k in range(dpsi.size - 1):
        if sense * dpsi[k] >= psi_switch:
            switches.append(k)
            sense = -sense
    overshoot = [math.nan, math.nan]
    for j in range(min(len(switches) - 1, 2)):
        segment = dpsi[switches[j] : switches[j + 1]]
        extreme = segment.max() if j % 2 == 0 else -segment.min()
        overshoot[j] = float(extreme - psi_switch)
    period = float(traj.t[switches[2]] - traj.t[switches[0]]) if len(switches) >= 3 else math.nan
    return ZigZag(
        trajectory=traj,
        first_overshoot=overshoot[0],
        second_overshoot=overshoot[1],
        period=period,
        switch_times=tuple(float(traj.t[k]) for k in switches),
    )
