"""The plant integrator is classical RK4 (SPEC §4): order 4 on a closed-form linear system.

With both rudders held at (numerically) zero, the sway-yaw subsystem obeys the linear system
``[v', r'] = u A [v, r]``, ``psi' = r`` (eqs. (3)-(5)), whose exact solution is a matrix
exponential. The rudders are pinned by a saturation of 1e-300 rad (the kernel clips the command
to the limit), so ``u^2 B delta`` is ~1e-300 and invisible.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.linalg import expm

from auvsmc import (
    InitialState,
    RudderLimits,
    SamplingWarning,
    Scenario,
    controller,
    plant_coefficients,
    simulate,
)

U = 3.0
X0 = np.array([0.3, -0.2, 0.1])  # v, r, psi


def _exact(t: float) -> np.ndarray:
    M = np.zeros((3, 3))
    M[:2, :2] = U * np.array(plant_coefficients().A)
    M[2, 1] = 1.0
    return expm(M * t) @ X0


def _run(ts: float, duration: float, n_sub: int):
    sc = Scenario(
        variation=None,
        disturbances=(),
        noise=None,
        ts=ts,
        duration=duration,
        n_sub=n_sub,
        initial_state=InitialState(v=X0[0], r=X0[1], psi=X0[2], x_n=0.0, y=0.0),
        rudders=RudderLimits(max_angle=(1e-300, 1e-300)),
    )
    # The rudders are pinned, so the controller (and its warning that this Ts is too coarse
    # for it) does not matter here.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SamplingWarning)
        res = simulate(sc, controller("blc"), seed=0)
    assert res.status == "ok"
    assert np.max(np.abs(res.delta_s)) <= 1e-300
    assert np.max(np.abs(res.delta_b)) <= 1e-300
    return res


@pytest.mark.parametrize(("ts", "duration"), [(0.1, 2.0), (0.05, 1.0)])
def test_rk4_order_four(ts: float, duration: float) -> None:
    exact = _exact(duration)
    subs = np.array([1, 2, 4, 8])
    errors = []
    for n_sub in subs:
        res = _run(ts, duration, int(n_sub))
        assert res.t[-1] == pytest.approx(duration, abs=1e-12)
        got = np.array([res.v[-1], res.r[-1], res.psi[-1]])
        errors.append(np.max(np.abs(got - exact)))
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0), errors
    h = ts / subs
    slope = np.polyfit(np.log(h), np.log(errors), 1)[0]
    assert 3.7 < slope < 4.3, (slope, errors)


def test_rk4_whole_trajectory_accuracy() -> None:
    # Every logged sample (not only the last) is an RK4 approximation of the exact flow.
    res = _run(0.01, 2.0, 1)
    exact = np.array([_exact(t) for t in res.t])
    got = np.column_stack([res.v, res.r, res.psi])
    # Global error of RK4 with h = 0.01 on this system is ~C h^4, far below 1e-7.
    np.testing.assert_allclose(got, exact, rtol=0, atol=1e-7)


def test_kinematics_integrated_with_the_plant() -> None:
    # With v = r = 0 and psi = psi0 held, x_n and y move on a straight line at speed u.
    psi0 = 0.4
    sc = Scenario(
        variation=None,
        disturbances=(),
        noise=None,
        ts=0.1,
        duration=2.0,
        initial_state=InitialState(v=0.0, r=0.0, psi=psi0, x_n=1.0, y=-1.0),
        rudders=RudderLimits(max_angle=(1e-300, 1e-300)),
    )
    with pytest.warns(SamplingWarning):
        res = simulate(sc, controller("blc"), seed=0)
    np.testing.assert_allclose(res.x_n, 1.0 + U * math.cos(psi0) * res.t, atol=1e-12)
    np.testing.assert_allclose(res.y, -1.0 + U * math.sin(psi0) * res.t, atol=1e-12)
    np.testing.assert_allclose(res.v, 0.0, atol=1e-250)  # only the 1e-300 rudders act
    np.testing.assert_allclose(res.psi, psi0, rtol=1e-15, atol=0)
