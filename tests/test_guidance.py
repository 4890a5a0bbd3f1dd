"""Waypoint guidance (SPEC §11): geometry, LOS/ILOS/ALOS, the reference model, paths, metrics.

The laws are checked three ways: closed forms (a point on the leg, LOS at ``y_e = Delta``,
the steady cross-track offset of plain LOS under a cross current, the equilibria of ILOS and
ALOS), a compiled closed loop with a kinematic vehicle, and an independent line-by-line
transcription of the MSS sources (``GNC/ILOSpsi.m``, ``GNC/ALOSpsi.m``, ``GNC/LOSchi.m``,
``GNC/refModel.m``, ``LIBRARY/.../ssa.m``) written below, to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
import pydantic
import pytest

from auvsmc._jit import interpreted, jit
from auvsmc.control.guidance import (
    GUIDANCE_ALOS,
    GUIDANCE_ILOS,
    GUIDANCE_LAW_IDS,
    GUIDANCE_LOS,
    active_leg,
    alos_heading,
    guidance_heading,
    guidance_step,
    ilos_heading,
    leg_geometry,
    los_heading,
    los_observer_step,
    path_complete,
    reference_model_step,
    wrap_angle,
)
from auvsmc.errors import InputError
from auvsmc.model.paths import (
    MSS_REMUS100_WAYPOINTS,
    GuidanceSpec,
    circle,
    lawnmower,
    straight_legs,
)
from auvsmc.sim.path_metrics import path_metrics, replay_legs

#: The horizontal waypoints of MSS ``CRAFT/USV/SIMotter.m`` lines 69-70 (before it adds
#: intermediate points): 90-degree corners both ways.
OTTER = np.array(
    [[0, 0], [0, 200], [150, 200], [150, -50], [-100, -50], [-100, 250], [200, 250]], dtype=float
)
NORTH_LEG = np.array([[0.0, 0.0], [1e5, 0.0]])


# --- an independent transcription of MSS --------------------------------------------------


def mss_ssa(angle: float) -> float:
    """``LIBRARY/.../ssa.m`` line 26: ``mod(angle + pi, 2*pi) - pi`` (MATLAB mod = Python %)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


class MssLos:
    """``GNC/LOSchi.m`` / ``ILOSpsi.m`` / ``ALOSpsi.m``, line by line (MSS HEAD 736a3d1).

    The persistent variables are attributes; ``law`` picks the last lines (LOSchi 104,
    ILOSpsi 118-122, ALOSpsi 127-133). MATLAB's 1-based ``k`` is kept; ``k_before`` is the
    value at entry (the leg whose geometry the law uses).
    """

    def __init__(self, law: str, wpt_x, wpt_y, Delta_h, gain, R_switch) -> None:
        self.law, self.x, self.y = law, list(wpt_x), list(wpt_y)
        self.Delta_h, self.gain, self.R_switch = Delta_h, gain, R_switch
        # Initialization (ILOSpsi 69-87)
        self.y_int = 0.0  # ILOS
        self.beta_hat = 0.0  # ALOS
        self.k = 1
        self.xk, self.yk = self.x[0], self.y[0]

    def __call__(self, x: float, y: float, h: float) -> float:
        self.k_before = self.k
        wx, wy, k = self.x, self.y, self.k
        n = len(wx)
        if k < n:  # lines 90-99
            xk_next, yk_next = wx[k], wy[k]  # wpt.pos.x(k+1)
        else:
            bearing = math.atan2(wy[n - 1] - wy[n - 2], wx[n - 1] - wx[n - 2])
            R = 1e10
            xk_next = wx[n - 1] + R * math.cos(bearing)
            yk_next = wy[n - 1] + R * math.sin(bearing)
        pi_h = math.atan2(yk_next - self.yk, xk_next - self.xk)  # line 102
        x_e = (x - self.xk) * math.cos(pi_h) + (y - self.yk) * math.sin(pi_h)
        y_e = -(x - self.xk) * math.sin(pi_h) + (y - self.yk) * math.cos(pi_h)
        d = math.sqrt((xk_next - self.xk) ** 2 + (yk_next - self.yk) ** 2)  # line 109
        if (d - x_e < self.R_switch) and (k < n):
            self.k = k + 1
            self.xk, self.yk = xk_next, yk_next
        D = self.Delta_h
        if self.law == "los":  # LOSchi line 104
            return pi_h - math.atan(y_e / D)
        if self.law == "ilos":  # ILOSpsi lines 118-122
            kappa = self.gain
            Kp = 1 / D
            psi_ref = pi_h - math.atan(Kp * (y_e + kappa * self.y_int))
            self.y_int = self.y_int + h * D * y_e / (D**2 + (y_e + kappa * self.y_int) ** 2)
            return psi_ref
        gamma_h = self.gain  # ALOSpsi lines 127-133
        psi_ref = pi_h - self.beta_hat - math.atan(y_e / D)
        self.beta_hat = self.beta_hat + h * gamma_h * D * y_e / math.sqrt(D**2 + y_e**2)
        return psi_ref


