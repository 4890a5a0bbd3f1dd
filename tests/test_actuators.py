"""The rudders as actuators (SPEC §9): servo, delay, dead band, quantum, limits, interfaces."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from auvsmc import RudderLimits, SamplingWarning, controller, paper_scenario, simulate
from auvsmc.control.controllers import PAPER_CONTROLLERS
from auvsmc.interfaces.realtime import RealTimeController
from auvsmc.model.inputs import TABLE_COEF, TABLE_U, TABLE_WIDTH
from auvsmc.model.plant import NO_FORCING, plant_derivative
from auvsmc.sim.kernel import SampleSetup, Servo, TimeInputs, integrate_sample, plant_only

EXAMPLES = Path(__file__).parent.parent / "examples"


def _nominal(**rudders: object):  # type: ignore[no-untyped-def]
    """The nominal plant and the paper's reference, no noise: runs an outside loop can repeat."""
    return paper_scenario(
        noise=False,
        disturbance=False,
        variation=False,
        duration=1.0,
        rudders=RudderLimits(**rudders),  # type: ignore[arg-type]
    )


# --- T = 0 is the ideal rudder of before ------------------------------------------------------


def test_zero_options_are_bit_identical_to_the_default() -> None:
    explicit = RudderLimits(
        time_constant=(0.0, 0.0), delay=(0, 0), dead_band=(0, 0), quantum=(0, 0)
    )
    a = simulate(paper_scenario(duration=2.0), controller("asmc"), seed=0)
    b = simulate(paper_scenario(duration=2.0, rudders=explicit), controller("asmc"), seed=0)
    for name in a.names:
        np.testing.assert_array_equal(a[name], b[name])
    # The positions of ideal rudders are the applied rudders, bit for bit; no limit acts.
    np.testing.assert_array_equal(a.delta_s_act, a.delta_s)
    np.testing.assert_array_equal(a.delta_b_act, a.delta_b)
    assert not a.saturated_s.any() and not a.saturated_b.any()


def test_ideal_rudder_limits_are_flagged_where_they_act() -> None:
    limits = {"max_angle": (0.2, 0.3), "max_rate": (5.0, 50.0)}
    res = simulate(_nominal(**limits), controller("blc"))
    d = res.delta_s_act
    step = np.abs(np.diff(np.concatenate([[0.0], d])))
    at_limit = (np.abs(d) == 0.2) | np.isclose(step, 5.0 * 1e-3, rtol=1e-12, atol=0)
    # Every sample at a bound is flagged; a flagged sample sits at a bound (saturation of the
    # input may leave the rate-limited angle inside: then its step is the rate bound).
    assert res.saturated_s.any()
    assert np.all(at_limit[res.saturated_s == 1.0])
    assert np.all(res.saturated_s[np.abs(d) == 0.2] == 1.0)


# --- the servo --------------------------------------------------------------------------------


def _servo_response(tau: float, max_rate: float, h: float, t_end: float) -> np.ndarray:
    """The servo position under a unit step of its input, by the loop's own sample step."""
    table = np.zeros((3, TABLE_WIDTH))
    table[:, TABLE_COEF : TABLE_COEF + 8] = 0.0  # no plant dynamics needed
    table[:, TABLE_U] = 3.0  # the surge speed
    ref = np.zeros((3, 6))
    servo = Servo(True, True, tau, tau, max_rate, max_rate)
    z = (0.0,) * 9
    out = [0.0]
    for _ in range(round(t_end / h)):
        setup = SampleSetup(TimeInputs(table, ref, np.zeros((1, 5)), h, 1), h, servo)
        z = integrate_sample(setup, 0, z, (1.0, 1.0), (0.0,) * 5, plant_only())
        out.append(z[7])
    return np.array(out)


def test_servo_step_response_is_the_closed_form_to_rk4_accuracy() -> None:
    tau = 0.05
    errors = []
    for h in (1e-3, 5e-4):
        pos = _servo_response(tau, math.inf, h, 0.5)
        t = np.arange(pos.size) * h
        errors.append(np.max(np.abs(pos - (1.0 - np.exp(-t / tau)))))
    # RK4's global error for delta' = (1 - delta) / T: about (h/T)^4 / 120 per unit of t / T.
    assert errors[0] < 1e-8
    assert 12.0 < errors[0] / errors[1] < 20.0  # fourth order: halving h divides it by ~16


