"""A second vehicle family through every layer: simulate, a study, the Gymnasium environment.

The toy family (tests/toy_family.py) is one module and one registration; these tests show
that the layers above ``model`` take its names and sizes from its spec.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from auvsmc import controller, simulate
from auvsmc.files.scenario_file import validate
from auvsmc.sim.metrics import summary, summary_columns
from auvsmc.studies.plan import Study
from auvsmc.studies.runner import run_study
from auvsmc.studies.storage import read_results
from toy_family import TOY_SPEC, ToyScenario, toy_derivative  # registers the family

gym = pytest.importorskip("gymnasium")


def test_a_toy_run_is_named_by_its_spec_and_tracks_its_reference() -> None:
    res = simulate(ToyScenario(), controller("blc"), seed=0)
    assert res.spec is TOY_SPEC
    assert res.ok
    assert res.names == TOY_SPEC.signal_names()
    assert "delta_s" not in res.signals and "y_d" not in res.signals
    # Sliding mode on the exact nominal plant: s' = R(s), so after reaching, |s| <= Phi and
    # the heading error |e| <= Phi / lam (boundary layer of BLC; lam = 5, Phi = 0.5).
    late = res["t"] > 10.0
    ctrl = controller("blc")
    bound = ctrl.phi / ctrl.lam[0]
    assert np.max(np.abs(res["e_psi"][late])) <= bound
    assert np.max(np.abs(res["e_psi"][late])) < 0.2 * 0.5  # well inside the 0.5 rad swing


def test_a_constant_rudder_gives_the_closed_form_nomoto_response() -> None:
    # With the reference at rest and no controller action possible (a 1e-9 rad rudder limit
    # is too small to matter), check instead the plant alone: the toy's RK4 from rest under a
    # held rudder delta against r(t) = K delta (1 - exp(-t / T)).
    from toy_family import ToyPlant, _rk4

    k, t_c, delta, h = 0.5, 2.0, 0.3, 0.01
    plant = ToyPlant(k, t_c, 1.0, 0.0, math.inf, 1e6)
    x = (0.0, 0.0, 0.0)
    for _ in range(300):
        x = _rk4(x, delta, plant, h)
    t = 3.0
    r = k * delta * (1 - math.exp(-t / t_c))
    psi = k * delta * (t - t_c * (1 - math.exp(-t / t_c)))
    assert x[0] == pytest.approx(r, rel=1e-9)
    assert x[1] == pytest.approx(psi, rel=1e-9)
    assert toy_derivative((0.1, 0.2, 0.0), delta, plant) == pytest.approx(
        ((k * delta - 0.1) / t_c, 0.1, math.sin(0.2)), rel=1e-15
    )


def test_toy_metrics_are_per_output_and_per_input_of_its_spec() -> None:
    res = simulate(ToyScenario(duration=15.0), controller("asmc"), seed=0)
    row = summary(res)
    assert tuple(row) == summary_columns(TOY_SPEC)
    assert "rms_psi" in row and "rms_y" not in row
    assert "max_abs_rudder" in row and "max_abs_b" not in row
    assert "k_hat_1_final" in row and "k_hat_2_final" not in row
    # The rudder metric is the signal's own maximum (an independent computation).
    assert row["max_abs_rudder"] == pytest.approx(float(np.max(np.abs(res["delta"]))))
    # RMS heading error over [15, T] of a 15 s run: an empty window, so NaN (SPEC §6).
    assert math.isnan(row["rms_psi"])


def test_both_engines_give_the_same_toy_run() -> None:
    ctrl = controller("super-twisting")
    a = simulate(ToyScenario(duration=5.0, noise_psi=1e-3), ctrl, seed=4)
    b = simulate(ToyScenario(duration=5.0, noise_psi=1e-3), ctrl, seed=4, engine="python")
    for name in a.names:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-12, atol=1e-15)


def test_a_toy_study_runs_from_a_scenario_file(tmp_path) -> None:
    document = {
        "family": "toy-heading",
        "duration": 16.0,
        "noise_psi": 0.002,
        "controllers": {"blc": {}, "asmc": {}},
        "study": {"runs": 4, "seed": 3},
        "uncertainty": {"gain": {"dist": "uniform", "low": 0.4, "high": 0.6}},
        "metrics": {"steady_start": 8.0, "chattering_start": 8.0},
    }
    source = validate(document)
    assert isinstance(source.scenario, ToyScenario)
    study = Study(source)
    run_study(study, tmp_path / "study", workers=1)
    table = read_results(tmp_path / "study")
    assert len(table) == 8
    assert set(table["status"]) == {"ok"}
    assert "rms_psi" in table and "max_abs_rudder" in table and "rms_y" not in table
    assert table["gain"].between(0.4, 0.6).all()


def test_a_bad_family_name_is_one_line_naming_the_known_ones() -> None:
    from auvsmc.files.scenario_file import ConfigError

    with pytest.raises(ConfigError) as info:
        validate({"family": "submarine"})
    # Every registered family, the paper's first, the others in the order their modules were
    # imported (which depends on the test modules collected before this one).
    found = re.search(
        r"family: must be one of paper, ([\w, -]+) \(got 'submarine'\)", str(info.value)
    )
    assert found is not None, str(info.value)
    assert sorted(found.group(1).split(", ")) == ["torpedo", "toy-heading"]


def test_the_gymnasium_env_steps_the_toy_with_a_built_in_law() -> None:
    from auvsmc.interfaces.envs import HorizontalPlaneTrackingEnv
    from toy_family import ToyPlant, _law, toy_control

    sc = ToyScenario(duration=10.0)
    env = HorizontalPlaneTrackingEnv(sc, max_angle=2.0, lam=(5.0,))
    assert env.action_space.shape == (1,)
    assert env.observation_space.shape == (len(TOY_SPEC.observation),)
    obs, info = env.reset(seed=0)
    ctrl = controller("blc")
    law = _law(ctrl)
    plant = ToyPlant(sc.gain, sc.time_constant, sc.speed, sc.psi0, sc.max_angle, 1e6)
    ref = np.array(info["reference"])
    done = truncated = False
    errors = []
    while not (done or truncated):
        r, psi = info["state"][0], info["state"][1]
        _, delta, _ = toy_control(law, plant, r, psi, np.array(info["reference"]), 0.0)
        obs, reward, done, truncated, info = env.step(np.array([delta / env.max_angle]))
        errors.append(abs(obs[0]))
        assert reward <= 0.0
    assert truncated and not done
    assert max(errors[-200:]) <= ctrl.phi / ctrl.lam[0]  # the same boundary layer as simulate
    assert ref.shape == (3,)


def test_the_toy_runs_plot_by_their_spec() -> None:
    from auvsmc.plots import comparison_figures

    runs = {n: simulate(ToyScenario(duration=2.0), controller(n), seed=0) for n in ("blc", "asmc")}
    fig = runs["asmc"].plot()
    assert [ax.get_label() for ax in fig.axes] == [
        "outputs",
        "errors",
        "rudders",
        "sliding",
        "state",
    ]
    assert fig.axes[0].get_xlabel() == "" and fig.axes[-1].get_xlabel() == "t (s)"
    figures = comparison_figures(runs)
    # One rudder figure per input of the spec; no path (the toy has no plane position).
    assert sorted(figures) == ["delta", "gains", "outputs", "sliding"]
    assert figures["delta"].axes[0].get_ylabel() == "δ (rad)"
