"""The 3-DOF horizontal-plane torpedo AUV (family "torpedo", issue #25 §1): coefficients, presets.

This module owns the *numbers*: the coefficient tuple of the general 3-DOF form, Lamb's
added-mass factors, the two presets (``remus100``, ``npsauv``) with their sources, and the
thrust balance. The equations that use them (the derivative, the linearisation, Nomoto) are in
:mod:`auvsmc.model.torpedo_dynamics`.

States ``nu = [u, v, r]`` (m/s, m/s, rad/s), ``eta = [x_n, y_e, psi]`` (m, m, rad); NED, psi
positive clockwise seen from above. With ``nu_r = nu - nu_c`` the velocity through the water,

    M nu_r' + C_RB(nu_r) nu_r + C_A(nu_r) nu_r + D(nu_r) nu_r + d_cf(nu_r) = tau_rudder + tau_prop,
    nu' = nu_r' + nu_c',     eta' = R(psi) nu,                                            (T1)

for a constant irrotational current (Fossen 2021, Property 10.1: the rigid-body terms may then
be written in ``nu_r``; PVS ``remus100.dynamics`` integrates exactly ``nu' = nu_c' + M^-1(...)``).
The general form covers both presets (every term below is one field of
:class:`TorpedoCoefficients`; ``U_r = |(u_r, v_r)|``, ``U_d² = u_r² + s_v v_r²``)::

    X = T + T_U U_r - X_uu u_r|u_r| + X_vv v_r² + X_vr v_r r + X_rr r² - d_u e^(-k U_r) u_r
        + m (v_r r + x_g r²) + g_A (A22 v_r + A26 r) r
        + X_dd U_d² δ² + X_urd u_r r δ + X_uvd u_r v_r δ
    Y = Y_uv u_r v_r + Y_ur u_r r - m u_r r - g_A A11 u_r r - d_v e^(-k U_r) v_r + Y_cf + Y_d U_d² δ
    N = N_uv u_r v_r + N_ur u_r r - m x_g u_r r - g_M ((A22 - A11) u_r v_r + A26 u_r r) - d_r r
        + N_cf + x_d Y_d U_d² δ                                                            (T2)

``g_A`` scales the added-mass Coriolis terms of surge and sway, ``g_M`` the yaw row of ``C_A``
(the Munk moment). The cross-flow drag is the strip sum::

    Y_cf = -c_cf Σ_i w_i|w_i| Δx,  N_cf = -c_cf Σ_i x_i w_i|w_i| Δx,  w_i = v_r + x_i r,
    x_i = -L/2 + i Δx,  Δx = L/(n - 1),  i = 0..n-1                                     (T3)

an end-inclusive rectangle rule, as PVS ``gnc.crossFlowDrag`` (n = 21, its effective length is
21/20 L) and MSS ``npsauv.m`` (n = 11) compute it; it is kept rather than the exact integral so
that the presets reproduce their sources.

Sources (commits read): PythonVehicleSimulator (PVS) c717e073d7a839dcb5956cf20c595132f1fa249a,
``vehicles/remus100.py`` and ``lib/gnc.py``; MSS 736a3d128ccd5ecb3736eba231bbf046de7bdafa,
``CRAFT/AUV/models/remus100.m``, ``npsauv.m``, ``LIBRARY/modeling/imlay61.m``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from auvsmc.errors import InputError

__all__ = [
    "NPS_U",
    "PRESETS",
    "REMUS_U",
    "TorpedoCoefficients",
    "TorpedoPreset",
    "hoerner_cd",
    "lamb_k_factors",
    "npsauv",
    "preset",
    "remus100",
    "surge_resistance",
    "thrust_for_speed",
]

#: PVS's straight-line speed at its 1525 rpm (``main.py`` line 68), m/s: the remus100 default.
REMUS_U = 2.5536455584568474
#: NPS AUV II at 1300 rpm (``SIMnpsauv.m`` line 79): u = 0.012 n_p, m/s.
NPS_U = 0.012 * 1300.0 / 60.0 * 2.0 * math.pi

# Hoerner's 2-D cross-flow drag of a section against B/(2T) (PVS gnc.py lines 189-198).
_HOERNER_B2T = (
    0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
    0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031,
)  # fmt: skip
_HOERNER_CD = (
    1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
    0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593,
)  # fmt: skip


class TorpedoCoefficients(NamedTuple):
    """The coefficients of eqs. (T1)-(T3), SI units; a tuple of floats, read by compiled code."""

    m11: float  #: surge mass m - X_u' (kg)
    m22: float  #: sway mass m - Y_v' (kg)
    m23: float  #: sway-yaw mass m x_g - Y_r' (kg m)
    m32: float  #: yaw-sway mass m x_g - N_v' (kg m)
    m33: float  #: yaw inertia I_z - N_r' (kg m²)
    mass: float  #: rigid-body mass m in C_RB (kg)
    x_g: float  #: centre of gravity ahead of the origin (m)
    a11: float  #: added mass A11 = -X_u' (kg), for C_A
    a22: float  #: added mass A22 = -Y_v' (kg), for C_A
    a26: float  #: added mass A26 = -Y_r' (kg m), for C_A
    ca_gain: float  #: g_A: 1 keeps C_A's surge and sway terms, 0 drops them
    munk_gain: float  #: g_M: 1 keeps C_A's yaw row (the Munk moment), 0 drops it
    d_u: float  #: linear surge damping (N s/m)
    d_v: float  #: linear sway damping (N s/m)
    d_r: float  #: linear yaw damping (N m s)
    damp_decay: float  #: k of e^(-k U_r) on d_u, d_v (s/m)
    x_uu: float  #: surge drag X_uu (N s²/m²)
    x_vv: float  #: X_vv (N s²/m²)
    x_vr: float  #: X_vr (N s²/m / rad)
    x_rr: float  #: X_rr (N s² / rad²)
    y_uv: float  #: Y_uv, linear sway derivative per unit surge (N s²/m²)
    y_ur: float  #: Y_ur (N s²/m / rad)
    n_uv: float  #: N_uv (N s²/m)
    n_ur: float  #: N_ur (N m s² / m / rad)
    cf_coeff: float  #: c_cf = ½ rho Cd_2D h (N s²/m⁴)
    cf_length: float  #: hull length spanned by the strips (m)
    cf_points: float  #: n, number of strip points (a whole number)
    y_delta: float  #: rudder sway force Y_d (N s²/m² / rad)
    x_rudder: float  #: rudder arm x_d, N_d = x_d Y_d (m)
    x_dd: float  #: rudder drag X_dd (N s²/m² / rad²)
    x_urd: float  #: X_urd (N s²/m / rad²)
    x_uvd: float  #: X_uvd (N s²/m² / rad)
    rudder_sway: float  #: s_v: 1 if the rudder sees u_r² + v_r², 0 if u_r² only
    thrust: float  #: propeller thrust T (N), from :func:`thrust_for_speed`
    thrust_slope: float  #: T_U, thrust change per speed (N s/m); 0 = constant thrust


@dataclass(frozen=True)
class TorpedoPreset:
    """A vehicle: its coefficients (thrust balanced at ``speed``) and what the simulation needs.

    Attributes
    ----------
    name
        The preset's name (a key of :data:`PRESETS`).
    coeffs
        The coefficients, ``thrust`` balancing the surge resistance at ``speed``.
    length, rho
        Hull length (m) and water density (kg/m³).
    speed
        Nominal straight-line speed U (m/s).
    rudder_limit
        Rudder deflection limit (rad).
    servo_time_constant
        First-order rudder servo time constant (s).
    rudder_sign
        +1 if a positive rudder turns to starboard (r > 0), -1 if to port.
    sources
        Citations: paper, file, lines, commit.
    notes
        Modelling choices that differ from, or are not fixed by, the sources.
    """

    name: str
    coeffs: TorpedoCoefficients
    length: float
    rho: float
    speed: float
    rudder_limit: float
    servo_time_constant: float
    rudder_sign: float
    sources: tuple[str, ...]
    notes: tuple[str, ...] = ()


def lamb_k_factors(a: float, b: float) -> tuple[float, float, float]:
    """Lamb's added-mass factors of a prolate spheroid (Imlay 1961; PVS remus100.py 167-178).

    Parameters
    ----------
    a, b
        Semi-axes (m), ``a > b > 0`` (``a`` along the axis of revolution).

    Returns
    -------
    (k1, k2, k_prime)
        Axial, transverse and rotational factors: ``A11 = k1 m``, ``A22 = k2 m``,
        ``A66 = k' I_z`` with ``m`` and ``I_z`` the displaced fluid's mass and inertia.
    """
    if not a > b > 0.0:
        raise InputError(f"lamb_k_factors needs a > b > 0, got a={a}, b={b}")
    e = math.sqrt(1.0 - (b / a) ** 2)
    log = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e**2) / e**3 * (0.5 * log - e)
    beta0 = 1.0 / e**2 - (1.0 - e**2) / (2.0 * e**3) * log
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    k_prime = (
        e**4 * (beta0 - alpha0) / ((2.0 - e**2) * (2.0 * e**2 - (2.0 - e**2) * (beta0 - alpha0)))
    )
    return k1, k2, k_prime


def hoerner_cd(beam: float, draft: float) -> float:
    """Hoerner's 2-D cross-flow drag coefficient, interpolated in B/(2T) as PVS ``Hoerner``."""
    return float(np.interp(beam / (2.0 * draft), _HOERNER_B2T, _HOERNER_CD))


