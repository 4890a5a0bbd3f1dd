"""Heading sliding-mode control of a one-rudder torpedo AUV (issue #25 §3, SPEC §11).

Owns the heading sliding surfaces, the equivalent control of the two nominal heading models
and the one per-sample entry point :func:`heading_command` that a closed loop calls; and two
published baseline autopilots with their explicit state, transcribed from their sources:
:func:`integral_smc_step` (PythonVehicleSimulator ``integralSMC``) and
:func:`pid_heading_step` (MSS ``SIMremus100.m``, the "PID pole-placement" heading autopilot).

Surfaces, with ``r~ = r - r_d`` and ``psi~ = wrap(psi - psi_d)`` in ``(-pi, pi]``:

* :data:`SURFACE_PLAIN`: ``s = r~ + lam psi~``;
* :data:`SURFACE_INTEGRAL`: ``s = r~ + 2 lam psi~ + lam^2 z``, ``z' = psi~`` (Fossen 2021,
  eq. 16.479).

Both are ``s = r - r_r`` with a reference rate whose derivative is
``r_r' = r_d' - c1 r~ - c2 psi~`` (``c1, c2 = lam, 0`` or ``2 lam, lam^2``), so that
``s' = r' - r_r'``. The command makes the nominal model's yaw acceleration ``r' = r_r' + R(s)``,
hence ``s' = R(s)`` on the exact nominal plant, for any reaching law ``R`` of
:mod:`auvsmc.control.laws` run on its first channel (``R`` is negative-definite there:
``s R(s) < 0`` off the surface). It divides by the scalar input gain of ``r'`` where the
paper's two-rudder controller inverts ``B_n``:

* :data:`NOMINAL_NOMOTO`: ``T r' + r = K delta``, input gain ``K / T``;
* :data:`NOMINAL_SWAY_YAW`: ``[v, r]' = A [v, r] + b delta``, input gain ``b[1]``; only the
  yaw row of ``A`` and ``b`` enters (the surface has no ``v``).

Sign convention: a positive rudder angle must turn the vehicle to starboard (positive input
gain). A zero, negative or non-finite nominal input gain (or ``T <= 0``) is a stop: the command
is NaN (:func:`nominal_gain_ok` tells it before a run). The loop must test
``math.isnan(delta_c)`` *before* it saturates, since ``min(limit, nan)`` is ``limit``.

May import :mod:`auvsmc.control.laws` and the top-level helpers; never the simulation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from auvsmc._jit import jit_inline
from auvsmc.control.laws import Params, law_terms, sgn
from auvsmc.errors import InputError

__all__ = [
    "INTEGRAL_SMC_SOURCE",
    "MSS_PID_SOURCE",
    "NOMINAL_NOMOTO",
    "NOMINAL_SWAY_YAW",
    "SURFACE_INTEGRAL",
    "SURFACE_PLAIN",
    "AutopilotState",
    "HeadingNominal",
    "IntegralSMCParams",
    "MssPIDParams",
    "heading_command",
    "heading_surface",
    "integral_smc_step",
    "nominal_gain_ok",
    "nomoto_command",
    "nomoto_nominal",
    "pid_heading_step",
    "reference_rate_derivative",
    "sway_yaw_command",
    "sway_yaw_nominal",
    "wrap_angle",
]

SURFACE_PLAIN = 0
SURFACE_INTEGRAL = 1
NOMINAL_NOMOTO = 0
NOMINAL_SWAY_YAW = 1

#: Where :class:`IntegralSMCParams` and :func:`integral_smc_step` come from.
INTEGRAL_SMC_SOURCE = (
    "PythonVehicleSimulator (T. I. Fossen), commit c717e073d7a839dcb5956cf20c595132f1fa249a: "
    "lib/control.py integralSMC (lines 89-128), lib/guidance.py refModel3 (lines 19-35), "
    "lib/gnc.py ssa; gains of vehicles/remus100.py lines 211-229 (K_nomoto = 5/20, "
    "T_nomoto = T_yaw = 1 s, wn_d = 0.1, zeta_d = 1, r_max = 5 deg/s, lam = 0.1, "
    "phi_b = 0.1, K_d = 0.5, K_sigma = 0.05), called once per sample (lines 476-499). "
    "Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, eq. 16.479."
)

#: Where :class:`MssPIDParams` and :func:`pid_heading_step` come from.
MSS_PID_SOURCE = (
    "MSS (T. I. Fossen), commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa: "
    "CRAFT/AUV/SIMremus100.m, ControlFlag 1 'PID pole-placement for heading control': "
    "integralSMCheading with K_d = 0.5, K_sigma = 0 (lines 151-153), lambda = 0.1, "
    "phi_b = 0.1 (148-149), K_yaw = 5/20, T_yaw = 1 (139-140), refModel with zeta = 1, "
    "wn = 0.1, r_max = 5 deg/s (141-143, 253-254), rudder saturated to 20 deg (108, 250); "
    "GNC/integralSMCheading.m (lines 54-73), GNC/refModel.m (lines 24-43), "
    "LIBRARY/kinematics/ssa.m."
)


class HeadingNominal(NamedTuple):
    """The controller's nominal heading model (never the plant): see :func:`nomoto_nominal`
    and :func:`sway_yaw_nominal`."""

    #: :data:`NOMINAL_NOMOTO` or :data:`NOMINAL_SWAY_YAW`.
    kind: int
    #: Nomoto gain K (1/s) and time constant T (s) (0 for the sway-yaw model).
    gain: float
    time_constant: float
    #: Yaw row of the sway-yaw model: ``r' = a_rv v + a_rr r + b_r delta`` (0 for Nomoto).
    a_rv: float
    a_rr: float
    b_r: float


def nomoto_nominal(gain: float, time_constant: float) -> HeadingNominal:
    """The first-order Nomoto model ``T r' + r = K delta`` (K in 1/s, T in s), unchecked:
    a non-positive K or T gives a NaN command in the loop."""
    return HeadingNominal(NOMINAL_NOMOTO, float(gain), float(time_constant), 0.0, 0.0, 0.0)


def sway_yaw_nominal(a: ArrayLike, b: ArrayLike) -> HeadingNominal:
    """The linear sway-yaw model ``[v, r]' = A [v, r] + b delta`` (A 2x2 in 1/s, b in
    (m/s^2, 1/s^2) per rad); its yaw row is kept. Unchecked signs, as :func:`nomoto_nominal`."""
    a_arr, b_arr = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a_arr.shape != (2, 2) or b_arr.shape != (2,):
        raise InputError(f"sway-yaw model: A must be 2x2, b of 2; got {a_arr.shape}, {b_arr.shape}")
    return HeadingNominal(
        NOMINAL_SWAY_YAW, 0.0, 0.0, float(a_arr[1, 0]), float(a_arr[1, 1]), float(b_arr[1])
    )


@jit_inline
def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to ``(-pi, pi]`` (rad)."""
    w = (angle + math.pi) % (2.0 * math.pi) - math.pi
    return math.pi if w == -math.pi else w


