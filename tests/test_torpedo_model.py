"""The 3-DOF torpedo model (auvsmc.model.torpedo, torpedo_dynamics) and its open-loop manoeuvres.

Closed forms computed here independently of the package, and the REMUS 100 anchors: numbers
produced by running PythonVehicleSimulator's own 6-DOF ``remus100.dynamics()`` (PVS commit
c717e073d7a839dcb5956cf20c595132f1fa249a, forward Euler as its ``mainLoop.simulate``, 1525 rpm,
stern plane 0, 100 s approach), by the script ``torpedo/pvs_remus_manoeuvres.py`` of the
validation notes (docs/user_guide/torpedo_validation.md). They are literals here: nothing
outside the project is read.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from auvsmc._jit import interpreted
from auvsmc.errors import InputError
from auvsmc.model.torpedo import (
    NPS_U,
    REMUS_U,
    lamb_k_factors,
    npsauv,
    preset,
    remus100,
    thrust_for_speed,
)
from auvsmc.model.torpedo_dynamics import (
    cross_flow,
    nomoto,
    sway_yaw_linear,
    torpedo_derivative,
    torpedo_forces,
)
from auvsmc.sim.manoeuvres import turning_circle, zigzag

DEG = math.pi / 180.0
NO_CURRENT = (0.0, 0.0)

# PVS anchors (see the module docstring): turning circle, 15 deg rudder, h = 0.02 s.
PVS_TURN = {"r_ss_deg_s": 7.767133209872109, "tactical": 36.821412728317334,
            "advance": 19.834479173490244, "U_ss": 2.5066853432920806}  # fmt: skip
# 20/20 zig-zag with PVS's rudder limit raised to 20 deg (MSS's): overshoots (deg), period (s).
PVS_ZIGZAG_H002 = (1.3443821316636644, 1.291688761346105, 8.08)
PVS_ZIGZAG_H0005 = (1.3587070454081278, 1.3443735708380942, 8.115)


def test_lamb_factors_against_the_potential_flow_integrals() -> None:
    # alpha_0, beta_0 as the integrals of Lamb (1932) §373 / Imlay (1961), by quadrature
    a, b = 0.8, 0.095
    alpha0 = a * b**2 * quad(lambda s: 1 / ((a**2 + s) ** 1.5 * (b**2 + s)), 0, np.inf)[0]
    beta0 = a * b**2 * quad(lambda s: 1 / ((a**2 + s) ** 0.5 * (b**2 + s) ** 2), 0, np.inf)[0]
    k1, k2, _ = lamb_k_factors(a, b)
    assert k1 == pytest.approx(alpha0 / (2 - alpha0), rel=1e-8)
    assert k2 == pytest.approx(beta0 / (2 - beta0), rel=1e-8)
    with pytest.raises(InputError):
        lamb_k_factors(0.1, 0.2)


def test_remus_mass_matrix() -> None:
    c = remus100().coeffs
    mass = 4 / 3 * math.pi * 1026 * 0.8 * 0.095**2  # the spheroid's displaced mass
    k1, k2, kp = lamb_k_factors(0.8, 0.095)
    i_z = mass * (0.8**2 + 0.095**2) / 5
    assert c.mass == pytest.approx(mass) and mass == pytest.approx(31.029, abs=1e-3)
    assert (c.m11, c.m22, c.m33) == pytest.approx(
        (mass * (1 + k1), mass * (1 + k2), i_z * (1 + kp))
    )
    # PVS's M diagonal (remus100.py line 181), printed: 31.868, 60.467, 7.4540
    assert (c.m11, c.m22, c.m33) == pytest.approx((31.868, 60.467, 7.4540), abs=1e-3)
    assert c.m23 == c.m32 == 0.0


def test_nps_mass_matrix_from_the_primes() -> None:
    c = npsauv().coeffs
    r3 = 0.5 * 1025 * 5.3**3
    assert c.m22 == pytest.approx(53400 / 9.81 + 0.055 * r3)
    assert c.m23 == c.m32 == pytest.approx(-1.2e-3 * r3 * 5.3)  # -r4 Yrdot; x_G = 0
    assert c.m33 == pytest.approx(13587 + 3.4e-3 * r3 * 5.3**2)


@pytest.mark.parametrize("build", [remus100, lambda: remus100(propeller="pvs"), npsauv])
def test_straight_running_is_an_equilibrium(build) -> None:
    veh = build()
    d = torpedo_derivative((veh.speed, 0.0, 0.0, 3.0, -2.0, 0.7), 0.0, NO_CURRENT, veh.coeffs)
    assert d[:3] == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert d[3:] == pytest.approx((veh.speed * math.cos(0.7), veh.speed * math.sin(0.7), 0.0))
    tc = turning_circle(veh, 0.0, duration=50.0)
    assert np.max(np.abs(tc.trajectory.u - veh.speed)) < 1e-9
    assert np.max(np.abs(tc.trajectory.r)) == 0.0


def test_thrust_balances_the_surge_drag() -> None:
    c = remus100().coeffs
    u = 2.0
    drag = 0.5 * 1026 * 0.42 * math.pi * 0.095**2 * u**2  # ½ rho Cd (pi b²) U², Allen et al.
    damping = c.m11 / 20 * math.exp(-3 * u) * u
    assert thrust_for_speed(c, u) == pytest.approx(drag + damping)
    assert npsauv().coeffs.thrust == pytest.approx(0.5 * 1025 * 5.3**2 * 0.00385 * NPS_U**2)


def test_cross_flow_sums() -> None:
    c = remus100().coeffs
    length, n = 1.6, 21
    dx = length / (n - 1)
    x = -length / 2 + dx * np.arange(n)
    v, r = 0.3, 0.2
    y, m = cross_flow(v, 0.0, c)  # pure sway: the rule's length is 21/20 L
    assert y == pytest.approx(-c.cf_coeff * v * v * n * dx) and m == pytest.approx(0.0, abs=1e-12)
    assert n * dx == pytest.approx(1.05 * length)
    y, m = cross_flow(0.0, r, c)  # pure yaw: symmetric, no force; moment Σ |x|³ dx
    assert y == pytest.approx(0.0, abs=1e-12)
    assert m == pytest.approx(-c.cf_coeff * r * r * np.sum(np.abs(x) ** 3) * dx)
    # the end points carry a full weight: against the exact -c r|r| L⁴/32 the rule is +21 %
    # (and +5 % on the sway force): PVS's model, kept so that the anchors compare
    assert m / (-c.cf_coeff * r * r * length**4 / 32) == pytest.approx(1.21, abs=0.01)
    # PVS's coefficient: ½ rho T Cd_2D with Hoerner's Cd_2D(B/2T = 0.5) = 1.1977
    assert c.cf_coeff == pytest.approx(0.5 * 1026 * 0.19 * 1.1977, rel=1e-4)


def test_munk_moment_is_the_yaw_row_of_c_a() -> None:
    off, on = remus100().coeffs, remus100(added_mass_coriolis=True).coeffs
    u, v = 2.0, 0.1
    d_n = torpedo_forces(u, v, 0.0, 0.0, on)[2] - torpedo_forces(u, v, 0.0, 0.0, off)[2]
    assert d_n == pytest.approx(-(on.a22 - on.a11) * u * v)
    assert d_n < 0.0  # v < 0 in a starboard turn: the Munk moment turns it further (unstable)


def test_rudder_signs() -> None:
    # PVS: +5 deg for 5 s gives r = +3.61 deg/s, v = -0.185 m/s (a starboard turn)
    remus = turning_circle("remus100", 5 * DEG, duration=5.0).trajectory
    assert remus.r[-1] > 0.0 and remus.v[-1] < 0.0
    assert remus.r[-1] == pytest.approx(3.6109 * DEG, rel=0.05)
    nps = turning_circle("npsauv", 5 * DEG, duration=5.0).trajectory
    assert nps.r[-1] < 0.0  # NPS: Ndr' < 0, +delta turns to port
    assert (remus100().rudder_sign, npsauv().rudder_sign) == (1.0, -1.0)


def test_uniform_current() -> None:
    veh = remus100()
    still = veh.coeffs._replace(thrust=0.0)
    vc, beta, psi = 0.5, 1.1, -0.4
    x = (vc * math.cos(beta - psi), vc * math.sin(beta - psi), 0.0, 0.0, 0.0, psi)
    d = torpedo_derivative(x, 0.0, (vc, beta), still)  # at rest in the water: it drifts
    assert d == pytest.approx((0.0, 0.0, 0.0, vc * math.cos(beta), vc * math.sin(beta), 0.0))
    # a turn in a current is the calm turn carried by the current (the nu_c' term): the
    # heading and the track through the water are the calm ones
    calm = turning_circle(veh, 15 * DEG, duration=30.0).trajectory
    here = turning_circle(veh, 15 * DEG, duration=30.0, current=(vc, beta)).trajectory
    assert np.max(np.abs(here.psi - calm.psi)) < 1e-9
    assert np.max(np.abs(here.x_n - vc * math.cos(beta) * here.t - calm.x_n)) < 1e-8
    assert np.max(np.abs(here.y_e - vc * math.sin(beta) * here.t - calm.y_e)) < 1e-8


def test_nomoto_reproduces_the_linear_step_response() -> None:
    for veh in (npsauv(), remus100(speed=2.0)):
        a, b = sway_yaw_linear(veh.coeffs, veh.speed)
        gain, t_const = nomoto(veh.coeffs, veh.speed)
        r_ss = -np.linalg.solve(a, b)[1]  # the linear model's steady yaw rate per rad
        assert gain == pytest.approx(r_ss, rel=1e-9)

        # T is the area over the normalised step response: ∫ (1 - r/r_ss) dt
        def rhs(t, z, a=a, b=b, r_ss=r_ss):
            return np.r_[a @ z[:2] + b, 1 - z[1] / r_ss]

        sol = solve_ivp(rhs, (0, 200), [0, 0, 0], rtol=1e-10, atol=1e-12)
        assert sol.y[2, -1] == pytest.approx(t_const, rel=1e-5)
    # NPS at 1300 rpm (notes §2.5): K = -0.357 1/s, T = 4.17 s
    assert nomoto(npsauv().coeffs, NPS_U) == pytest.approx((-0.35724, 4.1736), rel=1e-4)


def test_compiled_and_interpreted_derivatives_agree() -> None:
    veh = npsauv()
    x = (1.5, 0.2, -0.05, 1.0, 2.0, 0.3)
    args = (x, 0.1, (0.3, 2.0), veh.coeffs)
    assert interpreted(torpedo_derivative)(*args) == pytest.approx(torpedo_derivative(*args))


def test_turning_circle_against_pvs() -> None:
    # with PVS's propeller law (thrust affine in U) the 3-DOF model is PVS's horizontal plane:
    # what is left is roll/pitch coupling and Euler vs RK4, within 0.3 %
    tc = turning_circle(remus100(propeller="pvs"), 15 * DEG)
    assert math.degrees(tc.steady_yaw_rate) == pytest.approx(PVS_TURN["r_ss_deg_s"], rel=1e-3)
    assert tc.tactical_diameter == pytest.approx(PVS_TURN["tactical"], rel=3e-3)
    assert tc.advance == pytest.approx(PVS_TURN["advance"], rel=3e-3)
    assert tc.steady_speed == pytest.approx(PVS_TURN["U_ss"], rel=1e-3)
    # the contract's constant thrust does not speed up as the vehicle slows: measured
    # r_ss -1.72 %, U_ss -1.46 %, tactical diameter +0.43 %, advance +0.45 %
    tc = turning_circle("remus100", 15 * DEG)
    assert tc.steady_speed / PVS_TURN["U_ss"] - 1 == pytest.approx(-0.0146, abs=1e-3)
    assert math.degrees(tc.steady_yaw_rate) / PVS_TURN["r_ss_deg_s"] - 1 == pytest.approx(
        -0.0172, abs=1e-3
    )
    assert tc.tactical_diameter / PVS_TURN["tactical"] - 1 == pytest.approx(0.0043, abs=1e-3)
    assert tc.advance / PVS_TURN["advance"] - 1 == pytest.approx(0.0045, abs=1e-3)


def test_zigzag_against_pvs() -> None:
    # at h = 0.005 s on both sides: within 5 % (overshoots) and 3 % (period)
    z = zigzag("remus100", 20 * DEG, 20 * DEG, h=0.005, duration=40.0, rudder_limit=20 * DEG)
    ours = (math.degrees(z.first_overshoot), math.degrees(z.second_overshoot), z.period)
    assert ours[:2] == pytest.approx(PVS_ZIGZAG_H0005[:2], rel=0.05)
    assert ours[2] == pytest.approx(PVS_ZIGZAG_H0005[2], rel=0.03)
    # at PVS's h = 0.02 s the reversal waits for the next step (r = 15 deg/s: up to 0.3 deg of
    # heading), a different amount on each side: measured +10.3 %, +2.6 %, +3.0 %
    z = zigzag("remus100", 20 * DEG, 20 * DEG, duration=40.0, rudder_limit=20 * DEG)
    ours = (math.degrees(z.first_overshoot), math.degrees(z.second_overshoot), z.period)
    band = [o / p - 1 for o, p in zip(ours, PVS_ZIGZAG_H002, strict=True)]
    assert band == pytest.approx([0.103, 0.026, 0.030], abs=0.01)


def test_presets_and_errors() -> None:
    assert preset("remus100").speed == REMUS_U
    assert preset("npsauv", 1.2).coeffs.thrust == pytest.approx(
        thrust_for_speed(npsauv().coeffs, 1.2)
    )
    with pytest.raises(InputError):
        preset("remus600")
    with pytest.raises(InputError):
        remus100(propeller="jet")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        zigzag("npsauv", 0.1, 0.0)
