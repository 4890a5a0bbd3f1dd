"""The real-time controller: the simulation's own step, driven by an outside loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import (
    BoundaryLayerSMC,
    CrossFlowDrag,
    SlidingModeController,
    controller,
    paper_scenario,
    simulate,
)
from auvsmc.interfaces.realtime import (
    NonFiniteControlError,
    RealTimeController,
    SingularControlError,
)
from auvsmc.model.coefficients import TABLE1, HydrodynamicCoefficients
from auvsmc.model.drag import DragTuple, plant_drag
from auvsmc.model.plant import NO_FORCING, Forcing, plant_derivative


def _loop(
    rt: RealTimeController, n: int, x0: list[float], drag: DragTuple | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """A caller's fixed-rate loop: the nominal plant by RK4 (written here), rudders held; with
    ``drag`` (a scenario's packed drag) the plant has the simulation's cross-flow drag."""
    ts = rt.ts
    x = np.array(x0, dtype=float)
    deltas, states = [], []

    def f(x: np.ndarray, d: tuple[float, float]) -> np.ndarray:
        on, d_v, d_r = plant_drag(float(x[0]), float(x[1]), drag)
        forcing = Forcing(d_v, d_r, 0.0, 0.0) if on else NO_FORCING
        return np.array(
            plant_derivative(x[0], x[1], x[2], (d[0], d[1]), rt.coefficients, 3.0, forcing)
        )

    for k in range(n):
        t = k * ts
        ref = (
            2 * math.sin(t),
            2 * math.cos(t),
            -2 * math.sin(t),
            math.sin(t),
            math.cos(t),
            -math.sin(t),
        )
        d = rt.step(t, (x[0], x[1], x[2], x[4]), ref)
        deltas.append(d)
        states.append(x.copy())
        k1 = f(x, d)
        k2 = f(x + 0.5 * ts * k1, d)
        k3 = f(x + 0.5 * ts * k2, d)
        k4 = f(x + ts * k3, d)
        x = x + ts / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(deltas), np.array(states)


@pytest.mark.parametrize("name", ["asmc", "blc", "bartoszewicz-2", "super-twisting"])
def test_outside_loop_reproduces_the_simulation(name: str) -> None:
    sc = paper_scenario(noise=False, disturbance=False, variation=False, duration=1.0)
    res = simulate(sc, controller(name), seed=0)
    rt = RealTimeController(controller(name), ts=sc.ts)
    x0 = [0.0, 0.0, -math.pi / 6, 0.0, 0.8]
    deltas, states = _loop(rt, len(res), x0)
    np.testing.assert_allclose(deltas[:, 0], res.delta_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(deltas[:, 1], res.delta_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(states[:, 4], res.y, rtol=0, atol=1e-12)
    rt.reset()
    assert rt.state == tuple(controller(name).initial_state())


_X0 = [0.0, 0.0, -math.pi / 6, 0.0, 0.8]
# Table 1 with a heavier vehicle: its own A, B and its own mass matrix M, which the drag is
# solved through (Table 1's M would give another drag acceleration).
_HEAVIER = HydrodynamicCoefficients(m=TABLE1.m * 1.2)


@pytest.mark.parametrize("coefficients", ["printed", _HEAVIER], ids=["printed", "heavier"])
@pytest.mark.parametrize("view", ["unmodelled", "nominal"])
def test_outside_loop_with_drag_reproduces_the_simulation(view: str, coefficients: object) -> None:
    # SPEC §10a: the controller models the drag exactly as the simulation's does, and the
    # outside loop's plant is the simulation's (its drag packed by the scenario).
    drag = CrossFlowDrag(scale=2.0, controller=view)
    sc = paper_scenario(
        noise=False,
        disturbance=False,
        variation=False,
        duration=1.0,
        drag=drag,
        coefficients=coefficients,
    )
    res = simulate(sc, controller("asmc"), seed=0)
    without = simulate(sc.model_copy(update={"drag": CrossFlowDrag()}), controller("asmc"), seed=0)
    assert np.max(np.abs(res.y - without.y)) > 1e-6  # the plant's drag matters here
    rt = RealTimeController(controller("asmc"), ts=sc.ts, coefficients=coefficients, drag=drag)
    deltas, states = _loop(rt, len(res), _X0, sc.packed.drag)
    np.testing.assert_allclose(deltas[:, 0], res.delta_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(deltas[:, 1], res.delta_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(states[:, 4], res.y, rtol=0, atol=1e-9)
    if view == "nominal":
        # The modelled drag matters to the controller: left out, the rudders differ.
        blind = RealTimeController(controller("asmc"), ts=sc.ts, coefficients=coefficients)
        blind_deltas, _ = _loop(blind, len(res), _X0, sc.packed.drag)
        assert np.max(np.abs(blind_deltas[:, 1] - res.delta_b)) > 1e-6


def _commands(rt: RealTimeController, measurements: np.ndarray) -> np.ndarray:
    # Every output of each step on the same measurements: held rudders, command, sliding
    # variables and next state.
    rows = []
    for k, m in enumerate(measurements):
        t = k * rt.ts
        ref = (2 * math.sin(t), 2 * math.cos(t), -2 * math.sin(t), math.sin(t), math.cos(t), 0.0)
        held = rt.step(t, tuple(m), ref)
        rows.append([*held, *rt.command, *rt.sliding_variables, *rt.state])
    return np.array(rows)


def _measurements() -> np.ndarray:
    # v, r, psi, y well away from the singular heading, with sway and yaw rate large enough
    # for the drag (quadratic in them) to change the command well beyond rounding.
    rng = np.random.default_rng(7)
    n = 200
    return np.column_stack(
        [
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-1.0, 1.0, n),
            rng.uniform(-1.0, 1.0, n),
            rng.uniform(-1.0, 1.0, n),
        ]
    )


def test_an_unmodelled_drag_leaves_the_commands_bit_identical() -> None:
    measurements = _measurements()
    plain = _commands(RealTimeController(controller("asmc"), ts=1e-3), measurements)
    for drag in (
        None,
        CrossFlowDrag(scale=2.0),  # "unmodelled", the default view
        CrossFlowDrag(scale=2.0, controller="unmodelled", h=0.3),
        CrossFlowDrag(scale=0.0, controller="nominal"),  # no drag at all
    ):
        rt = RealTimeController(controller("asmc"), ts=1e-3, drag=drag)
        np.testing.assert_array_equal(_commands(rt, measurements), plain)
    modelled = RealTimeController(
        controller("asmc"), ts=1e-3, drag=CrossFlowDrag(scale=2.0, controller="nominal")
    )
    assert np.max(np.abs(_commands(modelled, measurements)[:, 2:4] - plain[:, 2:4])) > 1e-3


def test_a_plug_in_law_models_the_drag_as_the_compiled_step() -> None:
    # A plug-in runs the same step through the interpreter (auvsmc._jit.interpreted): the
    # drag's plain-Python form must then act as the compiled one.
    class PythonBlc(BoundaryLayerSMC):
        def reach(self, s, state):  # type: ignore[no-untyped-def]
            return super().reach(s, state)

    drag = CrossFlowDrag(scale=2.0, controller="nominal")
    measurements = _measurements()
    compiled = _commands(RealTimeController(BoundaryLayerSMC(), ts=1e-3, drag=drag), measurements)
    plug_in = RealTimeController(PythonBlc(), ts=1e-3, drag=drag)
    np.testing.assert_allclose(_commands(plug_in, measurements), compiled, rtol=1e-12, atol=1e-12)
    assert not plug_in.compiled
    blind = _commands(RealTimeController(PythonBlc(), ts=1e-3), measurements)
    assert np.max(np.abs(blind[:, 2:4] - compiled[:, 2:4])) > 1e-3


def test_plug_in_law_and_limits() -> None:
    class Linear(SlidingModeController):
        def reach(self, s, state):  # type: ignore[no-untyped-def]
            return -10.0 * s[0], -10.0 * s[1]

    rt = RealTimeController(Linear(), ts=1e-3, max_angle=(0.5, 0.5), max_rate=(100.0, 100.0))
    d = rt.step(0.0, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))
    assert all(abs(v) <= 0.1 + 1e-12 for v in d)  # rate limit from rest: 100 * 1e-3
    assert rt.sliding_variables[0] == pytest.approx(3 * math.sin(0.1) + 5.0)


def test_singular_measurement_raises() -> None:
    rt = RealTimeController(controller("blc"), ts=1e-3)
    with pytest.raises(SingularControlError, match="singular"):
        rt.step(0.0, (0.0, 0.0, math.pi / 2, 0.0), (0, 0, 0, 0, 0, 0))


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"ts": 0}, "ts"),
        ({"ts": float("nan")}, "ts"),
        ({"ts": 1e-3, "max_angle": (0, 1)}, "max_angle"),
    ],
)
def test_bad_arguments(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        RealTimeController(controller("blc"), **kwargs)


def test_continuous_adaptation_is_refused() -> None:
    with pytest.raises(ValueError, match="euler"):
        RealTimeController(controller("asmc", adaptation="continuous"), ts=1e-3)


def test_a_nan_measurement_or_a_time_going_backwards_is_refused() -> None:
    # Issue 11 item 22: a NaN from a sensor used to give (nan, nan) rudders without a word,
    # and a time that went backwards was accepted.
    rt = RealTimeController(controller("asmc"), ts=1e-3)
    before = rt.state
    with pytest.raises(ValueError, match="measurement: psi must be a finite number"):
        rt.step(0.0, (0.0, 0.0, math.nan, 1.0), (0, 0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match="reference: psi_d' must be a finite number"):
        rt.step(0.0, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, math.inf, 0))
    with pytest.raises(ValueError, match="measurement: needs 4 entries"):
        rt.step(0.0, (0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))
    assert rt.state == before
    rt.step(0.5, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match="t: must be finite and not before the last step"):
        rt.step(0.25, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))
    rt.step(0.5, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))  # the same time again is allowed
    rt.reset()
    rt.step(0.0, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))  # reset starts the clock again


def test_sampling_advice_never_suggests_an_impossible_sample_time() -> None:
    # Issue 11 item 20: phi = 5e-324 gave "use Ts < 0".
    from auvsmc import BoundaryLayerSMC

    (reason,) = BoundaryLayerSMC(phi=5e-324).sampling_warnings(1e-3)
    assert "use Ts <" not in reason and "use phi > k Ts = 0.008" in reason
    (reason,) = BoundaryLayerSMC(phi=0.001).sampling_warnings(1e-3)
    assert "use Ts < 0.000125 (or phi > k Ts = 0.008)" in reason


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"ts": True}, "ts: must be a finite number > 0, got True"),
        ({"ts": "0.001"}, "ts: must be a finite number > 0, got '0.001'"),
        ({"ts": 1e-3, "surge_speed": math.inf}, "surge_speed: must be a finite number > 0"),
        ({"ts": 1e-3, "singular_tol": 2}, "singular_tol: must be a number in (0, 1)"),
        ({"ts": 1e-3, "singular_tol": 1.0}, "singular_tol: must be a number in (0, 1)"),
        ({"ts": 1e-3, "singular_tol": False}, "singular_tol: must be a number in (0, 1)"),
        ({"ts": 1e-3, "max_angle": (True, 1.0)}, "max_angle: must be two numbers > 0"),
        ({"ts": 1e-3, "max_rate": (math.nan, 1.0)}, "max_rate: must be two numbers > 0"),
        ({"ts": 1e-3, "max_rate": 5.0}, "max_rate: must be two numbers > 0"),
        ({"ts": 1e-3, "rudders": (0.4, 0.4)}, "rudders: expected a RudderLimits"),
        ({"ts": 1e-3, "drag": {"scale": 2.0}}, "drag: expected a CrossFlowDrag or None, got dict"),
        ({"ts": 1e-3, "drag": 2.0}, "drag: expected a CrossFlowDrag or None, got float"),
        ({"ts": 1e-3, "drag": "nominal"}, "drag: expected a CrossFlowDrag or None, got str"),
    ],
)
def test_construction_arguments_are_checked(kwargs: dict, message: str) -> None:
    # Issue 22 item 17: singular_tol=2 made every step raise, ts=True was a sample time of 1.
    with pytest.raises((ValueError, TypeError)) as caught:
        RealTimeController(controller("asmc"), **kwargs)
    assert str(caught.value).startswith(message)


def test_a_non_finite_reset_state_is_refused() -> None:
    # Issue 22 item 17: reset(state=(nan, nan)) was accepted and every step then gave (nan, nan).
    rt = RealTimeController(controller("asmc"), ts=1e-3)
    with pytest.raises(ValueError, match="state: k_hat_2 must be a finite number, got nan"):
        rt.reset(state=(0.5, math.nan))
    with pytest.raises(ValueError, match="state: needs 2 entries"):
        rt.reset(state=(0.5,))
    with pytest.raises(ValueError, match="hold: delta_b must be a finite number"):
        rt.hold(0.0, math.inf)
    assert rt.state == (0.0, 0.0)


@pytest.mark.parametrize(
    ("measurement", "state"),
    [
        ((1e308, 1e308, 0.1, 1e308), None),  # the command overflows
        ((0.0, 1e200, 0.1, 0.0), None),  # the command is finite, Khat's update overflows
        ((0.0, 0.0, 0.1, 1.0), (1e308, 1e308)),  # a huge (finite) state given to reset
    ],
)
def test_a_non_finite_command_raises_and_keeps_the_state(
    measurement: tuple[float, ...], state: tuple[float, float] | None
) -> None:
    # Issue 22 item 17: a measurement of 1e308 returned (nan, nan) without a word: every step
    # now returns finite rudders or raises, with the controller as it was before the step.
    rt = RealTimeController(controller("asmc"), ts=1e-3, max_angle=(0.4, 0.4))
    rt.reset(state)
    if state is None:  # a first step, so that there is a command to keep
        rt.step(0.0, (0.0, 0.0, 0.1, 1.0), (0, 0, 0, 0, 0, 0))
    before = (rt.state, rt.command)
    with pytest.raises(NonFiniteControlError, match=r"t = 0\.001: .* not finite") as caught:
        rt.step(1e-3, measurement, (0, 0, 0, 0, 0, 0))
    assert isinstance(caught.value, ValueError)
    assert "measurement (v, r, psi, y)" in str(caught.value)
    assert (rt.state, rt.command) == before
    rt.reset()
    assert all(math.isfinite(d) for d in rt.step(0.0, (0.0, 0.0, 0.1, 1.0), (0,) * 6))
