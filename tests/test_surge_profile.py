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
        (
            {
                "surge_profile": WAVE,
                "vehicle": {
                    "units": "SI",
                    "length": 2.0,
                    "speed": 3.0,
                    "inputs": ["rudder", "thruster"],
                },
            },
            "not with a thruster yet",
        ),
    ],
)
def test_bad_profiles_are_refused_with_the_field_named(fields, message):
    with pytest.raises(ValueError, match=message):
        paper_scenario(**fields)


def test_the_real_time_controller_refuses_a_profile():
    from auvsmc.interfaces.realtime import RealTimeController

    with pytest.raises(ValueError, match="surge_profile"):
        RealTimeController.from_scenario(controller("blc"), paper_scenario(surge_profile=WAVE))