def mss_ref_model(x_d, v_d, a_d, x_ref, v_max, zeta_d, w_d, h):
    """``GNC/refModel.m`` lines 24-43 with ``eulerAngle = 1``."""
    e_x = mss_ssa(x_d - x_ref)
    a_d_dot = -(w_d**3) * e_x - (2 * zeta_d + 1) * w_d**2 * v_d - (2 * zeta_d + 1) * w_d * a_d
    x_d = x_d + h * v_d
    v_d = v_d + h * a_d
    a_d = a_d + h * a_d_dot
    if abs(v_d) > v_max:
        v_d = math.copysign(1.0, v_d) * v_max
    return x_d, v_d, a_d


def mss_los_observer(LOSangle, LOSrate, LOScommand, h, K_f):
    """``GNC/LOSobserver.m`` lines 49-67."""
    T_f = 1 / (K_f + 2 * math.sqrt(K_f) + 1)
    LOSangle_k = LOSangle
    xi = LOSangle_k - LOSrate
    LOSangle = LOSangle_k + h * (LOSrate + K_f * mss_ssa(LOScommand - LOSangle_k))
    PHI = math.exp(-h / T_f)
    xi = PHI * xi + (1 - PHI) * LOSangle_k
    LOSrate = LOSangle - xi
    return LOSangle, LOSrate


# --- a compiled closed loop: a kinematic vehicle that turns instantly to psi_ref ----------


@jit
def _kinematic(law, wp, lookahead, gain, r_switch, speed, vc_x, vc_y, h, n_steps):
    x, y = np.zeros(n_steps + 1), np.zeros(n_steps + 1)
    psi_log, y_e_log, state_log = np.empty(n_steps), np.empty(n_steps), np.empty(n_steps)
    leg_log = np.empty(n_steps, dtype=np.int64)
    k, state = 0, 0.0
    for i in range(n_steps):
        _, _, y_e, _ = leg_geometry(wp, k, x[i], y[i])
        psi, rate, k_next = guidance_step(law, wp, k, x[i], y[i], lookahead, gain, r_switch, state)
        psi_log[i], y_e_log[i], state_log[i], leg_log[i] = psi, y_e, state, k
        state += h * rate
        k = k_next
        x[i + 1] = x[i] + h * (speed * math.cos(psi) + vc_x)
        y[i + 1] = y[i] + h * (speed * math.sin(psi) + vc_y)
    return x[:-1], y[:-1], psi_log, y_e_log, state_log, leg_log


# --- geometry ------------------------------------------------------------------------------


