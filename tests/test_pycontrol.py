"""python-control interfaces: the plant nlsys and its linearisation; the sampled closed loop."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

control = pytest.importorskip("control", reason="needs the 'control' extra")

from auvsmc import controller, paper_scenario, simulate  # noqa: E402
from auvsmc.interfaces.pycontrol import (  # noqa: E402
    closed_loop_system,
    plant_jacobian,
    plant_system,
)
from auvsmc.model.coefficients import TABLE1  # noqa: E402
from auvsmc.model.drag import CrossFlowDrag, cross_flow_drag  # noqa: E402

pytestmark = pytest.mark.control


def test_linearisation_at_straight_line_motion_matches_the_analytic_jacobian() -> None:
    # Forward differences with a small step: their error is about eps * |f''| (3e-8 here).
    lin = control.linearize(plant_system(), np.zeros(5), np.zeros(2), eps=1e-8)
    jx, ju = plant_jacobian(psi=0.0)
    np.testing.assert_allclose(lin.A, jx, atol=1e-6)
    np.testing.assert_allclose(lin.B, ju, atol=1e-6)
    # Hand values at psi = 0: y' = u psi + v to first order, psi' = r.
    assert jx[4, 2] == 3.0 and jx[4, 0] == 1.0 and jx[2, 1] == 1.0
    assert jx[0, 0] == pytest.approx(3.0 * -1.4776)


def test_jacobian_away_from_zero() -> None:
    x0 = np.array([0.2, -0.1, 0.6, 0.0, 0.3])
    lin = control.linearize(
        plant_system(coefficients="table1"), x0, np.array([0.05, -0.02]), eps=1e-8
    )
    jx, ju = plant_jacobian(psi=0.6, v=0.2, r=-0.1, coefficients="table1")
    np.testing.assert_allclose(lin.A, jx, atol=1e-6)
    np.testing.assert_allclose(lin.B, ju, atol=1e-6)


def _paper_response(sys: Any, t: np.ndarray) -> Any:
    """The closed loop's response on the paper's reference (y_d = 2 sin t, psi_d = sin t, with
    their derivatives) from the paper's start, at the simulation's times."""
    ref = np.vstack(
        [2 * np.sin(t), 2 * np.cos(t), -2 * np.sin(t), np.sin(t), np.cos(t), -np.sin(t)]
    )
    x0 = [0.0, 0.0, -math.pi / 6, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0]
    return control.input_output_response(sys, t, ref, X0=x0)


@pytest.mark.parametrize("name", ["asmc", "blc"])
def test_discrete_closed_loop_is_the_simulation(name: str) -> None:
    sc = paper_scenario(noise=False, disturbance=False, variation=False, duration=0.5)
    res = simulate(sc, controller(name), seed=0)
    sys = closed_loop_system(controller(name), ts=sc.ts)
    out = _paper_response(sys, res.t)
    np.testing.assert_allclose(out.states[4], res.y, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out.states[2], res.psi, rtol=0, atol=1e-12)
    # The held rudders at k + 1 are the rudders computed at k.
    np.testing.assert_allclose(out.states[8][1:], res.delta_b[:-1], rtol=0, atol=1e-9)
    if name == "asmc":
        np.testing.assert_allclose(out.states[5], res.k_hat_1, rtol=0, atol=1e-12)


def test_discrete_system_refuses_what_it_cannot_do() -> None:
    with pytest.raises(ValueError, match="euler"):
        closed_loop_system(controller("asmc", adaptation="continuous"), ts=1e-3)
    with pytest.raises(ValueError, match="ts"):
        closed_loop_system(controller("blc"), ts=0.0)


def test_discrete_system_refuses_a_plug_in_law() -> None:
    from auvsmc import BoundaryLayerSMC

    class Silent(BoundaryLayerSMC):
        def reach(self, s, state):  # type: ignore[no-untyped-def]
            return 0.0, 0.0

    # Silently running the compiled BLC instead of the subclass's law would be wrong.
    with pytest.raises(ValueError, match="built-in laws only"):
        closed_loop_system(Silent(), ts=1e-3)


@pytest.mark.parametrize("view", ["unmodelled", "nominal"])
def test_discrete_closed_loop_with_drag_is_the_simulation(view: str) -> None:
    drag = CrossFlowDrag(scale=2.0, controller=view)
    sc = paper_scenario(noise=False, disturbance=False, variation=False, duration=0.5, drag=drag)
    res = simulate(sc, controller("blc"), seed=0)
    assert not np.allclose(
        res.y,
        simulate(sc.model_copy(update={"drag": CrossFlowDrag()}), controller("blc"), seed=0).y,
        rtol=0,
        atol=1e-9,
    )
    sys = closed_loop_system(controller("blc"), ts=sc.ts, drag=drag)
    out = _paper_response(sys, res.t)
    np.testing.assert_allclose(out.states[4], res.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.states[2], res.psi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.states[8][1:], res.delta_b[:-1], rtol=0, atol=1e-9)


def test_the_plant_system_with_drag_adds_the_drag_solved_through_m() -> None:
    drag = CrossFlowDrag(scale=1.5)
    x, delta = np.array([0.4, -0.7, 0.3, 0.0, 0.1]), np.array([0.02, -0.05])
    with_drag = plant_system(drag=drag).updfcn(0.0, x, delta, None)
    without = plant_system().updfcn(0.0, x, delta, None)
    # The drag force and moment of eqs. (1)-(2), solved through Table 1's mass matrix.
    y_cf, n_cf = cross_flow_drag(x[0], x[1], drag)
    h = TABLE1
    mass = np.array([[h.m - h.Yvdot, h.m * h.xG - h.Yrdot], [h.m * h.xG - h.Nvdot, h.Iz - h.Nrdot]])
    want = np.linalg.solve(mass, [y_cf, n_cf])
    np.testing.assert_allclose(with_drag[:2] - without[:2], want, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(with_drag[2:], without[2:])  # the kinematics (5)-(7)