@jit_inline
def heading_surface(
    kind: int, r: float, psi: float, r_d: float, psi_d: float, lam: float, z: float
) -> float:
    """The heading sliding variable (rad/s).

    Parameters
    ----------
    kind : int
        :data:`SURFACE_PLAIN` (``s = r~ + lam psi~``) or :data:`SURFACE_INTEGRAL`
        (``s = r~ + 2 lam psi~ + lam^2 z``, Fossen 2021 eq. 16.479); NaN otherwise.
    r, psi : float
        Measured yaw rate (rad/s) and heading (rad).
    r_d, psi_d : float
        Desired yaw rate (rad/s) and heading (rad).
    lam : float
        Surface slope (1/s, > 0).
    z : float
        ``∫ psi~ dt`` (rad s), the integral surface's state (ignored by the plain one).
    """
    e_psi = wrap_angle(psi - psi_d)
    if kind == SURFACE_PLAIN:
        return (r - r_d) + lam * e_psi
    if kind == SURFACE_INTEGRAL:
        return (r - r_d) + 2.0 * lam * e_psi + lam * lam * z
    return math.nan


@jit_inline
def reference_rate_derivative(
    kind: int, r: float, psi: float, r_d: float, psi_d: float, r_d_dot: float, lam: float
) -> float:
    """``r_r'`` (rad/s^2): the yaw acceleration for which ``s' = 0``, so ``s' = r' - r_r'``.

    ``r_d' - lam r~`` (plain surface) or ``r_d' - 2 lam r~ - lam^2 psi~`` (integral surface,
    Fossen 2021 eq. 16.479); NaN for an unknown ``kind``. Arguments as
    :func:`heading_surface`, with the desired yaw acceleration ``r_d_dot`` (rad/s^2).
    """
    e_r = r - r_d
    if kind == SURFACE_PLAIN:
        return r_d_dot - lam * e_r
    if kind == SURFACE_INTEGRAL:
        return r_d_dot - 2.0 * lam * e_r - lam * lam * wrap_angle(psi - psi_d)
    return math.nan