def surge_resistance(coeffs: TorpedoCoefficients, speed: float) -> float:
    """Surge resistance on a straight line at ``speed`` (N): drag plus linear damping, eq. (T2)."""
    damping = coeffs.d_u * math.exp(-coeffs.damp_decay * abs(speed)) * speed
    return coeffs.x_uu * speed * abs(speed) + damping


def thrust_for_speed(coeffs: TorpedoCoefficients, speed: float) -> float:
    """The thrust field ``T`` that makes ``speed`` the straight-line equilibrium.

    On a straight line (``v = r = delta = 0``, no current) eq. (T2) reduces to
    ``T + T_U U = X_uu U|U| + d_u e^(-k U) U``; the returned ``T`` solves it. With
    ``thrust_slope = 0`` (the contract's constant thrust) it is the resistance itself.

    Parameters
    ----------
    coeffs
        The coefficients (their ``thrust`` is ignored).
    speed
        Straight-line speed U (m/s).

    Returns
    -------
    float
        Thrust ``T`` (N).
    """
    if not math.isfinite(speed):
        raise InputError(f"thrust_for_speed needs a finite speed, got {speed}")
    return surge_resistance(coeffs, speed) - coeffs.thrust_slope * abs(speed)


def _balanced(coeffs: TorpedoCoefficients, speed: float) -> TorpedoCoefficients:
    return coeffs._replace(thrust=thrust_for_speed(coeffs, speed))