def test_wrap_angle_interval_and_ends() -> None:
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi, abs=1e-15)
    assert wrap_angle(-3 * math.pi) == pytest.approx(math.pi, abs=1e-15)
    assert wrap_angle(0.0) == 0.0
    assert wrap_angle(2 * math.pi + 0.1) == pytest.approx(0.1, abs=1e-15)
    for a in np.random.default_rng(0).uniform(-50, 50, 500):
        w = wrap_angle(float(a))
        assert -math.pi < w <= math.pi
        assert math.cos(w) == pytest.approx(math.cos(a), abs=1e-12)
        assert math.sin(w) == pytest.approx(math.sin(a), abs=1e-12)
        assert w == pytest.approx(mss_ssa(float(a)), abs=1e-12)  # away from +-pi


def test_point_on_leg_and_lateral_offset_sign() -> None:
    # A leg heading north-east; MSS's sign: y_e > 0 to starboard (right of the direction).
    wp = np.array([[10.0, 20.0], [40.0, 50.0]])
    pi_h = math.pi / 4
    for s in (0.0, 7.0, 42.426):
        x, y = 10 + s * math.cos(pi_h), 20 + s * math.sin(pi_h)
        p, x_e, y_e, length = leg_geometry(wp, 0, x, y)
        assert p == pytest.approx(pi_h)
        assert x_e == pytest.approx(s)
        assert y_e == pytest.approx(0.0, abs=1e-12)
        assert length == pytest.approx(30 * math.sqrt(2))
        d = 3.0  # starboard = bearing pi_h + 90 deg
        xs, ys = x + d * math.cos(pi_h + math.pi / 2), y + d * math.sin(pi_h + math.pi / 2)
        assert leg_geometry(wp, 0, xs, ys)[2] == pytest.approx(d)
        assert leg_geometry(wp, 0, 2 * x - xs, 2 * y - ys)[2] == pytest.approx(-d)
    # A north leg: 5 m east of it is +5 (starboard), and LOS steers back to port.
    assert leg_geometry(NORTH_LEG, 0, 100.0, 5.0)[2] == 5.0
    assert los_heading(0.0, 5.0, 20.0) < 0.0


def test_los_heading_at_y_e_equal_lookahead() -> None:
    for pi_h in (0.0, 1.0, -2.5):
        assert los_heading(pi_h, 7.0, 7.0) == pytest.approx(wrap_angle(pi_h - math.pi / 4))
    assert los_heading(3.0, -7.0, 7.0) == pytest.approx(wrap_angle(3.0 + math.pi / 4))
    assert -math.pi < los_heading(3.0, -7.0, 7.0) <= math.pi


def test_leg_switch_at_the_radius_and_the_end_of_the_path() -> None:
    wp = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 50.0]])
    r = 5.0
    assert active_leg(wp, 0, 95.0, 0.0, r) == 0  # 100 - 95 = R: not below it
    assert active_leg(wp, 0, 95.0 + 1e-9, 0.0, r) == 1
    assert active_leg(wp, 0, 95.0 + 1e-9, 30.0, r) == 1  # along-track, not distance
    assert active_leg(wp, 0, 200.0, 0.0, r) == 1  # one leg per sample
    assert active_leg(wp, 1, 100.0, 44.0, r) == 1
    assert active_leg(wp, 1, 100.0, 46.0, r) == 2  # the last waypoint: to the extension
    assert not path_complete(wp, 1) and path_complete(wp, 2)
    assert active_leg(wp, 2, 100.0, 1e6, r) == 2  # the extension never switches
    pi_h, x_e, y_e, length = leg_geometry(wp, 2, 103.0, 60.0)  # along the last bearing
    assert (pi_h, x_e, y_e, length) == pytest.approx((math.pi / 2, 10.0, -3.0, math.inf))