def test_servo_rate_clip_binds() -> None:
    # (1 - delta) / T = 20 > max_rate = 2 until delta = 0.9 (t = 0.45): a ramp of slope 2,
    # exact for RK4 (a constant derivative), then the free first-order approach.
    h, tau = 1e-3, 0.05
    pos = _servo_response(tau, 2.0, h, 1.0)
    t = np.arange(pos.size) * h
    ramp = t <= 0.449
    np.testing.assert_allclose(pos[ramp], 2.0 * t[ramp], rtol=0, atol=1e-12)
    late = t >= 0.46
    np.testing.assert_allclose(
        pos[late], 1.0 - 0.1 * np.exp(-(t[late] - 0.45) / tau), rtol=0, atol=2e-4
    )


def test_in_the_loop_the_servo_follows_its_held_input() -> None:
    # Between samples the servo input u_k is held: delta_a(t_k+1) = u_k + (delta_a(t_k) - u_k)
    # exp(-Ts / T). Without quantum, dead band, delay and limits u_k is the law's command.
    tau, ts = 0.05, 1e-3
    res = simulate(_nominal(time_constant=(tau, tau)), controller("blc"), seed=0)
    decay = math.exp(-ts / tau)
    for cmd, pos in ((res.delta_s, res.delta_s_act), (res.delta_b, res.delta_b_act)):
        predicted = cmd[:-1] + (pos[:-1] - cmd[:-1]) * decay
        np.testing.assert_allclose(pos[1:], predicted, rtol=0, atol=1e-9 * np.max(np.abs(cmd)))
    assert res.delta_s_act[0] == 0.0 and res.delta_b_act[0] == 0.0


def _servo_inputs(res, tau: float, ts: float) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    # u_k recovered from the positions by the closed form of the held-input response.
    decay = math.exp(-ts / tau)
    return tuple(  # type: ignore[return-value]
        (pos[1:] - decay * pos[:-1]) / (1.0 - decay) for pos in (res.delta_s_act, res.delta_b_act)
    )