@jit_inline
def nomoto_command(gain: float, time_constant: float, r: float, accel: float) -> float:
    """Rudder angle (rad) for the yaw acceleration ``accel`` on ``T r' + r = K delta``:
    ``delta = (T accel + r) / K``; NaN unless ``K > 0`` and ``T > 0``."""
    if not (gain > 0.0 and time_constant > 0.0):
        return math.nan
    return (time_constant * accel + r) / gain


@jit_inline
def sway_yaw_command(
    a_rv: float, a_rr: float, b_r: float, v: float, r: float, accel: float
) -> float:
    """Rudder angle (rad) for the yaw acceleration ``accel`` on ``r' = a_rv v + a_rr r + b_r
    delta``: ``delta = (accel - a_rv v - a_rr r) / b_r``; NaN unless ``b_r > 0``."""
    if not b_r > 0.0:
        return math.nan
    return (accel - a_rv * v - a_rr * r) / b_r


@jit_inline
def nominal_gain_ok(nominal: HeadingNominal) -> bool:
    """Whether the nominal model can be inverted (positive input gain; T > 0 for Nomoto)."""
    if nominal.kind == NOMINAL_NOMOTO:
        return nominal.gain > 0.0 and nominal.time_constant > 0.0
    if nominal.kind == NOMINAL_SWAY_YAW:
        return nominal.b_r > 0.0
    return False


@jit_inline
def _equivalent_command(nominal: HeadingNominal, v: float, r: float, accel: float) -> float:
    if nominal.kind == NOMINAL_NOMOTO:
        return nomoto_command(nominal.gain, nominal.time_constant, r, accel)
    if nominal.kind == NOMINAL_SWAY_YAW:
        return sway_yaw_command(nominal.a_rv, nominal.a_rr, nominal.b_r, v, r, accel)
    return math.nan


@jit_inline
def heading_command(
    surface: int,
    lam: float,
    law: int,
    p: Params,
    nominal: HeadingNominal,
    measured: tuple[float, float, float],
    ref: tuple[float, float, float],
    state: tuple[float, float],
) -> tuple[float, float, float, float]:
    """One sample of the heading sliding-mode controller: ``(s, delta_c, c0', z')``.

    ``delta_c`` makes ``r' = r_r' + R(s)`` on the nominal model, so ``s' = R(s)`` there.

    Parameters
    ----------
    surface : int
        :data:`SURFACE_PLAIN` or :data:`SURFACE_INTEGRAL`.
    lam : float
        Surface slope (1/s).
    law : int
        Reaching-law id (``LAW_*`` of :mod:`auvsmc.control.laws`), run on its first channel
        with the second surface and state held at 0.
    p : tuple of 12 float
        The law's padded parameters.
    nominal : HeadingNominal
        The controller's model.
    measured : (float, float, float)
        ``(v, r, psi)``: sway velocity (m/s; read by the sway-yaw model only), yaw rate
        (rad/s), heading (rad).
    ref : (float, float, float)
        ``(psi_d, r_d, r_d')`` (rad, rad/s, rad/s^2).
    state : (float, float)
        ``(z, c0)``: ``∫ psi~ dt`` (rad s) and the law's first state entry (e.g. K-hat_1).

    Returns
    -------
    (s, delta_c, c0_rate, z_rate) : tuple of float
        The surface (rad/s), the rudder command (rad; NaN when the nominal input gain is not
        positive, or for an unknown id), the law's state rate, and ``z' = psi~`` (rad; 0 for
        the plain surface). The caller integrates ``c0`` and ``z``.
    """
    v, r, psi = measured
    psi_d, r_d, r_d_dot = ref
    z, c0 = state
    s = heading_surface(surface, r, psi, r_d, psi_d, lam, z)
    reach, _, c0_rate, _ = law_terms(law, s, 0.0, c0, 0.0, p)
    accel = reference_rate_derivative(surface, r, psi, r_d, psi_d, r_d_dot, lam) + reach
    delta_c = _equivalent_command(nominal, v, r, accel)
    z_rate = wrap_angle(psi - psi_d) if surface == SURFACE_INTEGRAL else 0.0
    return s, delta_c, c0_rate, z_rate


