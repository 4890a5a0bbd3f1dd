"""The torpedo family's equations: the compiled derivative of eqs. (T1)-(T3) and its linearisation.

The coefficients, presets and the equations' statement are in :mod:`auvsmc.model.torpedo`.
:func:`torpedo_derivative` is scalar float math on tuples (no array, no allocation) so that
numba inlines it into the simulation layer's RK4 loops; :func:`sway_yaw_linear` and
:func:`nomoto` are plain numpy, for design and for tests.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit_inline
from auvsmc.errors import InputError
from auvsmc.model.torpedo import TorpedoCoefficients

__all__ = ["cross_flow", "nomoto", "sway_yaw_linear", "torpedo_derivative", "torpedo_forces"]


@jit_inline
def cross_flow(v_r: float, r: float, coeffs: TorpedoCoefficients) -> tuple[float, float]:
    """Cross-flow drag (Y_cf, N_cf) of eq. (T3) (N, N m) at sway ``v_r`` (m/s), yaw ``r`` (rad/s).

    The end-inclusive rectangle rule of PVS ``crossFlowDrag`` / MSS ``npsauv.m``: ``n`` points
    ``x_i = -L/2 + i L/(n-1)``, each weighted by ``L/(n-1)``. ``x_i`` is computed from ``i``
    (PVS accumulates ``xL += dx``; the two differ by rounding only).
    """
    n = int(coeffs.cf_points)
    dx = coeffs.cf_length / (n - 1)
    y = 0.0
    m = 0.0
    for i in range(n):
        x = -0.5 * coeffs.cf_length + i * dx
        w = v_r + x * r
        q = abs(w) * w * dx
        y -= q
        m -= x * q
    return coeffs.cf_coeff * y, coeffs.cf_coeff * m


@jit_inline
def torpedo_forces(
    u_r: float, v_r: float, r: float, delta: float, coeffs: TorpedoCoefficients
) -> tuple[float, float, float]:
    """The right-hand side (X, Y, N) of eq. (T2): N, N, N m, at the velocity through the water.

    Parameters
    ----------
    u_r, v_r
        Surge and sway relative to the water (m/s).
    r
        Yaw rate (rad/s).
    delta
        Rudder angle actually applied (rad), already limited.
    coeffs
        The coefficients.
    """
    c = coeffs
    speed = math.sqrt(u_r * u_r + v_r * v_r)
    fade = math.exp(-c.damp_decay * speed)  # PVS: linear surge/sway damping vanishes at speed
    rudder_q = (u_r * u_r + c.rudder_sway * v_r * v_r) * delta  # U_d² delta
    y_cf, n_cf = cross_flow(v_r, r, c)
    x = (
        c.thrust
        + c.thrust_slope * speed
        - c.x_uu * u_r * abs(u_r)
        + c.x_vv * v_r * v_r
        + c.x_vr * v_r * r
        + c.x_rr * r * r
        - c.d_u * fade * u_r
        + c.mass * (v_r * r + c.x_g * r * r)  # -C_RB nu_r
        + c.ca_gain * (c.a22 * v_r + c.a26 * r) * r  # -C_A nu_r
        + c.x_dd * rudder_q * delta
        + (c.x_urd * u_r * r + c.x_uvd * u_r * v_r) * delta
    )
    y = (
        c.y_uv * u_r * v_r
        + c.y_ur * u_r * r
        - c.mass * u_r * r
        - c.ca_gain * c.a11 * u_r * r
        - c.d_v * fade * v_r
        + y_cf
        + c.y_delta * rudder_q
    )
    munk = (c.a22 - c.a11) * u_r * v_r + c.a26 * u_r * r  # yaw row of C_A nu_r
    n = (
        c.n_uv * u_r * v_r
        + c.n_ur * u_r * r
        - c.mass * c.x_g * u_r * r
        - c.munk_gain * munk
        - c.d_r * r
        + n_cf
        + c.x_rudder * c.y_delta * rudder_q
    )
    return x, y, n


@jit_inline
def torpedo_derivative(
    x: tuple[float, float, float, float, float, float],
    delta: float,
    current: tuple[float, float],
    coeffs: TorpedoCoefficients,
) -> tuple[float, float, float, float, float, float]:
    """Time derivative of the state, eq. (T1).

    Parameters
    ----------
    x
        ``(u, v, r, x_n, y_e, psi)``: body velocities over ground (m/s, m/s, rad/s), NED
        position (m) and heading (rad).
    delta
        Rudder angle applied (rad); the caller limits it (the servo is not part of the plant).
    current
        ``(V_c, beta_c)``: current speed (m/s) and the direction it flows to (rad, NED).
    coeffs
        The coefficients, thrust included.

    Returns
    -------
    tuple
        ``(u', v', r', x_n', y_e', psi')``.
    """
    u, v, r, _, _, psi = x
    u_c = current[0] * math.cos(current[1] - psi)  # the current in the body frame
    v_c = current[0] * math.sin(current[1] - psi)
    f_x, f_y, f_n = torpedo_forces(u - u_c, v - v_c, r, delta, coeffs)
    c = coeffs
    det = c.m22 * c.m33 - c.m23 * c.m32  # surge decouples from the 2x2 sway-yaw block
    ur_dot = f_x / c.m11
    vr_dot = (c.m33 * f_y - c.m23 * f_n) / det
    r_dot = (c.m22 * f_n - c.m32 * f_y) / det
    # nu' = nu_r' + nu_c': a fixed NED current turns in the body frame at -r
    cos_psi = math.cos(psi)
    sin_psi = math.sin(psi)
    return (
        ur_dot + r * v_c,
        vr_dot - r * u_c,
        r_dot,
        cos_psi * u - sin_psi * v,
        sin_psi * u + cos_psi * v,
        r,
    )


def sway_yaw_linear(
    coeffs: TorpedoCoefficients, speed: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The sway-yaw model linearised about straight running: ``[v, r]' = A [v, r] + b δ``.

    About ``u = U``, ``v = r = δ = 0`` (no current) the cross-flow drag (quadratic) and the
    speed's dependence on ``v`` (second order) drop out; the sway and yaw rows of eq. (T2) give::

        M2 [v, r]' = [[Y_uv U - d_v e^(-kU) ,  Y_ur U - m U - g_A A11 U],
                      [N_uv U - g_M (A22 - A11) U ,  N_ur U - m x_g U - g_M A26 U - d_r]] [v, r]
                     + [Y_d, x_d Y_d] U² δ

    with ``M2 = [[m22, m23], [m32, m33]]``; ``A = M2⁻¹ N``, ``b = M2⁻¹ [Y_d, x_d Y_d] U²``.

    Parameters
    ----------
    coeffs
        The coefficients.
    speed
        Straight-line speed U (m/s).

    Returns
    -------
    (A, b)
        ``A`` (2x2; rows v' in m/s², r' in rad/s², per m/s of v and rad/s of r) and
        ``b`` (2,; m/s² and rad/s² per rad of rudder).
    """
    c = coeffs
    fade = math.exp(-c.damp_decay * abs(speed))
    n_mat = np.array(
        [
            [c.y_uv * speed - c.d_v * fade, (c.y_ur - c.mass - c.ca_gain * c.a11) * speed],
            [
                (c.n_uv - c.munk_gain * (c.a22 - c.a11)) * speed,
                (c.n_ur - c.mass * c.x_g - c.munk_gain * c.a26) * speed - c.d_r,
            ],
        ]
    )
    force = np.array([c.y_delta, c.x_rudder * c.y_delta]) * speed**2
    m2 = np.array([[c.m22, c.m23], [c.m32, c.m33]])
    return np.linalg.solve(m2, n_mat), np.linalg.solve(m2, force)