_PVS = "PythonVehicleSimulator c717e073d7a839dcb5956cf20c595132f1fa249a"
_MSS = "MSS 736a3d128ccd5ecb3736eba231bbf046de7bdafa"


def _pvs_propeller_slope(coeffs: TorpedoCoefficients, rho: float, speed: float) -> float:
    """dT/dU of PVS's Wageningen B3-0.718 thrust at the rpm that balances ``speed`` (N s/m).

    PVS remus100.py 283-319: ``(1 - t) X_prop = a n² + b n U`` at fixed ``n`` (rev/s), with
    ``a = (1 - t) rho D⁴ KT_0`` and ``b = (1 - t) rho D⁴ (KT_max - KT_0)/Ja_max 0.944/D``: the
    thrust is affine in U, of slope ``b n``; ``n`` solves ``a n² + b n U = resistance(U)``.
    """
    d_prop, t_prop, ja_max, kt_0, kt_max = 0.14, 0.1, 0.6632, 0.4566, 0.1798
    a = (1.0 - t_prop) * rho * d_prop**4 * kt_0
    b = (1.0 - t_prop) * rho * d_prop**4 * (kt_max - kt_0) / ja_max * 0.944 / d_prop
    resistance = surge_resistance(coeffs, speed)
    n = (-b * speed + math.sqrt((b * speed) ** 2 + 4.0 * a * resistance)) / (2.0 * a)
    return b * n


