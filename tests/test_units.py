"""Physical units (issue 24 §2, SPEC §10b): a vehicle in SI, and the round trip to the prime system.

The reference is the normalized run mapped through the SNAME prime system by hand here (time
``L/U``, positions ``L``, ``v`` ``U``, ``r`` ``U/L``, accelerations ``U²/L`` and ``U²/L²``), not
the package's own scaling. With ``L`` and ``U`` powers of two every scaling is exact in binary
floating point (the SI run equals the mapped run bit for bit, measured); with other values
the scalings round, and the runs still agree to 1e-12 relative (the issue's tolerance).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from tests.episodes import policy_episode

import auvsmc
from auvsmc import controller, paper_scenario, simulate
from auvsmc.errors import ConfigError, InputError
from auvsmc.model.coefficients import TABLE1, PlantCoefficients
from auvsmc.model.plant import PAPER_SPEC

SIGNALS = ("v", "r", "psi", "x_n", "y", "s_1", "s_2", "delta_s", "delta_b", "d_v", "d_r")


def _factors(length: float, speed: float) -> dict[str, float]:
    """Prime -> SI factor of each signal (SPEC §10b), written out independently."""
    time, rate = length / speed, speed / length
    return {
        "t": time,
        "v": speed,
        "r": rate,
        "psi": 1.0,
        "x_n": length,
        "y": length,
        "s_1": speed,
        "s_2": rate,
        "delta_s": 1.0,
        "delta_b": 1.0,
        "d_v": speed**2 / length,
        "d_r": rate**2,
    }


def _si_scenario(length: float, speed: float, **fields: Any) -> auvsmc.Scenario:
    """The paper's scenario stated in SI for a hull of ``length`` at ``speed`` (m/s), every
    number mapped from the normalized one by hand."""
    time = length / speed
    f = _factors(length, speed)
    normalized = paper_scenario(**fields).settings()
    ref = normalized["reference"]
    for channel in ("y", "psi"):
        for term in ref[channel]:
            term["amplitude"] *= f[channel]
            term["omega"] /= time
    normalized["initial_state"] = {k: v * f[k] for k, v in normalized["initial_state"].items()}
    normalized["variation"]["omega"] /= time
    for d in normalized["disturbances"]:
        d["start"] *= time
        d["stop"] *= time
        d["channels"] = [d["channels"][0] * f["d_v"], d["channels"][1] * f["d_r"]]
    normalized.update(
        vehicle={"units": "SI", "length": length, "speed": speed},
        surge_speed=3.0 * speed,
        duration=normalized["duration"] * time,
        ts=normalized["ts"] * time,
    )
    return auvsmc.Scenario.model_validate(normalized)


def _si_controller(name: str, length: float, speed: float) -> auvsmc.SlidingModeController:
    """The paper's controller ``name`` with its gains mapped to SI (per channel: the surfaces
    scale by ``U`` and ``U/L``, time by ``L/U``)."""
    time = length / speed
    c = (speed, speed / length)
    params = controller(name).model_dump(exclude={"label"})
    params["lam"] = tuple(x / time for x in params["lam"])
    if name.startswith("bartoszewicz"):
        params["k1"] = tuple(x / time for x in params["k1"])
        params["k2"] = tuple(x * ci / time for x, ci in zip(params["k2"], c, strict=True))
        params["s0"] = tuple(x * ci for x, ci in zip(params["s0"], c, strict=True))
    elif name == "blc":
        assert c[0] == c[1], "one phi for both channels needs L = 1"
        params["k"] = tuple(x * ci / time for x, ci in zip(params["k"], c, strict=True))
        params["phi"] *= c[0]
    elif name == "asmc":
        assert c[0] == c[1], "one eps and the norm ||S|| need L = 1"
        params["eps"] *= c[0]
        params["alpha"] = tuple(x / c[0] for x in params["alpha"])
        params["omega"] /= time**2 * c[0] ** 2
        params["k_hat0"] = tuple(x / time for x in params["k_hat0"])
    return controller(name, **params)


def _mismatch(si: auvsmc.SimulationResult, prime: auvsmc.SimulationResult, f: dict) -> float:
    """Largest relative difference between the SI run and the mapped prime run."""
    assert si.status == prime.status == "ok"
    assert len(si.t) == len(prime.t)
    worst = float(np.max(np.abs(si.t - f["t"] * prime.t)) / si.t[-1])
    for name in SIGNALS:
        mapped = f[name] * prime[name]
        scale = float(np.max(np.abs(mapped)))
        worst = max(worst, float(np.max(np.abs(si[name] - mapped))) / scale)
    return worst


@pytest.mark.parametrize(
    ("name", "length", "speed"),
    [
        ("bartoszewicz-1", 2.0, 4.0),
        ("bartoszewicz-2", 0.5, 2.0),
        ("asmc", 1.0, 2.0),
        ("blc", 1.0, 0.5),
    ],
)
def test_an_si_run_is_the_normalized_run_mapped_through_the_prime_system(name, length, speed):
    prime = simulate(paper_scenario(), controller(name), seed=3)
    si = simulate(_si_scenario(length, speed), _si_controller(name, length, speed), seed=3)
    assert _mismatch(si, prime, _factors(length, speed)) <= 1e-12


@pytest.mark.parametrize(
    ("name", "length", "speed"),
    [("bartoszewicz-1", 1.6, 1.5), ("bartoszewicz-2", 5.3, 1.5), ("asmc", 1.0, 1.5)],
)
def test_the_round_trip_at_a_length_and_speed_that_are_not_powers_of_two(name, length, speed):
    # REMUS-like L = 1.6 m at U = 1.5 m/s, NPS AUV II's 5.3 m: the scalings round, and the
    # runs differ by that rounding only (measured: at most 1.2e-13 over 20 000 samples).
    prime = simulate(paper_scenario(), controller(name), seed=0)
    si = simulate(_si_scenario(length, speed), _si_controller(name, length, speed), seed=0)
    assert _mismatch(si, prime, _factors(length, speed)) <= 1e-12


def test_the_spec_scales_signals_as_the_prime_system_does():
    f = _factors(1.6, 1.5)
    for name in ("t", *SIGNALS, "y_d", "e_psi", "y_m"):
        base = name.removesuffix("_d").removesuffix("_m").removeprefix("e_")
        assert PAPER_SPEC.scale(name, 1.6, 1.5) == pytest.approx(f[base], rel=1e-15)


def test_the_paper_vehicle_at_one_metre_is_the_paper_run_read_in_si():
    # With L = 1 m the prime coefficients are already SI (per metre): u = 3 m/s is 3 body
    # lengths per second, and the run is the paper's, bit for bit.
    paper = simulate(paper_scenario(), controller("asmc"), seed=0)
    si_sc = paper_scenario(vehicle={"units": "SI", "length": 1.0, "speed": 3.0})
    assert si_sc.surge_speed == 3.0
    si = simulate(si_sc, controller("asmc"), seed=0)
    for name in SIGNALS:
        np.testing.assert_array_equal(si[name], paper[name])
    assert si.spec.unit("y") == "m" and si.spec.unit("t") == "s"
    assert paper.spec.unit("y") == "normalized"


def test_prime_matrices_made_dimensional_agree_with_the_dimensional_table1_set():
    # Two routes to A, B in SI: the prime matrices scaled by L (eqs. (3)-(4)), and Table 1
    # made dimensional (½ rho L^k) and solved through eqs. (1)-(2).
    length, rho = 5.3, 1025.0
    by_matrices = TABLE1.to_plant().dimensional(length).as_array()
    by_table = TABLE1.dimensional(length, rho).to_plant().as_array()
    np.testing.assert_allclose(by_table, by_matrices, rtol=1e-13)
    assert TABLE1.dimensional(length, rho).m == pytest.approx(0.0358 * 0.5 * rho * length**3)
    assert PlantCoefficients().dimensional(1.0) == PlantCoefficients()


def test_si_labels_and_units_of_a_result_and_its_figure():
    sc = paper_scenario(vehicle={"units": "SI", "length": 1.6, "speed": 1.5}, duration=2.0)
    res = simulate(sc, controller("blc"), seed=0)
    assert res.spec.unit_system == "SI"
    assert res.spec.unit("r") == "rad/s" and res.spec.unit("d_v") == "m/s²"
    assert res.spec.label("y") == "y (m)" and res.spec.time_label == "t (s)"
    assert "normalized" not in " ".join(res.spec.units.values())
    # The result pickles with its SI view (studies send results between processes).
    import pickle

    assert pickle.loads(pickle.dumps(res.spec)) is res.spec


def test_the_drag_of_an_si_vehicle_is_the_prime_drag_mapped():
    # The default hull scaled to metres, the force with rho / 2 and the dimensional mass
    # matrix: the drag acceleration equals the prime one mapped (homogeneous of degree 2).
    from auvsmc.model.drag import drag_acceleration

    length, speed, rho = 2.0, 1.5, 1025.0
    sc = paper_scenario(
        vehicle={"units": "SI", "length": length, "speed": speed, "density": rho},
        drag={"scale": 1.0},
        coefficients="table1",
    )
    assert sc.drag.h == pytest.approx(0.1 * length) and sc.drag.x_nose == pytest.approx(1.0)
    prime = paper_scenario(drag={"scale": 1.0}, coefficients="table1").packed.drag
    v, r = 0.3, 0.2  # m/s, rad/s
    dv, dr = drag_acceleration(v, r, sc.packed.drag, 1.0)
    pv, pr = drag_acceleration(v / speed, r * length / speed, prime, 1.0)
    assert dv == pytest.approx(pv * speed**2 / length, rel=1e-12)
    assert dr == pytest.approx(pr * speed**2 / length**2, rel=1e-12)


@pytest.mark.parametrize(
    ("vehicle", "message"),
    [
        ({"units": "SI", "speed": 1.5}, "vehicle.length: required with units = 'SI'"),
        ({"units": "SI", "length": 1.6}, "vehicle.speed: required with units = 'SI'"),
        ({"units": "SI", "length": -1.0, "speed": 1.5}, "vehicle.length"),
        ({"units": "SI", "length": 1.6, "speed": 1.5, "density": 10.0}, "vehicle.density"),
        ({"length": 1.6}, "vehicle.length: only with units = 'SI'"),
        ({"units": "imperial"}, "vehicle.units"),
    ],
)
def test_bad_vehicles_get_one_line_errors_naming_the_field(vehicle, message, tmp_path):
    from auvsmc.files import load

    lines = ["[vehicle]"] + [f"{k} = {v!r}".replace("'", '"') for k, v in vehicle.items()]
    path = tmp_path / "bad.toml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises((ConfigError, InputError)) as info:
        load(path)
    text = str(info.value)
    assert message in text
    assert "Traceback" not in text and len(text.splitlines()) <= 3


def test_the_time_scale_reads_the_paper_in_body_lengths():
    # "u = 3 means 3 body lengths per second at L = 1 m": 20 normalized time units at u' = 3
    # are 60 body lengths travelled; at L = 1.6 m, U = 1.5 m/s they take 20 L/U seconds.
    assert math.isclose(PAPER_SPEC.scale("t", 1.6, 1.5) * 20.0, 20.0 * 1.6 / 1.5)


def test_the_si_example_runs_from_the_command_line_and_reports_in_si(tmp_path, capsys):
    from pathlib import Path

    from auvsmc.cli import main

    example = Path(__file__).resolve().parents[1] / "examples" / "si_vehicle.toml"
    out = tmp_path / "si"
    assert main(["compare", str(example), "--out", str(out), "--format", "png"]) == 0
    table = (out / "metrics.md").read_text()
    assert "RMS e_y (m)" in table and "convergence time y (s)" in table
    assert "norm." not in table
    printed = capsys.readouterr().out
    assert "t: s" in printed and "normalized" not in printed
    assert (out / "outputs.png").exists()


# --- every interface on an SI vehicle (issue 24, "Everywhere") -------------------------------

#: A 1.6 m hull at 1.5 m/s with drag the controller models, 1 s: what the interfaces must run
#: exactly as ``simulate`` does.
SI_DRAG = {"units": "SI", "length": 1.6, "speed": 1.5}


def _si_drag_scenario(**fields: Any) -> auvsmc.Scenario:
    return paper_scenario(
        vehicle=SI_DRAG,
        drag={"scale": 1.0, "controller": "nominal"},
        duration=1.0,
        **fields,
    )


def test_the_gymnasium_env_and_its_policy_run_an_si_vehicle_as_simulate():
    pytest.importorskip("gymnasium")
    from auvsmc.interfaces.envs import ControllerPolicy, HorizontalPlaneTrackingEnv

    sc = _si_drag_scenario()
    res = simulate(sc, controller("bartoszewicz-1"), seed=5)
    env = HorizontalPlaneTrackingEnv(sc, max_angle=50.0)  # the run's δb peaks at 37.8 rad
    ys, terminated = policy_episode(env, ControllerPolicy(controller("bartoszewicz-1"), env), 5)
    assert not terminated
    np.testing.assert_allclose(ys, res.y, rtol=0, atol=1e-9)


def test_the_real_time_controller_of_an_si_scenario_commands_what_simulate_does():
    from auvsmc.interfaces.realtime import RealTimeController

    sc = _si_drag_scenario(noise=False)
    res = simulate(sc, controller("asmc"), seed=0)
    rt = RealTimeController.from_scenario(controller("asmc"), sc)
    assert rt.ts == sc.ts and rt.coefficients == tuple(sc.plant_coefficients.as_array())
    # The reference and its derivatives at every sample, as the scenario tabulates them.
    grid = sc.packed.ref_grid
    commands = [
        rt.step(float(t), (res.v[k], res.r[k], res.psi[k], res.y[k]), tuple(grid[k]))
        for k, t in enumerate(res.t)
    ]
    got = np.array(commands)
    np.testing.assert_allclose(got[:, 0], res.delta_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], res.delta_b, rtol=0, atol=1e-9)


def test_python_controls_closed_loop_of_an_si_scenario_is_the_simulation():
    control = pytest.importorskip("control")
    from auvsmc.interfaces.pycontrol import closed_loop_system

    sc = _si_drag_scenario(noise=False, disturbance=False, variation=False)
    res = simulate(sc, controller("blc"), seed=0)
    sys = closed_loop_system(controller("blc"), ts=sc.ts, scenario=sc)
    grid = sc.packed.ref_grid.T
    x0 = [*sc.initial_state.as_array(), 0.0, 0.0, 0.0, 0.0, 0.0]
    out = control.input_output_response(sys, res.t, grid, X0=x0)
    np.testing.assert_allclose(out.states[4], res.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.states[8][1:], res.delta_b[:-1], rtol=0, atol=1e-9)


def _tune_file(path, vehicle: str = "") -> Any:
    path.write_text(
        "seed = 0\nduration = 2.0\n[metrics]\nsteady_start = 1.0\nchattering_start = 0.5\n"
        '[uncertainty]\n"variation.phase" = { dist = "uniform", low = 0.0, high = 6.28 }\n'
        '[controllers.blc]\n[tune]\ncontroller = "blc"\ntrials = 3\nsamples = 2\n'
        "holdout = 0\nobjective = { rms_y = 1.0, rms_psi = 1.0 }\n[tune.space]\n"
        '"controllers.blc.phi" = { low = 0.005, high = 0.5, log = true }\n' + vehicle
    )
    return path


def test_a_study_and_a_tune_of_the_paper_vehicle_at_one_metre_in_si_are_the_normalized_ones(
    tmp_path,
):
    # At L = 1 m and u = 3 m/s the SI vehicle is the paper's, so its Monte Carlo table and its
    # tuned trials are the normalized ones to the bit; the outputs say SI.
    pytest.importorskip("optuna")
    import pandas as pd

    from auvsmc.cli import main

    si = '[vehicle]\nunits = "SI"\nlength = 1.0\nspeed = 3.0\n'
    plain = _tune_file(tmp_path / "plain.toml")
    metric = _tune_file(tmp_path / "si.toml", si)
    for file, name in ((plain, "plain"), (metric, "si")):
        assert (
            main(["montecarlo", str(file), "--runs", "4", "--out", str(tmp_path / f"mc-{name}")])
            == 0
        )
        assert main(["tune", str(file), "--out", str(tmp_path / f"tune-{name}")]) == 0
    a, b = (pd.read_parquet(tmp_path / f"mc-{n}") for n in ("plain", "si"))
    columns = [c for c in a.columns if c.startswith(("rms_", "iae_", "max_abs_"))]
    pd.testing.assert_frame_equal(a[columns], b[columns])
    ta, tb = (pd.read_csv(tmp_path / f"tune-{n}" / "trials.csv") for n in ("plain", "si"))
    np.testing.assert_array_equal(ta["objective"], tb["objective"])
    from auvsmc.files import load

    assert load(tmp_path / "tune-si" / "best.toml").scenario.vehicle.si


@pytest.mark.parametrize(
    ("name", "length", "speed"), [("bartoszewicz-1", 2.0, 4.0), ("bartoszewicz-2", 1.6, 1.5)]
)
def test_the_round_trip_with_table1_varied_through_eqs_1_2(name, length, speed):
    # The Table-1 set made dimensional (½ rho L^k, rho = 1025 rounds) and varied in the loop,
    # re-derived through eqs. (1)-(2) at every node: the same run to rounding (measured: 5e-15
    # and 7.5e-14).
    from auvsmc.model.parts import ParameterVariation

    kw = {"coefficients": "table1", "variation": ParameterVariation(target="table1")}
    prime = simulate(paper_scenario(**kw), controller(name), seed=3)
    si = simulate(_si_scenario(length, speed, **kw), _si_controller(name, length, speed), seed=3)
    assert _mismatch(si, prime, _factors(length, speed)) <= 1e-12
