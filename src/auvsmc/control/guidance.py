"""Waypoint guidance for one-rudder torpedo AUVs (SPEC §11), compiled scalar kernels.

Owns the straight-line path geometry (path-tangential angle, along- and cross-track errors of
the active leg), the leg switching, the three line-of-sight heading laws in Fossen's forms
(LOS, integral LOS, adaptive LOS) with their integrator states, and the third-order heading
reference model that turns the guidance command into ``(psi_d, r_d, r_d')`` for the heading
controller. The forms are those of MSS (Fossen, github.com/cybergalactic/MSS): ``GNC/LOSchi.m``,
``GNC/ILOSpsi.m``, ``GNC/ALOSpsi.m`` and ``GNC/refModel.m``.

Every function takes and returns plain floats, ints and tuples (the waypoint table is a float64
array of shape ``(n, 2)``, ``[north, east]`` in m): the simulation layer calls them once per
controller sample inside its compiled loop, and nothing here allocates.

Legs and the end of the path. Leg ``k`` (``0 <= k <= n - 2``) runs from ``waypoints[k]`` to
``waypoints[k + 1]``. Leg ``n - 1`` is the extension beyond the last waypoint along the last
leg's bearing (MSS continues "with last bearing" to a point 1e10 m ahead): a vehicle on it
keeps a straight course, and :func:`path_complete` is true. :func:`active_leg` never goes past
it.

One controller sample, in MSS's order (``ILOSpsi.m`` lines 101-122)::

    psi_ref, rate = guidance_heading(law, wp, k, x, y, lookahead, gain, state)  # leg k
    k = active_leg(wp, k, x, y, switching_radius)      # switch after the law, as MSS
    state = state + h * rate                           # forward Euler at the sample time
    psi_d, r_d, a_d = reference_model_step((psi_d, r_d, a_d), psi_ref, omega_n, zeta, r_max, h)

MSS evaluates the law with the geometry of the leg that was active when the sample began (the
switch, tested on the same ``x_e``, takes effect from the next sample); :func:`guidance_step`
does these first two lines in this order.

The smoothing filter. SPEC §11 feeds the LOS command to the third-order reference model
(``GNC/refModel.m``), which gives ``r_d'`` too. MSS's own path-following examples instead run
``GNC/LOSobserver.m`` after ALOS/ILOS (``CRAFT/AUV/SIMremus100.m`` lines 282-283) and keep
``refModel`` for heading steps (line 253); :func:`los_observer_step` is that observer, for
comparison with MSS runs.

Angles. Errors and commands are wrapped to ``(-pi, pi]`` by :func:`wrap_angle` (MSS's ``ssa``
maps to ``[-pi, pi)``; the two differ only at exactly ``+-pi``). The reference model's own
``psi_d`` is *not* wrapped, as in MSS: it moves continuously (the error to the target is
wrapped, so it turns the short way round), and a controller that differentiates or compares it
with an unwrapped heading sees no 2 pi jumps.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit_inline

__all__ = [
    "GUIDANCE_ALOS",
    "GUIDANCE_ILOS",
    "GUIDANCE_LAW_IDS",
    "GUIDANCE_LOS",
    "active_leg",
    "alos_heading",
    "guidance_heading",
    "guidance_step",
    "ilos_heading",
    "leg_geometry",
    "los_heading",
    "los_observer_step",
    "path_complete",
    "reference_model_jerk",
    "reference_model_step",
    "wrap_angle",
]

#: Proportional LOS (``GNC/LOSchi.m``): no state.
GUIDANCE_LOS = 0
#: Integral LOS (``GNC/ILOSpsi.m``, Børhaug et al. 2008): state ``y_int`` (m s).
GUIDANCE_ILOS = 1
#: Adaptive LOS (``GNC/ALOSpsi.m``, Fossen 2023): state ``beta_hat`` (rad), the crab angle.
GUIDANCE_ALOS = 2
#: The file name of each law -> its id (``GuidanceSpec.law`` in :mod:`auvsmc.model.paths`).
GUIDANCE_LAW_IDS = {"los": GUIDANCE_LOS, "ilos": GUIDANCE_ILOS, "alos": GUIDANCE_ALOS}

_TWO_PI = 2.0 * math.pi


@jit_inline
def wrap_angle(angle: float) -> float:
    """``angle`` mapped to ``(-pi, pi]`` (rad): ``wrap_angle(pi) = wrap_angle(-pi) = pi``.

    Parameters
    ----------
    angle : float
        Any angle (rad).

    Returns
    -------
    float
        ``angle - 2 pi ceil((angle - pi) / (2 pi))``, in ``(-pi, pi]``.
    """
    w = angle - _TWO_PI * math.ceil((angle - math.pi) / _TWO_PI)
    # Rounding of the product can leave w one ulp outside the interval.
    if w > math.pi:
        w -= _TWO_PI
    elif w <= -math.pi:
        w += _TWO_PI
    return w


@jit_inline
def path_complete(waypoints: NDArray[np.float64], k: int) -> bool:
    """True when leg ``k`` is the extension beyond the last waypoint (``k >= n - 1``)."""
    return k >= waypoints.shape[0] - 1


@jit_inline
def leg_geometry(
    waypoints: NDArray[np.float64], k: int, x: float, y: float
) -> tuple[float, float, float, float]:
    """Path-tangential angle, along- and cross-track errors of leg ``k`` at ``(x, y)``.

    As in ``GNC/ILOSpsi.m`` lines 90-109 (Fossen 2021, Ch. 12)::

        pi_h = atan2(y_{k+1} - y_k, x_{k+1} - x_k)
        x_e  =  (x - x_k) cos(pi_h) + (y - y_k) sin(pi_h)
        y_e  = -(x - x_k) sin(pi_h) + (y - y_k) cos(pi_h)

    ``y_e > 0`` when the vehicle is to starboard of the leg (east of a leg heading north).

    Parameters
    ----------
    waypoints : ndarray, shape (n, 2)
        ``[north, east]`` of each waypoint (m), ``n >= 2``.
    k : int
        The leg, ``0 <= k <= n - 1``; ``n - 1`` is the extension beyond the last waypoint
        along the last leg's bearing.
    x, y : float
        North and east position of the vehicle (m).

    Returns
    -------
    pi_h : float
        Path-tangential angle (rad, from north, clockwise), in ``(-pi, pi]``.
    x_e : float
        Along-track distance from ``waypoints[k]`` (m).
    y_e : float
        Cross-track error (m).
    length : float
        Length of the leg (m); ``inf`` for the extension.
    """
    n = waypoints.shape[0]
    if k < n - 1:
        xk, yk = waypoints[k, 0], waypoints[k, 1]
        dx, dy = waypoints[k + 1, 0] - xk, waypoints[k + 1, 1] - yk
        length = math.sqrt(dx * dx + dy * dy)
    else:
        xk, yk = waypoints[n - 1, 0], waypoints[n - 1, 1]
        dx, dy = xk - waypoints[n - 2, 0], yk - waypoints[n - 2, 1]
        length = math.inf
    pi_h = math.atan2(dy, dx)
    c, s = math.cos(pi_h), math.sin(pi_h)
    x_e = (x - xk) * c + (y - yk) * s
    y_e = -(x - xk) * s + (y - yk) * c
    return pi_h, x_e, y_e, length


@jit_inline
def active_leg(
    waypoints: NDArray[np.float64], k: int, x: float, y: float, switching_radius: float
) -> int:
    """The leg after this sample: ``k + 1`` when the along-track distance left is small.

    MSS's rule (``GNC/ILOSpsi.m`` lines 109-115, the same in ``LOSchi.m`` and ``ALOSpsi.m``):
    switch when ``length - x_e < R_switch`` (strictly), at most one leg per sample. The
    last real leg switches to the extension (``n - 1``), which never switches.

    Parameters
    ----------
    waypoints : ndarray, shape (n, 2)
        ``[north, east]`` of each waypoint (m).
    k : int
        The active leg.
    x, y : float
        North and east position (m).
    switching_radius : float
        ``R_switch`` (m, > 0).

    Returns
    -------
    int
        The new active leg, ``k`` or ``k + 1``, never more than ``n - 1``.
    """
    if k >= waypoints.shape[0] - 1:
        return k
    _, x_e, _, length = leg_geometry(waypoints, k, x, y)
    if length - x_e < switching_radius:
        return k + 1
    return k


@jit_inline
def los_heading(pi_h: float, y_e: float, lookahead: float) -> float:
    """Proportional LOS: ``psi_d = pi_h - atan(y_e / Delta)`` (rad, wrapped).

    ``GNC/LOSchi.m`` line 104 (there for the course; here for the heading).

    Parameters
    ----------
    pi_h : float
        Path-tangential angle (rad).
    y_e : float
        Cross-track error (m).
    lookahead : float
        Lookahead distance ``Delta`` (m, > 0).
    """
    return wrap_angle(pi_h - math.atan(y_e / lookahead))


@jit_inline
def ilos_heading(
    pi_h: float, y_e: float, y_int: float, lookahead: float, kappa: float
) -> tuple[float, float]:
    """Integral LOS: ``(psi_d, y_int')``, Børhaug et al. (2008); ``GNC/ILOSpsi.m`` 118-122.

    ``psi_d = pi_h - atan((y_e + kappa y_int) / Delta)`` and
    ``y_int' = Delta y_e / (Delta^2 + (y_e + kappa y_int)^2)``,
    which MSS integrates by forward Euler at the sample time.

    Parameters
    ----------
    pi_h, y_e : float
        Path-tangential angle (rad) and cross-track error (m).
    y_int : float
        The integral state (m s).
    lookahead : float
        ``Delta`` (m, > 0).
    kappa : float
        Integral gain (1/s, >= 0); ``Ki = kappa / Delta``.
    """
    z = y_e + kappa * y_int
    psi_d = wrap_angle(pi_h - math.atan(z / lookahead))
    return psi_d, lookahead * y_e / (lookahead * lookahead + z * z)


@jit_inline
def alos_heading(
    pi_h: float, y_e: float, beta_hat: float, lookahead: float, gamma: float
) -> tuple[float, float]:
    """Adaptive LOS: ``(psi_d, beta_hat')``, Fossen (2023); ``GNC/ALOSpsi.m`` 127-133.

    ``psi_d = pi_h - beta_hat - atan(y_e / Delta)`` and
    ``beta_hat' = gamma Delta y_e / sqrt(Delta^2 + y_e^2)``: ``beta_hat`` estimates the crab
    angle; MSS integrates it by forward Euler at the sample time.

    Parameters
    ----------
    pi_h, y_e : float
        Path-tangential angle (rad) and cross-track error (m).
    beta_hat : float
        Crab-angle estimate (rad).
    lookahead : float
        ``Delta`` (m, > 0).
    gamma : float
        Adaptation gain (1/(m s), >= 0).
    """
    psi_d = wrap_angle(pi_h - beta_hat - math.atan(y_e / lookahead))
    return psi_d, gamma * lookahead * y_e / math.sqrt(lookahead * lookahead + y_e * y_e)


@jit_inline
def guidance_heading(
    law: int,
    waypoints: NDArray[np.float64],
    k: int,
    x: float,
    y: float,
    lookahead: float,
    gain: float,
    state: float,
) -> tuple[float, float]:
    """The commanded heading of law ``law`` on leg ``k``: ``(psi_ref, state')``.

    Parameters
    ----------
    law : int
        :data:`GUIDANCE_LOS`, :data:`GUIDANCE_ILOS` or :data:`GUIDANCE_ALOS`; any other id
        gives NaN.
    waypoints : ndarray, shape (n, 2)
        ``[north, east]`` (m).
    k : int
        The active leg (before this sample's switch, as MSS).
    x, y : float
        North and east position (m).
    lookahead : float
        ``Delta`` (m, > 0).
    gain : float
        ``kappa`` (ILOS) or ``gamma`` (ALOS); unused by LOS.
    state : float
        ``y_int`` (ILOS) or ``beta_hat`` (ALOS); unused by LOS (its rate is 0).

    Returns
    -------
    psi_ref : float
        Commanded heading (rad, in ``(-pi, pi]``).
    rate : float
        Time derivative of ``state``.
    """
    pi_h, _, y_e, _ = leg_geometry(waypoints, k, x, y)
    if law == GUIDANCE_LOS:
        return los_heading(pi_h, y_e, lookahead), 0.0
    if law == GUIDANCE_ILOS:
        return ilos_heading(pi_h, y_e, state, lookahead, gain)
    if law == GUIDANCE_ALOS:
        return alos_heading(pi_h, y_e, state, lookahead, gain)
    return math.nan, math.nan


@jit_inline
def guidance_step(
    law: int,
    waypoints: NDArray[np.float64],
    k: int,
    x: float,
    y: float,
    lookahead: float,
    gain: float,
    switching_radius: float,
    state: float,
) -> tuple[float, float, int]:
    """One guidance sample in MSS's order: ``(psi_ref, state', k_next)``.

    The law on leg ``k`` (:func:`guidance_heading`), then the switch (:func:`active_leg`);
    the caller integrates ``state += h state'``.
    """
    psi_ref, rate = guidance_heading(law, waypoints, k, x, y, lookahead, gain, state)
    return psi_ref, rate, active_leg(waypoints, k, x, y, switching_radius)


@jit_inline
def reference_model_jerk(
    psi_d: float, r_d: float, a_d: float, psi_target: float, omega_n: float, zeta: float
) -> float:
    """``r_d''`` of the third-order reference model (rad/s^3), Fossen (2021), eq. (12.10).

    ``psi_d / psi_target = omega_n^3 / ((s + omega_n)(s^2 + 2 zeta omega_n s + omega_n^2))``::

        r_d'' = -omega_n^3 e - (2 zeta + 1) omega_n^2 r_d - (2 zeta + 1) omega_n a_d,
        e = wrap_angle(psi_d - psi_target)

    as ``GNC/refModel.m`` lines 24-33 (with ``eulerAngle = 1``).
    """
    e = wrap_angle(psi_d - psi_target)
    c = 2.0 * zeta + 1.0
    return -(omega_n**3) * e - c * omega_n * omega_n * r_d - c * omega_n * a_d


@jit_inline
def reference_model_step(
    state: tuple[float, float, float],
    psi_target: float,
    omega_n: float,
    zeta: float,
    r_max: float,
    h: float,
) -> tuple[float, float, float]:
    """The reference model one sample on: ``(psi_d, r_d, r_d')`` at ``t + h``.

    Forward Euler at the sample time, then ``|r_d| <= r_max``, exactly as ``GNC/refModel.m``
    lines 35-43 (called so in ``CRAFT/AUV/SIMremus100.m`` line 253)::

        psi_d += h r_d;  r_d += h a_d;  a_d += h r_d''(old state);  r_d = sat(r_d, r_max)

    Only ``r_d`` is limited (``a_d`` is not, as in MSS); ``psi_d`` is not wrapped.

    Parameters
    ----------
    state : tuple of 3 floats
        ``(psi_d, r_d, a_d)``: desired heading (rad), yaw rate (rad/s), yaw acceleration
        (rad/s^2) at ``t``.
    psi_target : float
        The commanded heading (rad), e.g. the LOS output.
    omega_n : float
        Natural frequency (rad/s, > 0).
    zeta : float
        Relative damping (1, > 0).
    r_max : float
        Largest desired yaw rate (rad/s, > 0).
    h : float
        Sample time (s); forward Euler is stable for ``h omega_n`` well below 1.

    Returns
    -------
    tuple of 3 floats
        ``(psi_d, r_d, a_d)`` at ``t + h``.
    """
    psi_d, r_d, a_d = state
    jerk = reference_model_jerk(psi_d, r_d, a_d, psi_target, omega_n, zeta)
    psi_d = psi_d + h * r_d
    r_d = r_d + h * a_d
    a_d = a_d + h * jerk
    if abs(r_d) > r_max:
        r_d = math.copysign(r_max, r_d)
    return psi_d, r_d, a_d


@jit_inline
def los_observer_step(
    state: tuple[float, float], psi_ref: float, k_f: float, r_max: float, h: float
) -> tuple[float, float]:
    """MSS's LOS observer one sample on, then ``|r_d| <= r_max``: ``(psi_d, r_d)`` at ``t + h``.

    The alternative to :func:`reference_model_step` that MSS itself runs after ALOS/ILOS in
    its path-following examples (``CRAFT/AUV/SIMremus100.m`` lines 282-283, ``CRAFT/USV/
    SIMotter.m`` 162-167), transcribed from ``GNC/LOSobserver.m`` lines 49-67::

        T_f = 1 / (K_f + 2 sqrt(K_f) + 1);  xi = psi_d - r_d
        psi_d' = psi_d + h (r_d + K_f wrap(psi_ref - psi_d))
        xi' = exp(-h / T_f) xi + (1 - exp(-h / T_f)) psi_d;  r_d' = psi_d' - xi'

    Note, as found in MSS: the "rate" is the output of ``T_f s / (T_f s + 1)`` applied to
    ``psi_d``, i.e. ``T_f`` times a filtered derivative, not a rate in rad/s; and it gives no
    ``r_d'`` (MSS passes the yaw ``a_d`` left at its initial 0).

    Parameters
    ----------
    state : tuple of 2 floats
        ``(psi_d, r_d)`` at ``t`` (rad, and MSS's rate estimate).
    psi_ref : float
        The LOS command (rad).
    k_f : float
        Observer gain (1/s, > 0; MSS: 0.5 for the REMUS 100, ``SIMremus100.m`` line 170).
    r_max : float
        Limit of ``|r_d|`` (``SIMremus100.m`` line 283: ``r_d = sat(r_d, r_max)``).
    h : float
        Sample time (s).
    """
    psi_d, r_d = state
    t_f = 1.0 / (k_f + 2.0 * math.sqrt(k_f) + 1.0)
    xi = psi_d - r_d
    psi_next = psi_d + h * (r_d + k_f * wrap_angle(psi_ref - psi_d))
    phi = math.exp(-h / t_f)
    xi = phi * xi + (1.0 - phi) * psi_d
    r_next = psi_next - xi
    if abs(r_next) > r_max:
        r_next = math.copysign(r_max, r_next)
    return psi_next, r_next
