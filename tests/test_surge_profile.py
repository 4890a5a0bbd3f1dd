"""A surge speed that changes during the run, u(t) (issue 24 §3, SPEC §10c): the plant moves
at u(t), the controller inverts its model at the measured u(t_k), and a constant u changes no
bit (the golden tests and the bits of the paper runs, unchanged)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.closed_forms import blc_sliding

from auvsmc import controller, paper_scenario, simulate
from auvsmc.model.parts import InitialState, Reference, SinusoidTerm, SmoothStepTerm
from auvsmc.model.scenario import Scenario

#: u(t) = 3 + 1.0 sin(2 t): a third of the speed, twice per unit time.
WAVE = (SinusoidTerm(amplitude=1.0, omega=2.0),)


def _nominal(ts: float, duration: float, **fields: object) -> Scenario:
    return Scenario(variation=None, disturbances=(), noise=None, ts=ts, duration=duration, **fields)


def test_the_sliding_dynamics_while_the_speed_changes():
    # The controller's A_n, B_n carry the measured u(t_k), not u': r' is inverted exactly, so
    # S_2' = R(S_2) to O(Ts); y'' has the term u' sin psi that eq. (21) does not model, so
    # S_1' = R(S_1) + u'(t) sin psi(t) (u' = 2 cos 2t here, psi from the run; written out here).
    from scipy.integrate import solve_ivp

    errors = []
    for ts in (1e-3, 1e-4):
        res = simulate(_nominal(ts, 1.0, surge_profile=WAVE), controller("blc"))
        assert res.status == "ok"

        def rhs(t: float, s: np.ndarray, res=res) -> list[float]:
            sat = max(-1.0, min(1.0, s[0] / 0.1))
            psi = np.interp(t, res.t, res.psi)
            return [-8.0 * sat + 2.0 * math.cos(2.0 * t) * math.sin(psi)]

        sol = solve_ivp(rhs, (0.0, 1.0), [res.s_1[0]], t_eval=res.t, rtol=1e-10, atol=1e-12)
        err_1 = np.max(np.abs(res.s_1 - sol.y[0]))
        err_2 = np.max(np.abs(res.s_2 - blc_sliding(res.t, res.s_2[0], 8.0, 0.1)))
        errors.append(max(err_1, err_2))
    coarse, fine = errors
    assert fine < 2e-3
    assert coarse / fine > 5.0


def test_on_a_straight_track_the_vehicle_travels_the_integral_of_u():
    # On the reference from t = 0 (y = psi = 0, y_d = psi_d = 0): no rudder, v = r = psi = 0,
    # so x_n(t) = ∫ u dt = 3 t + (1 - cos 2t) / 2 for u = 3 + sin 2t (closed form).
    still = Reference(y=(), psi=())
    sc = _nominal(
        1e-3, 5.0, surge_profile=WAVE, reference=still, initial_state=InitialState(psi=0.0, y=0.0)
    )
    res = simulate(sc, controller("blc"))
    assert res.status == "ok"
    np.testing.assert_allclose(res.psi, 0.0, atol=0)
    np.testing.assert_allclose(res.x_n, 3.0 * res.t + 0.5 * (1.0 - np.cos(2.0 * res.t)), atol=1e-9)


def test_a_constant_profile_is_the_constant_speed():
    # A profile of a zero-height step: u(t) = 3 exactly, so the run is the paper's, bit for bit.
    flat = (SmoothStepTerm(height=0.0, start=5.0, rise=1.0),)
    a = simulate(paper_scenario(), controller("asmc"), seed=0)
    b = simulate(paper_scenario(surge_profile=flat), controller("asmc"), seed=0)
    np.testing.assert_array_equal(a.y, b.y)


def test_a_speed_change_during_the_manoeuvre_is_tracked():
    # The paper's scenario with a slow-down from 3 to 2 at t = 8 (over 2 time units): every
    # paper law still runs to the end, and the speed change shows in x_n.
    slow = (SmoothStepTerm(height=-1.0, start=8.0, rise=2.0),)
    for name in ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"):
        res = simulate(paper_scenario(surge_profile=slow), controller(name), seed=0)
        assert res.status == "ok", (name, res.message)
    plain = simulate(paper_scenario(), controller("blc"), seed=0)
    assert res.x_n[-1] < plain.x_n[-1] - 10.0  # a unit of speed less for the last 11 units


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"surge_profile": (SmoothStepTerm(height=-3.5, start=1.0, rise=1.0),)}, "must stay > 0"),
    ],
)
def test_bad_profiles_are_refused_with_the_field_named(fields, message):
    with pytest.raises(ValueError, match=message):
        paper_scenario(**fields)


#: The paper's vehicle in SI (2 m, 3 m/s) with a bow tunnel thruster (SPEC §10b-c).
THRUSTER = {"units": "SI", "length": 2.0, "speed": 3.0, "inputs": ["rudder", "thruster"]}
#: u(t) = 3 + sin(t / 2) m/s: from 2 to 4 m/s.
SLOW_WAVE = (SinusoidTerm(amplitude=1.0, omega=0.5),)


def test_a_thruster_keeps_its_force_while_the_speed_changes():
    # The plant multiplies B by u(t)²; a thruster's column is stored over u(t)² at every RK4
    # node, so u² b is the thruster's own b (the SI matrices before the fold), whatever u.
    from auvsmc.model.coefficients import PlantCoefficients
    from auvsmc.model.inputs import TABLE_COEF, TABLE_U

    sc = paper_scenario(vehicle=THRUSTER, variation=False, surge_profile=SLOW_WAVE)
    table = sc.packed.table
    u = table[:, TABLE_U]
    assert u.min() < 2.01 and u.max() > 3.99
    folded = sc.plant_coefficients.B  # the bow column over U² = 9
    b_bow = (folded[0][1] * 9.0, folded[1][1] * 9.0)
    np.testing.assert_allclose(table[:, TABLE_COEF + 5] * u * u, b_bow[0], rtol=1e-14)
    np.testing.assert_allclose(table[:, TABLE_COEF + 7] * u * u, b_bow[1], rtol=1e-14)
    # the stern rudder's column is as it was: its force grows with u²
    assert np.ptp(table[:, TABLE_COEF + 4]) == 0.0 and np.ptp(table[:, TABLE_COEF + 6]) == 0.0
    assert isinstance(sc.plant_coefficients, PlantCoefficients)


def test_the_sliding_dynamics_of_a_thruster_vehicle_while_the_speed_changes():
    # The controller moves the thruster's column to the measured u(t_k) as the plant does, so
    # its inversion of r' is exact and S_2' = R(S_2) (BLC, k = 8, phi = 0.1) to O(Ts); a
    # controller left at the fold speed would be off by (u/U)² on the thruster's share.
    errors = []
    for ts in (1e-3, 1e-4):
        sc = paper_scenario(
            vehicle=THRUSTER,
            variation=False,
            disturbance=False,
            noise=False,
            surge_profile=SLOW_WAVE,
            ts=ts,
            duration=2.0,
        )
        res = simulate(sc, controller("blc"))
        assert res.status == "ok", res.message
        errors.append(np.max(np.abs(res.s_2 - blc_sliding(res.t, res.s_2[0], 8.0, 0.1))))
    coarse, fine = errors
    assert fine < 2e-3
    assert coarse / fine > 5.0


def test_the_real_time_controller_inverts_its_model_at_the_measured_speed():
    # Fed the simulation's own states and u(t_k), the real-time step gives the simulation's
    # commands (SPEC §10c), thruster moved to each speed; without a speed it refuses.
    from auvsmc.interfaces.realtime import RealTimeController
    from auvsmc.model.inputs import TABLE_U

    sc = paper_scenario(
        vehicle=THRUSTER,
        variation=False,
        disturbance=False,
        noise=False,
        surge_profile=SLOW_WAVE,
        duration=2.0,
    )
    res = simulate(sc, controller("asmc"), seed=0)
    u = sc.packed.table[:: 2 * sc.n_sub, TABLE_U]
    rt = RealTimeController.from_scenario(controller("asmc"), sc, rudders=False)
    ref = sc.packed.ref_grid
    commands = np.array(
        [
            rt.step(res.t[k], (res.v[k], res.r[k], res.psi[k], res.y[k]), ref[k], surge_speed=u[k])
            for k in range(len(res))
        ]
    )
    np.testing.assert_allclose(commands[:, 0], res.delta_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(commands[:, 1], res.delta_b, rtol=0, atol=1e-9)
    rt.reset()
    with pytest.raises(ValueError, match="surge_speed: the scenario's u follows surge_profile"):
        rt.step(0.0, (0.0, 0.0, 0.0, 0.0), ref[0])
    with pytest.raises(ValueError, match="surge_speed"):
        rt.step(0.0, (0.0, 0.0, 0.0, 0.0), ref[0], surge_speed=-1.0)


def test_python_control_refuses_a_profile_with_the_field_named():
    pytest.importorskip("control")
    from auvsmc.interfaces.pycontrol import plant_system

    with pytest.raises(ValueError, match=r"scenario\.surge_profile: python-control"):
        plant_system(scenario=paper_scenario(surge_profile=WAVE))