def test_delay_shifts_the_applied_command_by_exactly_delay_samples() -> None:
    tau, ts, delay = 0.05, 1e-3, 7
    res = simulate(_nominal(time_constant=(tau, tau), delay=(delay, 3)), controller("asmc"))
    u_s, u_b = _servo_inputs(res, tau, ts)
    scale = np.max(np.abs(res.delta_s))
    np.testing.assert_allclose(u_s[:delay], 0.0, atol=1e-6 * scale)
    np.testing.assert_allclose(u_s[delay:], res.delta_s[: -1 - delay], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(u_b[3:], res.delta_b[: -1 - 3], rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("rudder", [0, 1])
@pytest.mark.parametrize("option", ["delay", "dead_band", "quantum"])
def test_an_option_on_one_rudder_acts_on_that_rudder(option: str, rudder: int) -> None:
    # Each chain step of SPEC §9 on one rudder alone (no servo, the other rudder ideal), checked
    # against its definition on the applied angle; the ideal run shows the check can fail.
    value = {"delay": 3 - 2 * rudder, "dead_band": 0.05, "quantum": 0.02}[option]  # delay 3, 1
    pair = [0, 0] if option == "delay" else [0.0, 0.0]
    pair[rudder] = value
    ideal = simulate(_nominal(), controller("asmc"), seed=0)
    res = simulate(_nominal(**{option: tuple(pair)}), controller("asmc"), seed=0)
    name = ("delta_s", "delta_b")[rudder]
    before, after = ideal[name], res[name]
    if option == "delay":  # u_k = q_(k - delay), 0 before the first command arrives
        assert before[0] != 0.0
        np.testing.assert_array_equal(after[:value], 0.0)
        assert after[value] != 0.0
    elif option == "dead_band":  # |q| < dead_band gives 0
        inside = (np.abs(before) > 0.0) & (np.abs(before) < value)
        assert inside.any()
        assert not ((np.abs(after) > 0.0) & (np.abs(after) < value)).any()
    else:  # q = quantum round(delta_c / quantum)
        assert not np.allclose(before / value, np.rint(before / value), rtol=0, atol=1e-9)
        np.testing.assert_allclose(after / value, np.rint(after / value), rtol=0, atol=1e-9)


@pytest.mark.parametrize("quantum", [5e-324, 1e-310, 1e-300])
def test_a_quantum_finer_than_the_float_spacing_leaves_the_command_as_it_is(
    quantum: float,
) -> None:
    # Issue 22, found fuzzing the CLI: quantum = 5e-324 made command / quantum overflow to inf,
    # so the rudders were inf and the run "diverged" with a NaN state at its first sample. A
    # quantum this fine rounds nothing a double can hold: the run is the ideal one.
    ideal = simulate(_nominal(), controller("asmc"), seed=0)
    res = simulate(_nominal(quantum=(quantum, quantum)), controller("asmc"), seed=0)
    assert res.status == "ok", res.message
    np.testing.assert_allclose(res.delta_s, ideal.delta_s, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.delta_b, ideal.delta_b, rtol=1e-9, atol=1e-12)


def test_dead_band_and_quantum_through_the_real_time_controller() -> None:
    # The real-time controller returns the held servo input u_k itself, so the chain can be
    # checked exactly against its definition, command by command.
    quantum, band, limit = 0.05, 0.12, 0.5
    rudders = RudderLimits(
        max_angle=(limit, limit),
        time_constant=(0.05, 0.05),
        delay=(2, 0),
        dead_band=(band, band),
        quantum=(quantum, quantum),
    )
    rt = RealTimeController(controller("blc"), ts=1e-3, rudders=rudders)
    rng = np.random.default_rng(3)
    commands, held = [], []
    for k in range(200):
        psi, y = rng.uniform(-3e-3, 3e-3), rng.uniform(-3e-3, 3e-3)
        held.append(rt.step(k * 1e-3, (0.0, 0.0, psi, y), (0, 0, 0, 0, 0, 0)))
        commands.append(rt.command)
    cmd, out = np.array(commands), np.array(held)

    def chain(c: np.ndarray) -> np.ndarray:
        q = quantum * np.rint(c / quantum)
        q[np.abs(q) < band] = 0.0
        return np.clip(q, -limit, limit)

    assert np.any(np.abs(chain(cmd[:, 1])) == 0.0) and np.any(np.abs(cmd[:, 1]) > limit)
    np.testing.assert_array_equal(out[:2, 0], 0.0)  # nothing arrived yet
    np.testing.assert_array_equal(out[2:, 0], chain(cmd[:-2, 0]))
    np.testing.assert_array_equal(out[:, 1], chain(cmd[:, 1]))
    np.testing.assert_allclose(out / quantum, np.rint(out / quantum), atol=1e-9)


# --- validation -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fields", "fragment"),
    [
        ({"time_constant": (-0.1, 0.0)}, "time_constant"),
        ({"dead_band": (0.0, -1.0)}, "dead_band"),
        ({"quantum": (-0.01, 0.0)}, "quantum"),
        ({"delay": (1.5, 0)}, "delay"),
        ({"delay": (-1, 0)}, "delay"),
        ({"delay": (10_001, 0)}, "delay"),
        ({"max_angle": (0.3, 0.3), "quantum": (0.31, 0.0)}, r"quantum\[0\]: must be at most"),
        ({"max_angle": (0.3, 0.2), "dead_band": (0.0, 0.25)}, r"dead_band\[1\]: must be at most"),
    ],
)
def test_bad_actuator_fields_are_refused_by_name(fields: dict, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        RudderLimits(**fields)


def test_a_stiff_servo_warns_and_names_the_fix() -> None:
    sc = _nominal(time_constant=(1.5e-3, 0.0))
    with pytest.warns(SamplingWarning, match=r"time_constant\[0\].*n_sub >= 2"):
        simulate(sc, controller("blc"), seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(sc.model_copy(update={"n_sub": 2}), controller("blc"), seed=0)


def test_rudders_at_their_limit_for_most_of_the_run_say_so() -> None:
    sc = paper_scenario(duration=1.0, rudders=RudderLimits(max_angle=(1e-6, 1e-6)))
    res = simulate(sc, controller("asmc"), seed=0)
    assert "rudders at a limit" in res.message
    from auvsmc.sim.metrics import summary

    row = summary(res)
    assert row["saturated_s"] > 0.9 and row["saturated_b"] > 0.9
    assert "rudders at a limit" not in simulate(_nominal(), controller("asmc")).message


# --- every interface agrees with simulate -----------------------------------------------------

ACTUATED = {
    "max_angle": (4.0, 8.0),
    "max_rate": (400.0, 300.0),
    "time_constant": (0.02, 0.03),
    "delay": (3, 2),
    "dead_band": (0.01, 0.0),
    "quantum": (0.005, 0.002),
}


def test_real_time_controller_with_a_servo_in_an_outside_loop_agrees() -> None:
    sc = _nominal(**ACTUATED)
    res = simulate(sc, controller("asmc"), seed=0)
    rt = RealTimeController(controller("asmc"), ts=sc.ts, rudders=sc.rudders)
    rt.warmup()
    coef, ts = rt.coefficients, sc.ts

    def f(z: np.ndarray, u: tuple[float, float]) -> np.ndarray:
        plant = plant_derivative(z[0], z[1], z[2], (z[5], z[6]), coef, 3.0, NO_FORCING)
        return np.array([*plant, *rt.servo_rate(u, (z[5], z[6]))])

    z = np.array([0.0, 0.0, -math.pi / 6, 0.0, 0.8, 0.0, 0.0])
    ys, positions = [], []
    for k in range(len(res)):
        ref = tuple(sc.packed.ref_grid[k])
        u = rt.step(k * ts, (z[0], z[1], z[2], z[4]), ref)
        ys.append(z[4])
        positions.append(z[5:].copy())
        k1 = f(z, u)
        k2 = f(z + 0.5 * ts * k1, u)
        k3 = f(z + 0.5 * ts * k2, u)
        k4 = f(z + ts * k3, u)
        z = z + ts / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(ys, res.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(positions)[:, 0], res.delta_s_act, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(positions)[:, 1], res.delta_b_act, rtol=0, atol=1e-9)


def test_python_control_loop_with_actuators_agrees() -> None:
    control = pytest.importorskip("control")
    from auvsmc.interfaces.pycontrol import closed_loop_system

    sc = _nominal(**ACTUATED)
    res = simulate(sc, controller("blc"), seed=0)
    system = closed_loop_system(controller("blc"), ts=sc.ts, rudders=sc.rudders)
    x0 = np.zeros(system.nstates)
    x0[:5] = sc.packed.x0
    out = control.input_output_response(
        system, res.t, sc.packed.ref_grid.T, X0=x0, return_states=True
    )
    np.testing.assert_allclose(out.states[4], res.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.outputs[4], res.delta_s_act, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.outputs[5], res.delta_b_act, rtol=0, atol=1e-9)


def test_gymnasium_env_with_actuators_agrees() -> None:
    pytest.importorskip("gymnasium")
    from auvsmc.interfaces.envs import ControllerPolicy, HorizontalPlaneTrackingEnv

    sc = paper_scenario(duration=1.0, rudders=RudderLimits(**ACTUATED))  # type: ignore[arg-type]
    res = simulate(sc, controller("asmc"), seed=5)
    env = HorizontalPlaneTrackingEnv(sc)
    policy = ControllerPolicy(controller("asmc"), env)
    obs, info = env.reset(seed=5)
    ys, positions = [info["state"][4]], [info["rudders"]]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        ys.append(info["state"][4])
        positions.append(info["rudders"])
        done = terminated or truncated
    np.testing.assert_allclose(ys, res.y, rtol=0, atol=1e-9)
    # info["rudders"] after step k is the servo position at t_k+1.
    np.testing.assert_allclose(np.array(positions)[1:, 0], res.delta_s_act[1:], atol=1e-9)


def test_warmup_makes_the_first_step_use_the_compiled_loop() -> None:
    # In a fresh interpreter (no step compiled or loaded yet): before warmup the compiled step
    # has no machine code; after it, it has, and the first step adds none.
    script = textwrap.dedent(
        """
        from auvsmc import controller
        from auvsmc.interfaces import realtime, realtime_step
        rt = realtime.RealTimeController(controller("asmc"), ts=1e-3)
        before = len(realtime_step.realtime_step.signatures)
        rt.warmup()
        after = len(realtime_step.realtime_step.signatures)
        state = rt.state
        rt.step(0.0, (0.0, 0.0, 0.1, 0.5), (0, 0, 0, 0, 0, 0))
        print(before, after, len(realtime_step.realtime_step.signatures), rt.compiled, state)
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out.split(maxsplit=4) == ["0", "1", "1", "True", "(0.0, 0.0)"]


# --- the shipped scenario ---------------------------------------------------------------------


@pytest.mark.parametrize("name", PAPER_CONTROLLERS)
def test_realistic_rudders_example_runs_ok_for_every_paper_law(name: str) -> None:
    from auvsmc.files import scenario_file

    loaded = scenario_file.load(EXAMPLES / "realistic_rudders.toml")
    res = simulate(loaded.scenario, loaded.controllers[name], seed=loaded.seed)
    assert res.status == "ok", res.message
    assert np.max(np.abs(res.delta_s_act)) <= 0.35 and np.max(np.abs(res.delta_b_act)) <= 0.35
    steady = res.t >= 15.0
    assert np.sqrt(np.mean(res.e_y[steady] ** 2)) < 0.02  # tracks the lane change