def nomoto(coeffs: TorpedoCoefficients, speed: float) -> tuple[float, float]:
    """First-order Nomoto gain and time constant ``r/δ = K/(1 + T s)`` at ``speed``.

    From :func:`sway_yaw_linear`, ``r/δ = (b2 s + a21 b1 - a11 b2)/(s² - tr A s + det A)``, the
    second-order Nomoto model ``K (1 + T3 s)/((1 + T1 s)(1 + T2 s))`` (Fossen 2021 eq. 7.46).
    ``K`` is its steady state (s = 0), ``(a21 b1 - a11 b2)/det A``; ``T = T1 + T2 - T3``
    (Fossen eq. 7.52) with ``T1 + T2 = -tr A/det A`` and ``T3 = b2/(a21 b1 - a11 b2)``: the
    first-order model with the same steady state and the same low-frequency phase, equivalently
    the same area ``∫ (1 - r(t)/r_ss) dt`` under the step response. Complex poles are allowed.

    Parameters
    ----------
    coeffs
        The coefficients.
    speed
        Straight-line speed U (m/s).

    Returns
    -------
    (K, T)
        Gain (1/s: rad/s per rad, signed: negative for a port-turning positive rudder) and time
        constant (s).
    """
    a, b = sway_yaw_linear(coeffs, speed)
    det = float(np.linalg.det(a))
    numerator = float(a[1, 0] * b[0] - a[0, 0] * b[1])
    if det == 0.0 or numerator == 0.0:
        raise InputError(f"no Nomoto model at U = {speed}: a pole or the gain is zero")
    gain = numerator / det
    t1_plus_t2 = -float(np.trace(a)) / det
    t3 = float(b[1]) / numerator
    return gain, t1_plus_t2 - t3
