"""Conformance of every registered controller, and the adaptive law's options against drift."""

from __future__ import annotations

import numpy as np
import pytest

import auvsmc
from auvsmc import CONTROLLERS, controller, paper_scenario, simulate
from auvsmc.cli.app import main

NAMES = list(CONTROLLERS)


@pytest.mark.parametrize("name", NAMES)
def test_sliding_dynamics_follow_the_reaching_law(name: str) -> None:
    # On the exact nominal plant (no variation, disturbance or noise), the equivalent control
    # makes S' = R(S) from each sample on: the forward difference of the sampled S matches the
    # law evaluated by its own Python entry point, up to the O(Ts) of the difference. For
    # sign-based laws, R jumps where s_i crosses 0: compare during the reaching phase only.
    ts = 1e-4
    sc = paper_scenario(noise=False, disturbance=False, variation=False, duration=0.3, ts=ts)
    ctrl = controller(name)
    res = simulate(sc, ctrl, seed=0)
    assert res.ok
    state = [res[n] for n in ctrl.state_names] + [np.zeros(len(res))] * (2 - len(ctrl.state_names))
    for i, s in enumerate((res.s_1, res.s_2)):
        crossed = np.flatnonzero(np.sign(s) != np.sign(s[0]))
        end = (crossed[0] - 2) if crossed.size else len(s) - 1
        assert end > 50, "the reaching phase is long enough to compare"
        law = np.array(
            [
                ctrl.reach((res.s_1[k], res.s_2[k]), (state[0][k], state[1][k]))[i]
                for k in range(end)
            ]
        )
        slope = np.diff(s[: end + 1]) / ts
        scale = 1.0 + np.abs(law)
        assert np.max(np.abs(slope - law) / scale) < 2e-2, name


@pytest.mark.parametrize("name", NAMES)
def test_paper_scenario_runs_deterministic_and_finite(name: str) -> None:
    ctrl = controller(name)
    a = simulate(paper_scenario(duration=5.0), ctrl, seed=11)
    b = simulate(paper_scenario(duration=5.0), ctrl, seed=11)
    assert a.ok, a.message
    for signal in a.names:
        np.testing.assert_array_equal(a[signal], b[signal])
        assert np.isfinite(a[signal]).all(), signal
    for state in ctrl.state_names:  # the controller state is logged
        assert state in a.signals and len(a[state]) == len(a)


@pytest.mark.parametrize("name", NAMES)
def test_parameters_are_validated(name: str) -> None:
    cls, defaults = CONTROLLERS[name]
    ctrl = cls(**defaults)
    for field, value in ctrl.model_dump().items():
        if isinstance(value, float | tuple) and field != "label":
            with pytest.raises(ValueError, match=field):
                controller(name, **{field: -1.0})


def test_controllers_command_lists_every_law(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["controllers"]) == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert name in out
    assert "phi=0.1" in out and "k_max=inf" in out


def test_super_twisting_logs_its_integral_state() -> None:
    res = simulate(paper_scenario(duration=2.0), controller("super-twisting"), seed=0)
    # w' = -k2 sgn(s): w moves by at most k2 Ts per sample.
    steps = np.abs(np.diff(res["w_1"]))
    assert steps.max() <= 4.0 * 1e-3 + 1e-12
    assert steps.max() > 0


def test_anti_drift_options_stop_the_gain_growth_under_noise() -> None:
    # With 40 dB noise S never settles at -eps, and the paper's Khat keeps growing. Each option
    # bounds that drift; all are off by default.
    sc = paper_scenario(disturbance=False, variation=False)
    paper = simulate(sc, controller("asmc"), seed=3)
    assert np.all(np.diff(paper.k_hat_1) >= 0)
    late = paper.k_hat_2[-1] - paper.k_hat_2[15_000]
    assert late > 0.01  # still drifting over the last 5 s

    leaky = simulate(sc, controller("asmc", sigma=0.5), seed=3)
    assert np.any(np.diff(leaky.k_hat_2) < 0)  # the leakage lets it decrease
    assert leaky.k_hat_2[-1] < paper.k_hat_2[-1]
    assert abs(leaky.k_hat_2[-1] - leaky.k_hat_2[15_000]) < late

    dead = simulate(sc, controller("asmc", dead_zone=0.5), seed=3)
    assert dead.k_hat_2[-1] - dead.k_hat_2[15_000] < late
    assert np.all(np.diff(dead.k_hat_2) >= 0)

    capped = simulate(sc, controller("asmc", k_max=3.0), seed=3)
    # Growth stops at the bound; the Euler step that crosses it overshoots by Ts Khat' (< 0.2).
    assert 3.0 <= capped.k_hat_2.max() <= 3.2
    assert capped.k_hat_2.max() < paper.k_hat_2.max()
    for res in (leaky, dead, capped):
        assert res.ok and np.isfinite(res.delta_b).all()


def test_anti_drift_defaults_are_the_paper() -> None:
    ctrl = controller("asmc")
    assert (ctrl.sigma, ctrl.dead_zone, ctrl.k_max) == (0.0, 0.0, float("inf"))
    with pytest.raises(ValueError, match="k_max"):
        auvsmc.AdaptiveSMC(k_max=float("nan"))


@pytest.mark.parametrize("name", NAMES)
def test_every_law_runs_from_the_cli(name: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / f"{name}.csv"
    assert main(["simulate", "--controller", name, "--duration", "0.5", "--out", str(out)]) == 0
    import pandas as pd

    frame = pd.read_csv(out)
    assert len(frame) == 501 and frame.notna().all().all()


def test_leakage_too_strong_for_the_sample_time_is_warned() -> None:
    assert controller("asmc", sigma=1500.0).sampling_warnings(1e-3)
    assert not controller("asmc", sigma=0.5).sampling_warnings(1e-3)
    with pytest.warns(auvsmc.SamplingWarning, match="sigma Ts"):
        simulate(paper_scenario(duration=0.05), controller("asmc", sigma=1500.0), seed=0)