def remus100(
    speed: float = REMUS_U,
    *,
    added_mass_coriolis: bool = False,
    propeller: Literal["constant", "pvs"] = "constant",
) -> TorpedoPreset:
    """REMUS 100, the spheroid model of PVS ``vehicles/remus100.py`` (Fossen 2021 §8.4.2), 3-DOF.

    Parameters
    ----------
    speed
        Nominal straight-line speed U (m/s); the default is PVS's at 1525 rpm.
    added_mass_coriolis
        False (PVS, lines 332-336): ``C_A``'s horizontal block is zeroed, the Munk moment with
        it; True keeps the whole ``C_A`` (g_A = g_M = 1), course-unstable without more damping.
    propeller
        "constant" (the contract): a constant thrust; "pvs": PVS's thrust law at fixed rpm,
        affine in the speed (:func:`_pvs_propeller_slope`), to separate that difference.

    Returns
    -------
    TorpedoPreset
        Rudder limit 15 deg (PVS line 125; MSS remus100.m uses 20 deg), servo 0.1 s (line 128).
        Sign: +delta gives r > 0, a starboard turn (Prestero 2001 and NPS use the opposite).
    """
    rho, length, diam = 1026.0, 1.6, 0.19  # lines 83, 110-111
    a, b = length / 2.0, diam / 2.0  # lines 139-140
    mass = (
        4.0 / 3.0 * math.pi * rho * a * b**2
    )  # line 151: 31.03 kg (the docstring's 31.9 is MSS's)
    i_z = mass / 5.0 * (a**2 + b**2)  # line 154; z_g = 0.02 m leaves I_z unchanged
    k1, k2, k_prime = lamb_k_factors(a, b)
    a11, a22, a66 = k1 * mass, k2 * mass, k_prime * i_z  # lines 175-178
    m11, m22, m33 = mass + a11, mass + a22, i_z + a66
    area = 0.7 * length * diam  # lines 144-148: S and CD_0 of forceLiftDrag, alpha = 0
    x_uu = 0.5 * rho * area * (0.42 * math.pi * b**2 / area)
    y_delta = -0.5 * rho * (2.0 * 0.00665) * 0.5  # lines 190-194, 367: -½ rho A_r CL_delta_r
    coeffs = TorpedoCoefficients(
        m11=m11, m22=m22, m23=0.0, m32=0.0, m33=m33, mass=mass, x_g=0.0,
        a11=a11, a22=a22, a26=0.0,
        ca_gain=float(added_mass_coriolis), munk_gain=float(added_mass_coriolis),
        # lines 202-208, 338-350: T_surge = T_sway = 20 s, T_yaw = 1 s; D11, D22 fade as e^(-3 U_r)
        d_u=m11 / 20.0, d_v=m22 / 20.0, d_r=m33 / 1.0, damp_decay=3.0,
        # forceLiftDrag's drag is ½ rho S CD_0 U_r² along -u: U_r² = u² + v² (w = 0, u > 0)
        x_uu=x_uu, x_vv=-x_uu, x_vr=0.0, x_rr=0.0,
        y_uv=0.0, y_ur=0.0, n_uv=0.0, n_ur=0.0,
        # line 353 crossFlowDrag(L, diam, diam): T = diam, Hoerner at B/2T = 0.5, rho = 1026
        cf_coeff=0.5 * 1026.0 * diam * hoerner_cd(diam, diam), cf_length=length, cf_points=21.0,
        y_delta=y_delta, x_rudder=-a, x_dd=y_delta, x_urd=0.0, x_uvd=0.0, rudder_sway=1.0,
        thrust=0.0, thrust_slope=0.0,
    )  # fmt: skip
    if propeller == "pvs":
        coeffs = coeffs._replace(thrust_slope=_pvs_propeller_slope(coeffs, rho, speed))
    elif propeller != "constant":
        raise InputError(f"propeller must be 'constant' or 'pvs', got {propeller!r}")
    return TorpedoPreset(
        name="remus100",
        coeffs=_balanced(coeffs, speed),
        length=length,
        rho=rho,
        speed=speed,
        rudder_limit=math.radians(15.0),
        servo_time_constant=0.1,
        rudder_sign=1.0,
        sources=(
            "Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, §8.4.2",
            f"{_PVS}: src/python_vehicle_simulator/vehicles/remus100.py, lib/gnc.py",
            f"{_MSS}: CRAFT/AUV/models/remus100.m (rudder limit 20 deg, line 109)",
        ),
        notes=(
            "horizontal plane only: w = p = q = 0, phi = theta = 0 (no z_g roll coupling)",
            "C_A horizontal block zeroed as in PVS (no Munk moment)" if not added_mass_coriolis
            else "full C_A (Munk moment kept), unlike PVS",
            "constant thrust" if propeller == "constant" else "PVS thrust law, affine in U",
        ),
    )  # fmt: skip