# --------------------------------------------------------------------------------------------
# Baselines: published heading autopilots, transcribed with their explicit state.
# --------------------------------------------------------------------------------------------


class AutopilotState(NamedTuple):
    """A baseline autopilot's state between samples: integral and reference model.

    Build it (and the parameter tuples) outside compiled code: numba does not apply a
    NamedTuple's defaults, so ``AutopilotState()`` inside a kernel fails to type.
    """

    #: ``∫ ssa(psi - psi_d) dt`` (rad s), forward Euler.
    e_int: float = 0.0
    #: Reference model: desired heading (rad), rate (rad/s), acceleration (rad/s^2).
    psi_d: float = 0.0
    r_d: float = 0.0
    a_d: float = 0.0


class IntegralSMCParams(NamedTuple):
    """PythonVehicleSimulator ``integralSMC`` as ``remus100.py`` uses it (published defaults;
    :data:`INTEGRAL_SMC_SOURCE`). No rudder limit: PVS limits the rudder in the actuator."""

    #: Nomoto gain K = r_max / delta_max = 5/20 (1/s) and time constant T = T_yaw (s).
    gain: float = 5.0 / 20.0
    time_constant: float = 1.0
    #: Surface slope (1/s) and boundary-layer thickness (rad/s).
    lam: float = 0.1
    phi_b: float = 0.1
    #: "PID" gain on sigma (1/s) and switching gain (rad/s^2).
    k_d: float = 0.5
    k_sigma: float = 0.05
    #: Reference model: natural frequency (rad/s), damping, rate limit (rad/s).
    wn_d: float = 0.1
    zeta_d: float = 1.0
    r_max: float = 5.0 * math.pi / 180.0

    @property
    def source(self) -> str:
        """The citation of the code and the gains."""
        return INTEGRAL_SMC_SOURCE


class MssPIDParams(NamedTuple):
    """The heading autopilot of MSS ``SIMremus100.m``, ControlFlag 1 ("PID pole-placement"):
    ``integralSMCheading`` with ``K_sigma = 0`` (published defaults; :data:`MSS_PID_SOURCE`).

    With ``K_sigma = 0`` it is a PID with acceleration feedforward,
    ``delta = (T a_d + r_d - Kd' e_r - Kp' e_psi - Ki' z) / K`` with ``Kd' = 2 lam T + K_d``,
    ``Kp' = lam^2 T + 2 lam (1 + K_d)``, ``Ki' = lam^2 (1 + K_d)``: 2.8, 1.24, 0.06 rad/rad
    (per s, -, per s) after division by K = 0.25.
    """

    gain: float = 5.0 / 20.0
    time_constant: float = 1.0
    lam: float = 0.1
    phi_b: float = 0.1
    k_d: float = 0.5
    k_sigma: float = 0.0
    wn_d: float = 0.1
    zeta_d: float = 1.0
    r_max: float = 5.0 * math.pi / 180.0
    #: Rudder limit (rad), applied to the command (SIMremus100.m line 250).
    delta_max: float = 20.0 * math.pi / 180.0

    @property
    def source(self) -> str:
        """The citation of the code and the gains."""
        return MSS_PID_SOURCE


@jit_inline
def _ssa(angle: float) -> float:
    # Smallest signed angle of PVS lib/gnc.py and MSS ssa.m: [-pi, pi).
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@jit_inline
def _fossen_ismc(
    gains: tuple[float, float, float, float, float, float],
    e_psi: float,
    e_r: float,
    st: AutopilotState,
) -> float:
    # Fossen (2021) eq. 16.479 as PVS control.py lines 111-123 and MSS integralSMCheading.m
    # lines 58-70: gains = (K, T, lam, phi_b, K_d, K_sigma), e_psi already wrapped.
    k, t, lam, phi_b, k_d, k_sigma = gains
    r_r_dot = st.a_d - 2.0 * lam * e_r - lam**2 * e_psi
    r_r = st.r_d - 2.0 * lam * e_psi - lam**2 * st.e_int
    sigma = e_r + 2.0 * lam * e_psi + lam**2 * st.e_int
    switch = sgn(sigma) if abs(sigma / phi_b) > 1.0 else sigma / phi_b
    return (t * r_r_dot + r_r - k_d * sigma - k_sigma * switch) / k


