"""The torpedo family (SPEC §11): REMUS 100 and NPS AUV II with heading control and LOS
guidance, run through `simulate`, scenario files and the CLI."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from tests.in_process import cli

from auvsmc import controller, simulate
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.metrics import summary

#: A straight north-going leg from the start, 400 m long; LOS with a 20 m lookahead and a
#: reference model faster than the guidance loop (MSS's omega_n = 0.1 rad/s, made for heading
#: steps, makes the LOS loop oscillate: the reference lags the lookahead's U / Delta).
STRAIGHT = {
    "law": "los",
    "lookahead": 20.0,
    "omega_n": 0.5,
    "r_max": 0.1,
    "waypoints": [[0.0, 0.0], [400.0, 0.0]],
}
#: Heading gains for REMUS 100 at 1.5 m/s (its yaw authority K/T delta_max is 0.22 rad/s²).
BLC = {"lam": 0.5, "k": 0.1, "phi": 0.05}


def _quiet(**fields: object) -> TorpedoScenario:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return TorpedoScenario(**fields)


def test_a_vehicle_started_on_the_leg_stays_on_it_at_its_speed():
    # On the path, at U through still water: the thrust balances the drag, the rudder stays
    # at 0 and nothing moves off the leg (an equilibrium of the model and the guidance).
    sc = _quiet(speed=1.5, duration=60.0, guidance=STRAIGHT)
    res = simulate(sc, controller("blc", **BLC), seed=0)
    assert res.status == "ok", res.message
    np.testing.assert_allclose(res.u, 1.5, rtol=1e-9)
    np.testing.assert_allclose(res.cross_track, 0.0, atol=1e-9)
    np.testing.assert_allclose(res.x_n[-1], 1.5 * 60.0, rtol=1e-9)


@pytest.mark.parametrize("name", ["asmc", "blc", "exponential"])
def test_an_offset_start_converges_to_the_leg(name: str):
    # 20 m east of the leg, heading along it: LOS turns the vehicle onto the leg; at the end
    # the cross-track error is a small fraction of the offset and the heading is the leg's.
    sc = _quiet(speed=1.5, duration=200.0, guidance=STRAIGHT, start={"east": 20.0})
    gains = {"asmc": {"lam": 0.5, "eps": 0.01}, "blc": BLC, "exponential": {"lam": 0.5, "k": 0.05}}
    res = simulate(sc, controller(name, **gains[name]), seed=0)
    assert res.status == "ok", res.message
    assert abs(res.cross_track[0]) == pytest.approx(20.0)
    assert np.max(np.abs(res.cross_track[-500:])) < 0.5  # 2.5 % of the offset
    assert abs(res.psi[-1]) < 0.02


def test_ilos_holds_the_leg_in_a_cross_current_where_los_drifts():
    # A 0.3 m/s current across a north-going leg: plain LOS keeps a steady offset
    # Delta tan(asin(Vc / U)) (the crab angle it lacks), ILOS integrates it away.
    def end_offset(law: str) -> float:
        g = {**STRAIGHT, "law": law, "kappa": 1.0, "waypoints": [[0.0, 0.0], [1500.0, 0.0]]}
        sc = _quiet(
            speed=1.5, duration=600.0, guidance=g, current={"speed": 0.3, "direction": math.pi / 2}
        )
        res = simulate(sc, controller("blc", **BLC), seed=0)
        assert res.status == "ok", res.message
        return float(np.mean(res.cross_track[-2500:]))

    los, ilos = end_offset("los"), end_offset("ilos")
    expected = 20.0 * math.tan(math.asin(0.3 / 1.5))  # the kinematic offset, downstream
    assert los == pytest.approx(expected, rel=0.01)
    assert abs(ilos) < 0.1 * abs(los)


@pytest.mark.parametrize("autopilot", ["integral-smc", "mss-pid"])
def test_the_baselines_follow_the_path(autopilot: str):
    sc = _quiet(
        speed=1.5,
        duration=200.0,
        guidance=STRAIGHT,
        start={"east": 20.0},
        heading={"autopilot": autopilot},
    )
    res = simulate(sc, controller("blc", **BLC), seed=0)
    assert res.status == "ok", res.message
    assert np.max(np.abs(res.cross_track[-500:])) < 1.0


def test_npsauv_steers_with_its_opposite_rudder_sign():
    # NPS AUV II: a positive rudder turns to port; the controller works in steering
    # coordinates, so the same law converges, with rudder angles of the other sign.
    sc = _quiet(vehicle="npsauv", duration=200.0, guidance=STRAIGHT, start={"east": 20.0})
    res = simulate(sc, controller("blc", lam=0.3, k=0.02, phi=0.02), seed=0)
    assert res.status == "ok", res.message
    assert np.max(np.abs(res.cross_track[-500:])) < 1.0
    # 20 m east of a north-going leg: it must turn to port (psi < 0) first, a positive rudder
    assert res.psi[: len(res) // 4].min() < -0.1
    assert res.delta[1] > 0.0


def test_a_rudder_limit_holds_and_the_metrics_have_the_path():
    sc = _quiet(speed=1.5, duration=100.0, guidance=STRAIGHT, start={"east": 30.0})
    res = simulate(sc, controller("blc", lam=0.5, k=1.0, phi=0.05), seed=0)
    limit = math.radians(15.0)
    assert np.max(np.abs(res.delta_act)) <= limit + 1e-12
    row = summary(res)
    assert 0.0 < row["saturated_r"] < 1.0
    assert row["cte_max"] == pytest.approx(30.0, rel=1e-3)  # at the start
    assert row["cte_rms"] < row["cte_max"]
    assert 0.0 < row["progress"] < 1.0 and row["complete"] == 0.0


def test_both_engines_give_the_same_torpedo_run():
    sc = _quiet(speed=1.5, duration=4.0, guidance=STRAIGHT, start={"east": 5.0}, noise_psi=0.01)
    a = simulate(sc, controller("asmc", lam=0.5), seed=3)
    b = simulate(sc, controller("asmc", lam=0.5), seed=3, engine="python")
    for name in ("u", "v", "r", "psi", "y_e", "delta", "k_hat_1"):
        np.testing.assert_allclose(b.signals[name], a.signals[name], rtol=1e-12, atol=1e-12)


def test_a_non_positive_nominal_gain_stops_the_run_with_a_reason(monkeypatch):
    import auvsmc.sim.torpedo_inputs as family
    from auvsmc.control.heading import nomoto_nominal

    monkeypatch.setattr(family, "heading_nominal", lambda sc: nomoto_nominal(-0.5, 1.0))
    sc = _quiet(speed=1.5, duration=10.0, guidance=STRAIGHT)
    res = simulate(sc, controller("blc", **BLC), seed=0)
    assert res.status == "singular"
    assert "input gain is not positive" in res.message
    assert res.failure_time == pytest.approx(0.02)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"vehicle": "remus10"}, "vehicle: unknown preset 'remus10'.*did you mean 'remus100'"),
        ({"guidance": {"lookahead": 0.0}}, "lookahead"),
        ({"guidance": {"waypoints": [[0.0, 0.0]]}}, "at least 2"),
        ({"guidance": {"waypoints": [[0.0, 0.0], [2.0, 0.0]]}}, "switching radius"),
    ],
)
def test_bad_input_names_the_field(fields: dict, message: str):
    with pytest.raises(ValueError, match=message):
        TorpedoScenario(**fields)


def test_a_current_faster_than_the_vehicle_is_a_warning():
    with pytest.warns(UserWarning, match="current.speed"):
        TorpedoScenario(speed=1.0, current={"speed": 1.2})


def test_a_remus_file_runs_from_the_cli(tmp_path):
    path = tmp_path / "remus.toml"
    path.write_text(
        'vehicle = "remus100"\nspeed = 1.5\nduration = 20.0\n'
        "[[waypoints]]\nnorth = 0.0\neast = 0.0\n[[waypoints]]\nnorth = 200.0\neast = 0.0\n"
        "[controllers.blc]\nlam = 0.5\nk = 0.1\nphi = 0.05\n"
    )
    code, out, err = cli("validate", str(path))
    assert code == 0, err
    assert "vehicle remus100" in out + err and "2 waypoints" in out + err
    code, out, err = cli("run", str(path), "--out", str(tmp_path / "run.csv"))
    assert code == 0, err
    assert (tmp_path / "run.csv").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('vehicle = "remus"\n[controllers.blc]\n')
    code, _, err = cli("run", str(bad), "--out", str(tmp_path / "bad.csv"))
    assert code == 2 and "did you mean 'remus100'" in err
    assert not (tmp_path / "bad.csv").exists()


def _trajectory(res):
    from auvsmc.sim.manoeuvres import Trajectory

    psi = np.unwrap(res.psi)
    return Trajectory(res.t, res.u, res.v, res.r, res.x_n, res.y_e, psi, res.delta_act)


def test_the_fixed_rudder_run_is_the_turning_circle_of_the_manoeuvres():
    # The family's loop (rudder chain and servo, RK4 at Ts) and sim.manoeuvres' own
    # integrator of the same model give the same 15° turning circle of REMUS 100 at 1525 rpm.
    from auvsmc.sim.manoeuvres import circle_measures, turning_circle

    heading = {"autopilot": "fixed-rudder", "rudder_angle": math.radians(15.0)}
    sc = _quiet(duration=300.0, heading=heading, guidance=STRAIGHT)
    res = simulate(sc, controller("blc", **BLC), seed=0)
    assert res.status == "ok"
    ours = circle_measures(_trajectory(res))
    anchor = turning_circle("remus100", math.radians(15.0))
    assert ours.steady_yaw_rate == pytest.approx(anchor.steady_yaw_rate, rel=1e-3)
    assert ours.tactical_diameter == pytest.approx(anchor.tactical_diameter, rel=1e-3)
    assert ours.advance == pytest.approx(anchor.advance, rel=1e-3)
    # PythonVehicleSimulator's 6-DOF REMUS 100 (commit c717e073, docs/validation): 7.767 °/s
    assert math.degrees(ours.steady_yaw_rate) == pytest.approx(7.767, rel=0.05)
    assert ours.tactical_diameter == pytest.approx(36.82, rel=0.05)


def test_the_zigzag_run_is_the_zigzag_of_the_manoeuvres():
    from auvsmc.sim.manoeuvres import zigzag, zigzag_measures

    rudder = {"max_angle": math.radians(20.0)}
    heading = {
        "autopilot": "zigzag",
        "rudder_angle": math.radians(20.0),
        "switch_heading": math.radians(20.0),
    }
    sc = _quiet(duration=60.0, heading=heading, rudder=rudder, guidance=STRAIGHT, ts=0.005)
    res = simulate(sc, controller("blc", **BLC), seed=0)
    ours = zigzag_measures(_trajectory(res), math.radians(20.0), 1.0)
    anchor = zigzag(
        "remus100", math.radians(20.0), math.radians(20.0), duration=60.0, h=0.005,
        rudder_limit=math.radians(20.0),
    )  # fmt: skip
    assert ours.switch_times[:3] == pytest.approx(anchor.switch_times[:3], abs=0.006)
    assert ours.first_overshoot == pytest.approx(anchor.first_overshoot, rel=0.02)
    assert ours.period == pytest.approx(anchor.period, rel=0.01)
    # PythonVehicleSimulator at h = 0.005 (docs/user_guide/torpedo_validation.md): 8.115 s
    assert ours.period == pytest.approx(8.115, rel=0.05)


def test_a_baselines_gains_are_the_published_ones_unless_given():
    sc = _quiet(heading={"autopilot": "mss-pid"})
    assert sc.heading.baseline.k_sigma == 0.0 and sc.heading.baseline.k_d == 0.5
    sc = _quiet(heading={"autopilot": "integral-smc", "baseline": {"k_d": 0.8}})
    assert sc.heading.baseline.k_sigma == 0.05 and sc.heading.baseline.k_d == 0.8


def test_compare_draws_the_path_over_the_waypoints_and_the_cross_track_error(tmp_path):
    path = tmp_path / "remus.toml"
    path.write_text(
        'vehicle = "remus100"\nspeed = 1.5\nduration = 30.0\n'
        "[guidance]\nwaypoints = [[0.0, 0.0], [100.0, 0.0]]\n[start]\neast = 5.0\n"
        "[metrics]\nsteady_start = 5.0\nchattering_start = 5.0\n"
        "[controllers.blc]\nlam = 0.5\nk = 0.1\nphi = 0.05\n"
        "[controllers.asmc]\nlam = 0.5\neps = 0.01\n"
    )
    code, _, err = cli("compare", str(path), "--out", str(tmp_path / "out"), "--format", "png")
    assert code == 0, err
    for stem in ("path", "cross_track", "delta", "outputs"):
        assert (tmp_path / "out" / f"{stem}.png").stat().st_size > 1000, stem
    import csv

    with (tmp_path / "out" / "metrics.csv").open() as table:
        rows = list(csv.DictReader(table))
    assert {row["controller"] for row in rows} == {"blc", "asmc"}
    assert all(float(row["cte_max"]) == pytest.approx(5.0, rel=1e-3) for row in rows)


def test_a_plug_in_law_steers_the_torpedo_as_its_built_in_twin():
    # A law written in plain Python (the power-rate law, also built in) runs in the torpedo
    # loop through the interpreted path with its own reach: it equals the compiled built-in.
    from auvsmc import SlidingModeController

    class PowerRate(SlidingModeController):
        k: float = 0.1
        a: float = 0.5

        def reach(self, s, state):
            return tuple(-self.k * abs(si) ** self.a * math.copysign(1.0, si) for si in s)

    sc = _quiet(speed=1.5, duration=3.0, guidance=STRAIGHT, start={"east": 5.0})
    mine = simulate(sc, PowerRate(lam=0.5), seed=0)
    builtin = simulate(sc, controller("power-rate", lam=0.5, k=0.1, a=0.5), seed=0)
    assert mine.engine == "python" and builtin.engine == "compiled"
    np.testing.assert_allclose(mine.delta, builtin.delta, rtol=0, atol=1e-12)
    plain = simulate(sc, controller("blc", **BLC), seed=0)
    assert np.max(np.abs(plain.delta - mine.delta)) > 1e-4  # the law matters here


def test_a_torpedo_study_is_read_back_in_a_fresh_process(tmp_path):
    # A study's table names its family; a fresh interpreter (no scenario built yet) reads it.
    import subprocess
    import sys

    path = tmp_path / "mc.toml"
    path.write_text(
        'vehicle = "remus100"\nspeed = 1.5\nduration = 10.0\n'
        "[guidance]\nwaypoints = [[0.0, 0.0], [100.0, 0.0]]\n"
        "[metrics]\nsteady_start = 2.0\nchattering_start = 2.0\n"
        '[uncertainty]\n"start.east" = { dist = "uniform", low = -5.0, high = 5.0 }\n'
        "[controllers.blc]\nlam = 0.5\nk = 0.1\nphi = 0.05\n"
    )
    out = tmp_path / "mc.parquet"
    code, _, err = cli("montecarlo", str(path), "--runs", "3", "--out", str(out))
    assert code == 0, err
    script = f"from auvsmc import read_results; print(len(read_results({str(out)!r})))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[-1] == "3"


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_a_torpedo_result_file_plots(tmp_path, suffix: str):
    # The result's metadata names its family (or, in a CSV, its columns do): `plot` reads
    # the run back as a torpedo run and draws its heading, rudder and sliding variable.
    path = tmp_path / "remus.toml"
    path.write_text(
        'vehicle = "remus100"\nspeed = 1.5\nduration = 10.0\n'
        "[guidance]\nwaypoints = [[0.0, 0.0], [100.0, 0.0]]\n"
        "[controllers.blc]\nlam = 0.5\nk = 0.1\nphi = 0.05\n"
    )
    result = tmp_path / f"run{suffix}"
    assert cli("run", str(path), "--out", str(result))[0] == 0
    code, _, err = cli("plot", str(result), "--out", str(tmp_path / "fig"))
    assert code == 0, err
    assert (tmp_path / "fig" / "run.png").stat().st_size > 1000


def test_a_baseline_run_has_no_warnings_of_the_unused_law():
    # The file names a controller (every file does); a baseline autopilot does not run it, so
    # the law's sampling warning (BLC's paper gains at Ts = 0.02: k Ts / phi = 1.6) is not said.
    sc = _quiet(speed=1.5, duration=1.0, guidance=STRAIGHT, heading={"autopilot": "mss-pid"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert simulate(sc, controller("blc"), seed=0).status == "ok"
    with pytest.warns(UserWarning, match="discrete loop gain"):
        simulate(_quiet(speed=1.5, duration=1.0, guidance=STRAIGHT), controller("blc"), seed=0)


def test_the_papers_current_components_are_a_speed_and_direction():
    sc = _quiet(current={"x": 0.0, "y": 0.3})
    assert sc.current.speed == pytest.approx(0.3) and sc.current.direction == pytest.approx(
        math.pi / 2
    )
    assert TorpedoScenario.model_validate(sc.model_dump()) == sc  # a study re-validates it
    with pytest.raises(ValueError, match="current: give speed and direction, or x and y"):
        TorpedoScenario(current={"x": 0.1, "speed": 0.2})
    with pytest.raises(ValueError, match="omega"):
        TorpedoScenario(current={"x": 0.1, "omega": 0.2})


def test_tune_on_a_torpedo_tunes_a_law_and_the_lookahead_on_the_path_metrics(tmp_path):
    import tomllib

    path = tmp_path / "tune.toml"
    path.write_text(
        'vehicle = "remus100"\nspeed = 1.5\nduration = 20.0\n'
        "[guidance]\nlookahead = 20.0\nomega_n = 0.5\nr_max = 0.1\n"
        "waypoints = [[0.0, 0.0], [100.0, 0.0]]\n[start]\neast = 5.0\n"
        "[metrics]\nsteady_start = 5.0\nchattering_start = 5.0\n"
        '[uncertainty]\n"current.direction" = { dist = "uniform", low = 0.0, high = 6.28 }\n'
        "[controllers.blc]\nlam = 0.5\nk = 0.1\nphi = 0.05\n"
        '[tune]\ncontroller = "blc"\ntrials = 3\nsamples = 2\nholdout = 0\n'
        'objectives = ["cte_rms", "chattering_r"]\n[tune.space]\n'
        '"controllers.blc.k" = { low = 0.02, high = 0.5, log = true }\n'
        '"guidance.lookahead" = { low = 10.0, high = 40.0 }\n'
    )
    code, _, err = cli("tune", str(path), "--out", str(tmp_path / "out"))
    assert code == 0, err
    trials = pd.read_csv(tmp_path / "out" / "trials.csv")
    assert trials["guidance.lookahead"].between(10.0, 40.0).all()
    assert trials["cte_rms"].notna().all() and (trials["cte_rms"] > 0).all()
    best = tomllib.loads((tmp_path / "out" / "best.toml").read_text())
    assert 10.0 <= best["guidance"]["lookahead"] <= 40.0