# --- the laws against MSS -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("law", "gain"), [("los", 0.0), ("ilos", 0.05), ("alos", 0.001), ("ilos", 0.0)]
)
def test_laws_match_an_mss_transcription(law: str, gain: float) -> None:
    h, lookahead, r_switch = 0.5, 10.0, 5.0
    x, y, psi, _, state, leg = _kinematic(
        GUIDANCE_LAW_IDS[law], OTTER, lookahead, gain, r_switch, 1.5, 0.2, -0.25, h, 3000
    )
    assert leg[-1] == len(OTTER) - 1  # the whole path, corners and the end, is exercised
    mss = MssLos(law, OTTER[:, 0], OTTER[:, 1], lookahead, gain, r_switch)
    for i in range(x.size):
        if law == "ilos":
            assert state[i] == pytest.approx(mss.y_int, abs=1e-12, rel=1e-12)
        elif law == "alos":
            assert state[i] == pytest.approx(mss.beta_hat, abs=1e-12)
        psi_mss = mss(float(x[i]), float(y[i]), h)
        assert leg[i] == mss.k_before - 1
        assert abs(wrap_angle(psi[i] - psi_mss)) < 1e-12


def test_reference_model_matches_refmodel_m() -> None:
    rng = np.random.default_rng(1)
    state = mss = (0.3, 0.0, 0.0)
    targets = rng.uniform(-math.pi, math.pi, 8)
    for i in range(4000):
        target = float(targets[i // 500])
        state = reference_model_step(state, target, 0.1, 1.0, math.radians(5.0), 0.05)
        mss = mss_ref_model(*mss, target, math.radians(5.0), 1.0, 0.1, 0.05)
        np.testing.assert_allclose(state, mss, rtol=1e-12, atol=1e-12)


def test_los_observer_matches_losobserver_m() -> None:
    rng = np.random.default_rng(2)
    state = mss = (0.2, 0.0)
    r_max = math.radians(5.0)
    commands = rng.uniform(-math.pi, math.pi, 10)
    for i in range(3000):
        command = float(commands[i // 300])
        state = los_observer_step(state, command, 0.5, r_max, 0.05)
        angle, rate = mss_los_observer(*mss, command, 0.05, 0.5)
        mss = (angle, min(max(rate, -r_max), r_max))  # SIMremus100.m line 283
        np.testing.assert_allclose(state, mss, rtol=1e-12, atol=1e-12)


# --- the laws in closed loop with a cross current ----------------------------------------


def _crab_run(law: int, gain: float, n_steps: int = 6000):
    # North leg, U = 1.5 m/s, a 0.3 m/s current to the east (and 0.2 m/s along the leg).
    return _kinematic(law, NORTH_LEG, 20.0, gain, 5.0, 1.5, 0.2, 0.3, 0.5, n_steps)


def test_los_keeps_the_closed_form_offset_under_a_cross_current() -> None:
    # y_e' = U sin(psi - pi_h) + V_perp with psi - pi_h = -atan(y_e / Delta): at rest
    # sin(atan(y_e / Delta)) = V_perp / U, so y_e_ss = Delta tan(asin(V_perp / U)) (downstream).
    y_e = _crab_run(GUIDANCE_LOS, 0.0)[3]
    expected = 20.0 * math.tan(math.asin(0.3 / 1.5))
    assert expected == pytest.approx(4.0825, abs=1e-4)
    assert y_e[-1] == pytest.approx(expected, rel=1e-9)


def test_ilos_and_alos_remove_the_offset() -> None:
    crab = math.asin(0.3 / 1.5)
    # ILOS: at rest y_e = 0 and kappa y_int = Delta tan(crab). MSS's kappa = 0.001 (SIMotter)
    # would need hours here (y_int' ~ y_e / Delta); kappa = 1 settles in minutes.
    _, _, _, y_e, y_int, _ = _crab_run(GUIDANCE_ILOS, 1.0)
    assert abs(y_e[-1]) < 1e-6
    assert 1.0 * y_int[-1] == pytest.approx(20.0 * math.tan(crab), rel=1e-6)
    # ALOS with MSS's gamma = 0.001 (SIMremus100.m line 164): beta_hat -> the crab angle.
    _, _, psi, y_e, beta_hat, _ = _crab_run(GUIDANCE_ALOS, 0.001)
    assert abs(y_e[-1]) < 1e-3
    assert beta_hat[-1] == pytest.approx(crab, abs=1e-4)
    assert psi[-1] == pytest.approx(-crab, abs=1e-4)


def test_guidance_dispatch_and_interpreted_calls() -> None:
    args = (OTTER, 2, 160.0, 120.0, 10.0)
    pi_h, _, y_e, _ = leg_geometry(OTTER, 2, 160.0, 120.0)
    assert guidance_heading(GUIDANCE_LOS, *args, 0.3, 9.0) == (los_heading(pi_h, y_e, 10.0), 0.0)
    assert guidance_heading(GUIDANCE_ILOS, *args, 0.3, 9.0) == ilos_heading(
        pi_h, y_e, 9.0, 10.0, 0.3
    )
    assert guidance_heading(GUIDANCE_ALOS, *args, 0.3, 0.1) == alos_heading(
        pi_h, y_e, 0.1, 10.0, 0.3
    )
    assert all(math.isnan(v) for v in guidance_heading(7, *args, 0.3, 0.1))
    py_step = interpreted(guidance_step)
    for law in (GUIDANCE_LOS, GUIDANCE_ILOS, GUIDANCE_ALOS):
        for x, y in ((160.0, 120.0), (148.0, -46.0), (-10.0, 251.0)):
            for k in range(len(OTTER)):
                compiled = guidance_step(law, OTTER, k, x, y, 10.0, 0.3, 5.0, 0.2)
                assert py_step(law, OTTER, k, x, y, 10.0, 0.3, 5.0, 0.2) == pytest.approx(
                    compiled, abs=1e-14
                )
    # The compiled loop and its interpreted twin agree step for step.
    run_py = interpreted(_kinematic)(
        GUIDANCE_ALOS, OTTER, 10.0, 0.01, 5.0, 1.5, 0.2, -0.2, 0.5, 400
    )
    run_jit = _kinematic(GUIDANCE_ALOS, OTTER, 10.0, 0.01, 5.0, 1.5, 0.2, -0.2, 0.5, 400)
    for a, b in zip(run_py, run_jit, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


# --- the reference model -------------------------------------------------------------------


def _ref_run(psi0, target, omega_n, zeta, r_max, h, n):
    out = np.empty((n + 1, 3))
    out[0] = state = (psi0, 0.0, 0.0)
    for i in range(n):
        state = reference_model_step(state, target, omega_n, zeta, r_max, h)
        out[i + 1] = state
    return out


def _linear_step_response(omega_n, zeta, t):
    # psi_d/psi_t = w^3 / ((s + w)(s^2 + 2 zeta w s + w^2)), from rest, unit step.
    c = 2 * zeta + 1
    A = np.array([[0, 1, 0], [0, 0, 1], [-(omega_n**3), -c * omega_n**2, -c * omega_n]])
    b = np.array([0.0, 0.0, omega_n**3])
    lam, V = np.linalg.eig(A)
    x_ss = -np.linalg.solve(A, b)  # = (1, 0, 0)
    coeff = np.linalg.solve(V, -x_ss)  # x(t) = x_ss + V exp(lam t) coeff, x(0) = 0
    return (x_ss[:, None] + (V @ (np.exp(np.outer(lam, t)) * coeff[:, None]))).real


def test_reference_model_step_response_critically_damped() -> None:
    h, omega_n, step = 0.02, 0.1, 0.3
    run = _ref_run(0.0, step, omega_n, 1.0, 1.0, h, 15000)  # 300 s: omega_n t = 30
    t = h * np.arange(run.shape[0])
    wt = omega_n * t
    exact = 1 - np.exp(-wt) * (1 + wt + wt**2 / 2)  # (s + w)^-3 step
    assert np.max(np.abs(run[:, 0] / step - exact)) < 2e-3
    assert run[-1, 0] == pytest.approx(step, rel=1e-3)
    assert np.all(np.diff(run[:, 0]) >= -1e-15)  # no overshoot at zeta = 1


def test_reference_model_step_response_underdamped_and_rate_limit() -> None:
    h, omega_n, zeta = 0.01, 0.5, 0.4
    run = _ref_run(0.0, 0.2, omega_n, zeta, 10.0, h, 6000)
    t = h * np.arange(run.shape[0])
    exact = _linear_step_response(omega_n, zeta, t)
    np.testing.assert_allclose(run[:, 0] / 0.2, exact[0], atol=5e-3)
    np.testing.assert_allclose(run[:, 1] / 0.2, exact[1], atol=5e-3)
    assert run[:, 0].max() > 0.2 * 1.05  # it overshoots, as the linear model
    # A 2 rad step would need 0.27 rad/s; r_max = 0.05 rad/s limits r_d and it still settles.
    r_max = 0.05
    run = _ref_run(0.0, 2.0, omega_n, 1.0, r_max, h, 20000)
    assert np.max(np.abs(run[:, 1])) <= r_max
    assert np.sum(run[:, 1] == r_max) > 1000  # limited for a while
    assert run[-1, 0] == pytest.approx(2.0, abs=1e-3)


def test_reference_model_takes_the_short_way_round() -> None:
    psi0, target = math.radians(170.0), math.radians(-170.0)
    run = _ref_run(psi0, target, 0.2, 1.0, math.radians(5.0), 0.05, 4000)
    assert np.all(run[1:, 1] >= 0.0)  # turns to starboard, through 180 deg
    assert run[-1, 0] == pytest.approx(math.radians(190.0), abs=1e-4)  # psi_d is not wrapped
    assert wrap_angle(run[-1, 0]) == pytest.approx(target, abs=1e-4)


# --- paths ---------------------------------------------------------------------------------


def test_lawnmower_geometry() -> None:
    heading, L, s, n = math.radians(30.0), 200.0, 25.0, 5
    wp = lawnmower((10.0, -5.0), heading, L, s, n)
    assert wp.shape == (2 * n, 2)
    np.testing.assert_array_equal(wp[0], [10.0, -5.0])
    legs = np.diff(wp, axis=0)
    np.testing.assert_allclose(np.hypot(*legs.T), [L, s] * (n - 1) + [L])
    along = np.array([math.cos(heading), math.sin(heading)])
    starboard = np.array([math.cos(heading + math.pi / 2), math.sin(heading + math.pi / 2)])
    np.testing.assert_allclose(legs[0::2] @ along, [L, -L, L, -L, L])  # alternate directions
    np.testing.assert_allclose(legs[1::2] @ starboard, [s] * (n - 1))  # spacing to starboard
    np.testing.assert_allclose(legs[1::2] @ along, 0.0, atol=1e-12)
    port = lawnmower((0.0, 0.0), 0.0, 100.0, 10.0, 2, side="port")
    np.testing.assert_allclose(port, [[0, 0], [100, 0], [100, -10], [0, -10]], atol=1e-12)


def test_circle_geometry() -> None:
    wp = circle((5.0, -3.0), 40.0, 12, start_angle=0.5)
    assert wp.shape == (13, 2)
    np.testing.assert_allclose(np.hypot(*(wp - [5.0, -3.0]).T), 40.0)
    np.testing.assert_array_equal(wp[-1], wp[0])
    np.testing.assert_allclose(np.hypot(*np.diff(wp, axis=0).T), 2 * 40.0 * math.sin(math.pi / 12))
    bearings = np.unwrap(np.arctan2(wp[:, 1] + 3.0, wp[:, 0] - 5.0))
    np.testing.assert_allclose(np.diff(bearings), 2 * math.pi / 12)  # clockwise: increasing
    ccw = circle((0.0, 0.0), 1.0, 4, clockwise=False)
    np.testing.assert_allclose(ccw[:4], [[1, 0], [0, -1], [-1, 0], [0, 1]], atol=1e-12)


def test_guidance_spec_defaults_and_file_forms() -> None:
    spec = GuidanceSpec()
    assert (spec.law, spec.lookahead, spec.switching_radius) == ("alos", 20.0, 5.0)
    assert (spec.gamma, spec.kappa, spec.omega_n, spec.zeta) == (0.001, 0.001, 0.1, 1.0)
    assert spec.r_max == pytest.approx(math.radians(5.0))
    np.testing.assert_array_equal(spec.waypoint_array(), MSS_REMUS100_WAYPOINTS)
    tables = GuidanceSpec.model_validate(
        {"law": "ilos", "waypoints": [{"north": 0.0, "east": 0.0}, {"north": 50.0, "east": 1.0}]}
    )
    pairs = GuidanceSpec.model_validate({"law": "ilos", "waypoints": [[0.0, 0.0], [50.0, 1.0]]})
    assert tables == pairs
    np.testing.assert_array_equal(pairs.waypoint_array(), [[0, 0], [50, 1]])
    mower = GuidanceSpec.model_validate(
        {"path": {"kind": "lawnmower", "leg_length": 100.0, "spacing": 20.0, "n_legs": 3}}
    )
    np.testing.assert_array_equal(mower.waypoint_array(), lawnmower((0, 0), 0.0, 100, 20, 3))
    ring = GuidanceSpec.model_validate({"path": {"kind": "circle", "radius": 50.0}})
    assert ring.waypoint_array().shape == (37, 2)
    legs = GuidanceSpec.model_validate({"path": {"kind": "legs", "points": [[0, 0], [9, 9]]}})
    np.testing.assert_array_equal(legs.waypoint_array(), [[0, 0], [9, 9]])


def _one_line(excinfo) -> str:
    message = str(excinfo.value)
    assert "\n" not in message
    return message


def test_bad_input_errors_are_one_line_and_name_the_field() -> None:
    with pytest.raises(InputError) as e:
        straight_legs([[0.0, 0.0]])
    assert _one_line(e) == "waypoints: a path needs at least 2 points (got 1)"
    with pytest.raises(InputError) as e:
        straight_legs([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]])
    assert _one_line(e).startswith("waypoints[2]: equal to waypoints[1]")
    with pytest.raises(InputError) as e:
        straight_legs([[0.0, 0.0], [math.nan, 1.0]])
    assert _one_line(e).startswith("waypoints[1]: must be finite")
    with pytest.raises(InputError) as e:
        lawnmower((0, 0), 0.0, 100.0, 0.0, 3)
    assert _one_line(e) == "spacing: must be > 0 and finite (got 0.0)"
    with pytest.raises(InputError) as e:
        lawnmower((0, 0, 1), 0.0, 100.0, 5.0, 3)
    assert _one_line(e).startswith("start: ")
    with pytest.raises(InputError) as e:
        circle((0, 0), 10.0, 2)
    assert _one_line(e) == "n_points: must be in 3..100000 (got 2)"
    with pytest.raises(InputError) as e:
        circle((0, 0), -1.0, 8)
    assert _one_line(e).startswith("radius: must be > 0")

    def spec_error(**fields) -> str:
        with pytest.raises(pydantic.ValidationError) as e:
            GuidanceSpec.model_validate(fields)
        return str(e.value)

    assert "waypoints: a path needs at least 2 points (got 1)" in spec_error(waypoints=[[0, 0]])
    msg = spec_error(waypoints=[[0, 0], [10, 0], [10.8, 0]], switching_radius=2.0)
    assert "waypoints[2]: closer to waypoints[1] (0.8 m) than the switching radius 2 m" in msg
    assert "lookahead" in spec_error(lookahead=0.0)
    assert "law" in spec_error(law="pure-pursuit")
    assert "either waypoints or path" in spec_error(
        waypoints=[[0, 0], [50, 0]], path={"kind": "circle", "radius": 50.0}
    )
    assert "closer to" in spec_error(path={"kind": "circle", "radius": 3.0})  # chords < 5 m
    assert "extra" in spec_error(lookahed=3.0).lower()


# --- path metrics --------------------------------------------------------------------------


def test_path_metrics_on_a_known_offset() -> None:
    wp = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])
    t = np.arange(0.0, 300.0)
    # 2 m to starboard all along: east of the north leg until the switch (at x = 96, the first
    # sample with 100 - x < 5; the next sample is on leg 2), then south of the east leg.
    x = np.where(t <= 96, t, 98.0)
    y = np.where(t <= 96, 2.0, 2.0 + (t - 96))
    psi = np.full_like(t, math.pi - 0.05)
    psi_d = np.full_like(t, -math.pi + 0.05)  # wrapped error: -0.1 rad
    legs = replay_legs(wp, x, y, 5.0)
    assert legs[0] == 0 and legs[-1] == 2
    m = path_metrics(t, x, y, psi, psi_d, wp, legs)
    assert m == path_metrics(t, x, y, psi, psi_d, wp, switching_radius=5.0)
    assert m["cte_rms"] == pytest.approx(2.0) and m["cte_max"] == pytest.approx(2.0)
    assert m["cte_rms_leg1"] == pytest.approx(2.0) and m["cte_rms_leg2"] == pytest.approx(2.0)
    assert m["psi_err_rms"] == pytest.approx(0.1) and m["psi_err_max"] == pytest.approx(0.1)
    assert m["t_wp1"] == 97.0
    assert m["t_wp2"] == 191.0  # 100 - y < 5 first at t = 190 (y = 96)
    assert m["complete"] == 1.0 and m["t_complete"] == m["t_wp2"]
    assert m["path_length"] == 200.0 and m["progress"] == 1.0
    assert m["along_track"] == pytest.approx(305.0)  # 200 m of legs, 105 m beyond
    # Stopped halfway along leg 1: leg 2 never reached.
    half = path_metrics(t[:51], x[:51], y[:51], psi[:51], psi_d[:51], wp, switching_radius=5.0)
    assert math.isnan(half["t_wp1"]) and math.isnan(half["cte_rms_leg2"])
    assert half["along_track"] == 50.0 and half["progress"] == 0.25 and half["complete"] == 0.0


def test_replayed_legs_equal_the_logged_ones() -> None:
    x, y, _, y_e, _, leg = _kinematic(
        GUIDANCE_ILOS, OTTER, 10.0, 0.05, 5.0, 1.5, 0.1, 0.1, 0.5, 3000
    )
    np.testing.assert_array_equal(replay_legs(OTTER, x, y, 5.0), leg)
    t = 0.5 * np.arange(x.size)
    m = path_metrics(t, x, y, np.zeros_like(t), np.zeros_like(t), OTTER, leg)
    assert m["cte_max"] == pytest.approx(np.max(np.abs(y_e)))
    reached = [m[f"t_wp{j}"] for j in range(1, len(OTTER))]
    assert np.all(np.diff(reached) > 0) and m["complete"] == 1.0
    with pytest.raises(InputError, match=r"^leg: "):
        path_metrics(t, x, y, t, t, OTTER, leg + 1)
    with pytest.raises(InputError, match=r"^leg: not given, so switching_radius"):
        path_metrics(t, x, y, t, t, OTTER)
    with pytest.raises(InputError, match=r"^y_e: must have the length of t"):
        path_metrics(t, x, y[:-1], t, t, OTTER, leg)