@jit_inline
def _reference_model(
    st: AutopilotState, jerk: float, r_max: float, h: float
) -> tuple[float, float, float]:
    # Forward Euler of the third-order reference model, then |r_d| <= r_max (PVS refModel3,
    # MSS refModel.m lines 37-43).
    r_d = st.r_d + h * st.a_d
    if r_d > r_max:
        r_d = r_max
    elif r_d < -r_max:
        r_d = -r_max
    return st.psi_d + h * st.r_d, r_d, st.a_d + h * jerk


@jit_inline
def integral_smc_step(
    params: IntegralSMCParams, st: AutopilotState, psi: float, r: float, psi_ref: float, h: float
) -> tuple[float, AutopilotState]:
    """One sample of PythonVehicleSimulator's ``integralSMC`` heading autopilot.

    As ``remus100.depthHeadingAutopilot`` calls it: ``e_x = psi - psi_d``, ``e_v = r - r_d``
    with the state before the update; then ``e_int += h ssa(e_x)`` and the reference model
    ``refModel3`` (jerk ``wn^3 (psi_ref - psi_d) - (2 zeta + 1) (wn^2 r_d + wn a_d)``, no angle
    wrap) advance by one forward-Euler step.

    Parameters
    ----------
    params : IntegralSMCParams
        Gains (published defaults).
    st : AutopilotState
        State at ``t_k``.
    psi, r : float
        Measured heading (rad, any multiple of 2 pi) and yaw rate (rad/s) at ``t_k``.
    psi_ref : float
        Commanded heading (rad), the reference model's input.
    h : float
        Sample time (s).

    Returns
    -------
    (delta, state) : (float, AutopilotState)
        Unsaturated rudder command (rad) at ``t_k`` and the state at ``t_{k+1}``.
    """
    p = params
    e_psi = _ssa(psi - st.psi_d)
    gains = (p.gain, p.time_constant, p.lam, p.phi_b, p.k_d, p.k_sigma)
    delta = _fossen_ismc(gains, e_psi, r - st.r_d, st)
    wn, c = p.wn_d, 2.0 * p.zeta_d + 1.0
    jerk = wn**3 * (psi_ref - st.psi_d) - c * wn**2 * st.r_d - c * wn * st.a_d
    psi_d, r_d, a_d = _reference_model(st, jerk, p.r_max, h)
    return delta, AutopilotState(st.e_int + h * e_psi, psi_d, r_d, a_d)


@jit_inline
def pid_heading_step(
    params: MssPIDParams, st: AutopilotState, psi: float, r: float, psi_ref: float, h: float
) -> tuple[float, AutopilotState]:
    """One sample of the MSS ``SIMremus100.m`` heading autopilot (ControlFlag 1, "PID").

    Lines 248-254 of the script: ``integralSMCheading`` (its persistent ``psi_int`` is
    ``st.e_int``), the command saturated to ``delta_max``, then ``refModel`` with the angle
    wrap (jerk ``-wn^3 ssa(psi_d - psi_ref) - (2 zeta + 1) (wn^2 r_d + wn a_d)``).
    Arguments and returns as :func:`integral_smc_step`; the command is saturated.
    """
    p = params
    e_psi = _ssa(psi - st.psi_d)
    gains = (p.gain, p.time_constant, p.lam, p.phi_b, p.k_d, p.k_sigma)
    delta = _fossen_ismc(gains, e_psi, r - st.r_d, st)
    delta = min(max(delta, -p.delta_max), p.delta_max)  # MSS sat.m
    wn, c = p.wn_d, 2.0 * p.zeta_d + 1.0
    jerk = -(wn**3) * _ssa(st.psi_d - psi_ref) - c * wn**2 * st.r_d - c * wn * st.a_d
    psi_d, r_d, a_d = _reference_model(st, jerk, p.r_max, h)
    return delta, AutopilotState(st.e_int + h * e_psi, psi_d, r_d, a_d)