def npsauv(speed: float = NPS_U) -> TorpedoPreset:
    """NPS AUV II, yaw plane of MSS ``npsauv.m`` (Healey & Lienard 1993), SNAME primes to SI.

    Primes scale with ``r_k = ½ rho L^k`` (lines 117-125): forces ``Y_v u v`` carry ``r2``,
    ``Y_r u r`` and ``N_v u v`` carry ``r3``, ``N_r u r`` ``r4``; the added masses
    ``-r3 Y_v'``, ``-r4 Y_r'``, ``-r4 N_v'``, ``-r5 N_r'`` (lines 167-173). The hydrodynamic
    derivatives include the added-mass Coriolis terms, so g_A = g_M = 0. The propeller law
    ``r2 u² Cd0 (|p| p - 1)``, ``p = 0.012 n_p / u`` (lines 177-185), is a constant thrust
    ``r2 Cd0 (0.012 n_p)²`` minus the drag ``r2 Cd0 u²``: the constant thrust reproduces it.

    Parameters
    ----------
    speed
        Nominal straight-line speed U (m/s); default 1300 rpm of ``SIMnpsauv.m`` (1.634 m/s).

    Returns
    -------
    TorpedoPreset
        One rudder, limit 20 deg (lines 94-97), servo 0.1 s. Sign: +delta gives r < 0, a port
        turn (``N_dr' < 0``), opposite to remus100.
    """
    rho, length = 1025.0, 5.3  # lines 106-113
    mass, i_z, x_g = 53400.0 / 9.81, 13587.0, 0.0
    r2, r3, r4, r5 = (0.5 * rho * length**k for k in (2, 3, 4, 5))
    xudot, yvdot, yrdot, nvdot, nrdot = -7.6e-3, -5.5e-2, 1.2e-3, 1.2e-3, -3.4e-3
    ydr, ndr = 2.7e-2, -1.3e-2
    coeffs = TorpedoCoefficients(
        m11=mass - r3 * xudot, m22=mass - r3 * yvdot, m23=mass * x_g - r4 * yrdot,
        m32=mass * x_g - r4 * nvdot, m33=i_z - r5 * nrdot, mass=mass, x_g=x_g,
        a11=-r3 * xudot, a22=-r3 * yvdot, a26=-r4 * yrdot, ca_gain=0.0, munk_gain=0.0,
        d_u=0.0, d_v=0.0, d_r=0.0, damp_decay=0.0,
        # lines 127-131, 186-190: Xvv, Xvr, Xrr; the drag r2 Cd0 u², Cd0 = 0.00385
        x_uu=r2 * 0.00385, x_vv=r2 * 5.3e-2, x_vr=r3 * 2.0e-2, x_rr=r4 * 4.0e-3,
        # lines 134-137, 154-157: Yv, Yr, Nv, Nr
        y_uv=r2 * -1.0e-1, y_ur=r3 * 3.0e-2, n_uv=r3 * -7.4e-3, n_ur=r4 * -1.6e-2,
        # lines 218-236: Cdy = 0.5, constant height Hx = 0.53 m, 11 points over [-L/2, L/2]
        cf_coeff=0.5 * rho * 0.5 * 0.53, cf_length=length, cf_points=11.0,
        # lines 194, 201: Ydr r2 u² delta, Ndr r3 u² delta -> arm L Ndr/Ydr = -2.55 m
        y_delta=r2 * ydr, x_rudder=length * ndr / ydr, x_dd=r2 * -1.0e-2,
        x_urd=r3 * -1.0e-3, x_uvd=r2 * 1.7e-3, rudder_sway=0.0,
        thrust=0.0, thrust_slope=0.0,
    )  # fmt: skip
    return TorpedoPreset(
        name="npsauv",
        coeffs=_balanced(coeffs, speed),
        length=length,
        rho=rho,
        speed=speed,
        rudder_limit=math.radians(20.0),
        servo_time_constant=0.1,
        rudder_sign=-1.0,
        sources=(
            "Healey & Lienard (1993), IEEE J. Oceanic Eng. 18(3), 327-339",
            f"{_MSS}: CRAFT/AUV/models/npsauv.m (lines 94-236), CRAFT/AUV/SIMnpsauv.m",
        ),
        notes=(
            "restricted to the horizontal plane: w = p = q = 0, phi = theta = 0 (Y_p, N_p dropped)",
            "cross-flow |w| w instead of MSS's w³/(|w| + 1e-6)",
        ),
    )


#: Preset name -> builder (each takes the nominal speed U in m/s as first argument).
PRESETS: dict[str, Callable[..., TorpedoPreset]] = {"remus100": remus100, "npsauv": npsauv}


def preset(name: str, speed: float | None = None) -> TorpedoPreset:
    """The preset ``name`` (a key of :data:`PRESETS`) at ``speed`` (m/s; None: its default)."""
    if name not in PRESETS:
        raise InputError(f"unknown torpedo preset {name!r}; known: {sorted(PRESETS)}")
    return PRESETS[name]() if speed is None else PRESETS[name](speed)
