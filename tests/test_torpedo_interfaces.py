"""The torpedo family through every interface (#25): the Gymnasium environment's episode, the
real-time heading controller and python-control's plant, each against `simulate`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import controller, simulate
from auvsmc.control.heading import heading_command
from auvsmc.errors import SingularControlError
from auvsmc.interfaces.realtime_heading import HeadingRealTimeController
from auvsmc.model.torpedo_dynamics import sway_yaw_linear
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.kernel import params_tuple
from auvsmc.sim.torpedo_family import TORPEDO_SPEC
from auvsmc.sim.torpedo_inputs import loop_inputs, torpedo_noise

STATES = TORPEDO_SPEC.states
#: Two legs (the switch at the corner happens within the runs below), ILOS, a reference
#: model faster than the LOS loop.
GUIDANCE = {
    "law": "ilos",
    "lookahead": 20.0,
    "kappa": 1.0,
    "omega_n": 0.5,
    "r_max": 0.1,
    "waypoints": [[0.0, 0.0], [50.0, 0.0], [50.0, 60.0]],
}
#: Noise on every measured channel, a delay, a quantum, a servo: every branch of the chain.
NOISY = {"noise_psi": 1e-3, "noise_r": 1e-3, "noise_position": 0.1}
RUDDER = {"delay": 2, "quantum": 1e-3}
GAINS = {"blc": {"lam": 0.5, "k": 0.1, "phi": 0.05}, "asmc": {"lam": 0.5, "eps": 0.01}}


def _scenario(**fields: object) -> TorpedoScenario:
    base: dict[str, object] = {
        "speed": 1.5,
        "duration": 60.0,
        "guidance": GUIDANCE,
        "start": {"east": 10.0},
        **NOISY,
    }
    return TorpedoScenario(**{**base, **fields})


# ------------------------------------------------------------------------------------------
# The Gymnasium environment
# ------------------------------------------------------------------------------------------


@pytest.mark.gym
@pytest.mark.parametrize(
    ("name", "vehicle", "surface", "rudder"),
    [
        ("blc", "remus100", "plain", RUDDER),
        ("asmc", "remus100", "integral", {**RUDDER, "max_rate": 0.3, "time_constant": 0.0}),
        ("blc", "npsauv", "plain", {"delay": 1}),
    ],
)
def test_an_env_episode_driven_by_the_law_reproduces_simulate(
    name: str, vehicle: str, surface: str, rudder: dict
) -> None:
    from auvsmc.interfaces.envs import HorizontalPlaneTrackingEnv

    sc = _scenario(vehicle=vehicle, heading={"surface": surface}, rudder=rudder)
    ctrl = controller(name, **GAINS[name])
    res = simulate(sc, ctrl, seed=3)
    assert res.status == "ok", res.message
    assert res.leg.max() == 1  # the corner is passed
    env = HorizontalPlaneTrackingEnv(sc, max_angle=1.0, lam=(0.5,))
    assert env.action_space.shape == (1,)
    assert env.observation_space.shape == (len(TORPEDO_SPEC.observation),) == (8,)
    obs, info = env.reset(seed=3)
    episode = env.unwrapped._episode
    # The built-in law on the observation (measured v, r, psi) and the episode's reference,
    # its state integrated here by forward Euler as the loop does; the action in the preset's
    # sign convention, normalized by max_angle.
    law = loop_inputs(sc, ctrl)[0]
    p = params_tuple(law.params)
    c0 = float(law.state0[0]) if law.state0.shape[0] else 0.0
    z = 0.0
    states, held, rudders, e_psi = [info["state"]], [], [], [obs[0]]
    terminated = truncated = False
    while not (terminated or truncated):
        v, r, psi = obs[3], obs[4], obs[7]
        _, cmd, rate0, z_rate = heading_command(
            law.surface, law.lam, law.law, p, law.nominal, (v, r, psi), info["reference"], (z, c0)
        )
        c0 += sc.ts * rate0
        z += sc.ts * z_rate
        obs, reward, terminated, truncated, info = env.step(np.array([law.sign * cmd]))
        states.append(info["state"])
        held.append(episode.held)
        rudders.append(info["rudders"][0])
        e_psi.append(obs[0])
        assert reward <= 0.0
    assert truncated and not terminated
    states = np.array(states)
    assert states.shape == (len(res.t), 6)
    for i, state in enumerate(STATES):
        np.testing.assert_allclose(states[:, i], res[state], rtol=0, atol=1e-9, err_msg=state)
    np.testing.assert_allclose(held, res.delta[:-1], rtol=0, atol=1e-9)
    # The position after a step is that at the next sample (a servo's, else the held angle).
    position = res.delta_act[1:] if sc.time_constant > 0 else res.delta[:-1]
    np.testing.assert_allclose(rudders, position, rtol=0, atol=1e-9)
    # The observed heading error is the measured one to the reference model's psi_d.
    psi_m = res.psi + torpedo_noise(sc, np.random.SeedSequence(3))[:, 1]
    expected = np.angle(np.exp(1j * (psi_m - res.psi_d)))
    np.testing.assert_allclose(e_psi, expected, rtol=0, atol=1e-9)


@pytest.mark.gym
def test_the_env_reference_is_the_guidance_through_the_reference_model() -> None:
    from auvsmc.interfaces.envs import HorizontalPlaneTrackingEnv

    # A zero rudder keeps the vehicle on its start line, 10 m east of a north-going leg: the
    # guidance commands a turn to port, so psi_d moves negative.
    sc = _scenario(duration=5.0, noise_psi=0.0, noise_r=0.0, noise_position=0.0)
    env = HorizontalPlaneTrackingEnv(sc, max_angle=sc.max_angle, lam=(0.5,))
    _, info = env.reset(seed=0)
    assert info["reference"] == (0.0, 0.0, 0.0)
    for _ in range(50):
        obs, _, _, _, info = env.step(np.zeros(1))
    psi_d, r_d, _ = info["reference"]
    assert psi_d < 0.0 and r_d < 0.0
    assert obs[0] == pytest.approx(-psi_d)  # e_psi = psi - psi_d, psi still 0
    assert obs[1] == pytest.approx(-r_d + 0.5 * obs[0])  # the plain surface, r = 0


# ------------------------------------------------------------------------------------------
# The real-time heading controller
# ------------------------------------------------------------------------------------------


def _fed_back(rt: HeadingRealTimeController, sc: TorpedoScenario, res, seed: int) -> np.ndarray:
    # The simulation's own states with its measurement noise, one step per sample.
    noise = torpedo_noise(sc, np.random.SeedSequence(seed))
    out = []
    for k, t in enumerate(res.t):
        x = [res[name][k] for name in STATES]
        measured = (x[0], x[1], x[2] + noise[k, 0], x[3] + noise[k, 2], x[4] + noise[k, 3],
                    x[5] + noise[k, 1])  # fmt: skip
        out.append(rt.step(t, measured))
    return np.array(out)


@pytest.mark.parametrize(
    ("autopilot", "name", "fields"),
    [
        ("smc", "asmc", {"heading": {"surface": "integral"}, "rudder": RUDDER}),
        ("smc", "blc", {"vehicle": "npsauv", "rudder": {"max_rate": 0.2, "time_constant": 0.0}}),
        ("integral-smc", "blc", {"rudder": RUDDER}),
        ("mss-pid", "blc", {}),
        ("zigzag", "blc", {"heading": {"rudder_angle": 0.2, "switch_heading": 0.2}}),
    ],
)
def test_realtime_commands_equal_simulate_on_its_own_states(
    autopilot: str, name: str, fields: dict
) -> None:
    heading = {**fields.pop("heading", {}), "autopilot": autopilot}
    sc = _scenario(heading=heading, **fields)
    ctrl = controller(name, **GAINS[name])
    res = simulate(sc, ctrl, seed=5)
    assert res.status == "ok", res.message
    if autopilot != "zigzag":  # an open-loop rudder leaves the path
        assert res.leg.max() == 1
    rt = HeadingRealTimeController.from_scenario(ctrl, sc)
    delta = _fed_back(rt, sc, res, seed=5)
    np.testing.assert_allclose(delta, res.delta, rtol=0, atol=1e-9)
    assert rt.leg == res.leg[-1]
    assert rt.sliding_variable == pytest.approx(res.s[-1], abs=1e-9)
    assert rt.heading_command == pytest.approx(res.psi_ref[-1], abs=1e-9)
    # reset() starts again: the same commands.
    rt.reset()
    np.testing.assert_array_equal(_fed_back(rt, sc, res, seed=5), delta)


def test_realtime_refuses_bad_input_in_one_line_naming_the_field() -> None:
    sc = _scenario(duration=1.0)
    rt = HeadingRealTimeController.from_scenario(controller("blc", **GAINS["blc"]), sc)
    good = (1.5, 0.0, 0.0, 0.0, 10.0, 0.0)
    first = rt.step(0.1, good)
    state = rt._memory.copy()
    cases = [
        ((0.2, (1.5, 0.0, math.nan, 0.0, 10.0, 0.0)), "measurement: r must be a finite number"),
        ((0.2, (1.5, 0.0, 0.0, 0.0, math.inf, 0.0)), "measurement: y_e must be a finite number"),
        ((0.2, (1.5, 0.0, 0.0)), "measurement: needs 6 entries (u, v, r, x_n, y_e, psi), got 3"),
        ((0.0, good), "t: must be finite and not before the last step (t = 0.1)"),
        ((math.nan, good), "t: must be finite"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")) as e:
            rt.step(*args)
        assert "\n" not in str(e.value)
    np.testing.assert_array_equal(rt._memory, state)  # a refused step changes nothing
    rt.reset()
    assert rt.step(0.1, good) == first
    with pytest.raises(TypeError, match="scenario: expected a TorpedoScenario"):
        HeadingRealTimeController.from_scenario(controller("blc"), object())  # type: ignore[arg-type]


def test_realtime_without_the_rudder_chain_returns_the_law_command() -> None:
    sc = _scenario(duration=1.0, rudder=RUDDER)
    ctrl = controller("blc", **GAINS["blc"])
    rt = HeadingRealTimeController.from_scenario(ctrl, sc, rudder=False)
    # 10 m east of the leg, heading along it: a port turn, beyond the rudder limit, unlimited
    # and undelayed here.
    delta = rt.step(0.0, (1.5, 0.0, 0.0, 0.0, 10.0, 0.0))
    assert delta == rt.command
    assert rt.servo_rate(delta, 0.0) == 0.0
    with_chain = HeadingRealTimeController.from_scenario(ctrl, sc)
    assert with_chain.step(0.0, (1.5, 0.0, 0.0, 0.0, 10.0, 0.0)) == 0.0  # delayed 2 samples
    assert with_chain.servo_rate(0.1, 0.0) == pytest.approx(0.1 / sc.time_constant)


def test_realtime_reports_a_non_positive_nominal_gain() -> None:
    sc = _scenario(duration=1.0)
    rt = HeadingRealTimeController.from_scenario(controller("blc", **GAINS["blc"]), sc)
    law = rt._inputs.law
    rt._inputs = rt._inputs._replace(law=law._replace(nominal=law.nominal._replace(gain=-1.0)))
    with pytest.raises(SingularControlError, match="input gain is not positive"):
        rt.step(0.0, (1.5, 0.0, 0.0, 0.0, 10.0, 0.0))
    assert rt.leg == 0 and rt.state == ()


# ------------------------------------------------------------------------------------------
# python-control
# ------------------------------------------------------------------------------------------


@pytest.mark.control
def test_the_nlsys_with_the_held_rudder_reproduces_the_run() -> None:
    import control

    from auvsmc.interfaces.pycontrol_torpedo import straight_running, torpedo_plant_system

    # An ideal rudder (the plant's input is the held angle), a current, 4 RK4 steps a sample.
    sc = _scenario(
        duration=15.0,
        ts=0.05,
        n_sub=4,
        current={"speed": 0.2, "direction": 1.0},
        rudder={"time_constant": 0.0},
    )
    res = simulate(sc, controller("blc", **GAINS["blc"]), seed=0)
    assert res.status == "ok", res.message
    sys = torpedo_plant_system(sc)
    assert sys.state_labels == list(STATES) and sys.input_labels == ["delta"]
    x0, u0 = straight_running(sc)
    np.testing.assert_array_equal(x0, [res[name][0] for name in STATES])
    assert u0.tolist() == [0.0]
    # Zero-order hold: one interval per sample, the held rudder constant over it.
    x, xs = x0, [x0]
    for k in range(len(res.t) - 1):
        out = control.input_output_response(
            sys,
            [res.t[k], res.t[k + 1]],
            res.delta[k],
            x,
            solve_ivp_kwargs={"rtol": 1e-11, "atol": 1e-12},
        )
        x = out.states[:, -1]
        xs.append(x)
    xs = np.array(xs)
    # RK4 at h = 0.0125 s against an adaptive solver at 1e-11: measured 7e-10 (m).
    for i, name in enumerate(STATES):
        np.testing.assert_allclose(xs[:, i], res[name], rtol=0, atol=1e-8, err_msg=name)


@pytest.mark.control
@pytest.mark.parametrize("vehicle", ["remus100", "npsauv"])
@pytest.mark.parametrize("speed", [1.0, 2.0])
def test_the_linearisation_at_straight_running_is_sway_yaw_linear(
    vehicle: str, speed: float
) -> None:
    from auvsmc.interfaces.pycontrol_torpedo import torpedo_linearization

    sc = TorpedoScenario(vehicle=vehicle, speed=speed, start={"psi": 0.7})
    lin = torpedo_linearization(sc)
    a, b = sway_yaw_linear(sc.vessel.coeffs, speed)
    scale_a, scale_b = np.abs(a).max(), np.abs(b).max()
    np.testing.assert_allclose(lin.A[1:3, 1:3] / scale_a, a / scale_a, rtol=0, atol=1e-9)
    np.testing.assert_allclose(lin.B[1:3, 0] / scale_b, b / scale_b, rtol=0, atol=1e-9)
    # Surge decouples; the kinematics at psi = 0.7 and u = U.
    np.testing.assert_allclose(lin.A[0, 1:], 0.0, atol=1e-9)
    assert lin.A[0, 0] < 0.0
    c, s = math.cos(0.7), math.sin(0.7)
    np.testing.assert_allclose(lin.A[3], [c, -s, 0, 0, 0, -speed * s], atol=1e-9)
    np.testing.assert_allclose(lin.A[4], [s, c, 0, 0, 0, speed * c], atol=1e-9)
    np.testing.assert_allclose(lin.A[5], [0, 0, 1, 0, 0, 0], atol=1e-12)


@pytest.mark.gym
@pytest.mark.parametrize("autopilot", ["smc", "mss-pid"])
def test_controller_policy_drives_the_torpedo_env_as_simulate(autopilot: str) -> None:
    # ControllerPolicy on a torpedo env: the scenario's heading controller on the observation,
    # the env's rudder chain; the episode is the simulation's run.
    from auvsmc.interfaces.envs import ControllerPolicy, HorizontalPlaneTrackingEnv

    sc = _scenario(heading={"autopilot": autopilot}, rudder=RUDDER, duration=30.0)
    ctrl = controller("blc", **GAINS["blc"])
    res = simulate(sc, ctrl, seed=4)
    env = HorizontalPlaneTrackingEnv(sc, max_angle=sc.max_angle, lam=(0.5,))
    policy = ControllerPolicy(ctrl, env)
    obs, info = env.reset(seed=4)
    states = [info["state"]]
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        states.append(info["state"])
    assert not terminated
    got = np.array(states)
    for i, name in enumerate(STATES):
        np.testing.assert_allclose(got[:, i], res[name], rtol=0, atol=1e-9, err_msg=name)
