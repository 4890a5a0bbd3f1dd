"""The torpedo family's lane engine against its scalar engine (SPEC §6, §11): runs, stop
reasons, the SPEC §6 metrics and the path metrics.

The reference of every comparison is an independent computation on the same machine: the
scalar loop's full signals reduced by :func:`auvsmc.sim.metrics.summary` (numpy's pairwise
reductions, trapezoid, FFT and :func:`auvsmc.sim.path_metrics.path_metrics` per run), against
the lane kernel's running sums. The final state is compared to 1e-12 relative, each metric to
1e-10; statuses, failure times and messages must be equal. Repeats of the lane engine on one
machine (other batch sizes and companions) must be bit-identical.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.lane_checks import METRIC_ATOL, METRIC_RTOL, assert_same_row, nan_safe

import auvsmc
from auvsmc import SamplingWarning, controller, simulate
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.lanes import LaneRun, MetricRow, lane_ready, run_lanes
from auvsmc.sim.metrics import MetricSettings

LAWS = auvsmc.controller_names()

#: A two-leg path with a turn, LOS, a reference model faster than the guidance loop.
DOGLEG = {
    "law": "los",
    "lookahead": 20.0,
    "omega_n": 0.5,
    "r_max": 0.1,
    "switching_radius": 5.0,
    "waypoints": [[0.0, 0.0], [30.0, 0.0], [30.0, 40.0]],
}
#: Gains for REMUS 100 at 1.5 m/s (tests/test_torpedo_family.py's, one per law).
GAINS: dict[str, dict[str, Any]] = {
    "asmc": {"lam": 0.5, "eps": 0.01, "alpha": (0.05, 0.05), "beta": (0.05, 0.05)},
    "blc": {"lam": 0.5, "k": 0.1, "phi": 0.05},
    "bartoszewicz-1": {"lam": 0.5, "k1": 0.1, "k2": 0.05, "s0": 0.05},
    "bartoszewicz-2": {"lam": 0.5, "k1": 0.2, "k2": 0.02, "s0": 0.2},
    "constant-rate": {"lam": 0.5, "k": 0.05},
    "constant-proportional": {"lam": 0.5, "k": 0.02, "q": 1.0},
    "power-rate": {"lam": 0.5, "k": 0.1, "a": 0.5},
    "exponential": {"lam": 0.5, "k": 0.05, "delta0": 0.2, "alpha": 5.0, "q": 1.0},
    "super-twisting": {"lam": 0.5, "k1": 0.2, "k2": 0.05},
}
#: Windows inside a 40 s run.
WINDOWS = MetricSettings(steady_start=20.0, chattering_start=10.0, tolerance=0.02)


def _scenario(**fields: Any) -> TorpedoScenario:
    # REMUS 100 at 1.5 m/s with its servo, noise on heading and yaw rate, a cross current and
    # an offset start, over 40 s (the first waypoint is passed, the second is not).
    base: dict[str, Any] = {
        "speed": 1.5,
        "duration": 40.0,
        "guidance": DOGLEG,
        "start": {"east": 4.0, "psi": 0.3},
        "current": {"speed": 0.2, "direction": 1.2},
        "noise_psi": 0.002,
        "noise_r": 0.001,
    }
    return TorpedoScenario(**{**base, **fields})


def _check(runs: list[LaneRun], settings: Any = WINDOWS, lanes: int = 16) -> list[MetricRow]:
    rows = run_lanes(runs, settings, lanes=lanes)
    for run, row in zip(runs, rows, strict=True):
        assert_same_row(row, simulate(run.scenario, run.controller, seed=run.seed), settings)
    return rows


@pytest.mark.parametrize("name", LAWS)
def test_every_law_on_torpedo_lanes_equals_the_scalar_engine(name: str) -> None:
    ctrl = controller(name, **GAINS[name])
    rows = _check([LaneRun(_scenario(), ctrl, seed) for seed in (0, 1)], lanes=1)
    assert all(row.metrics["status"] == "ok" for row in rows)
    # The first waypoint is passed and the second is not: both legs' cases are summed.
    assert all(0.0 < row.metrics["progress"] < 1.0 for row in rows)


@pytest.mark.parametrize(
    "heading",
    [
        {"autopilot": "integral-smc"},
        {"autopilot": "mss-pid"},
        {"autopilot": "fixed-rudder", "rudder_angle": 0.2},
        {"autopilot": "zigzag", "rudder_angle": 0.2, "switch_heading": 0.2},
        {"surface": "integral"},
        {"nominal": "sway_yaw"},
    ],
)
def test_baselines_manoeuvres_and_heading_options_on_lanes(heading: dict[str, Any]) -> None:
    sc = _scenario(heading=heading)
    _check([LaneRun(sc, controller("asmc", **GAINS["asmc"]), 5)])


@pytest.mark.parametrize(
    "rudder",
    [
        {"time_constant": 0.0},
        {"time_constant": 0.0, "max_rate": 0.05},
        {"time_constant": 0.3, "max_rate": 0.1},
        {"delay": 3},
        {"dead_band": 0.01, "quantum": 0.005},
        {"max_angle": 0.05},
    ],
)
def test_every_actuator_model_on_lanes(rudder: dict[str, Any]) -> None:
    # The ideal rudder (its position is the rudder), a rate limit, a servo at its rate clip,
    # a delay, a dead band with a quantum, a tight limit: the held rudder and its position are
    # summed apart, and the saturated share counts the samples at a limit.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SamplingWarning)
        sc = _scenario(rudder=rudder)
        ctrl = controller("super-twisting", **GAINS["super-twisting"])
        (row,) = _check([LaneRun(sc, ctrl, 2)])
    if "max_angle" in rudder:
        assert row.metrics["saturated_r"] > 0.1


def test_a_completed_path_has_its_time_on_lanes() -> None:
    # Long enough to pass both waypoints: t_complete is the first sample on the extension.
    sc = _scenario(duration=90.0)
    (row,) = _check([LaneRun(sc, controller("blc", **GAINS["blc"]), 0)])
    assert row.metrics["complete"] == 1.0 and math.isfinite(row.metrics["t_complete"])


def _singular(monkeypatch: pytest.MonkeyPatch) -> None:
    # A nominal model whose input gain is negative: the law's command is NaN at t = 0.
    import auvsmc.sim.torpedo_inputs as inputs
    from auvsmc.control.heading import nomoto_nominal

    monkeypatch.setattr(inputs, "heading_nominal", lambda sc: nomoto_nominal(-0.5, 1.0))


STOPS: dict[str, dict[str, Any]] = {
    "diverged beyond the bound": {"divergence_bound": 10.0},
    "diverged, an adaptive gain": {"divergence_bound": 1e300},
    "not finite": {"ts": 1.0, "divergence_bound": 1e300, "duration": 60.0},
}


@pytest.mark.parametrize("case", [*STOPS, "singular"])
def test_every_stop_reason_on_torpedo_lanes(case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    if case == "singular":
        _singular(monkeypatch)
    fields = STOPS.get(case, {})
    ctrl = controller("blc", **GAINS["blc"])
    if case == "diverged, an adaptive gain":
        ctrl = controller("super-twisting", lam=0.5, k1=1e308, k2=1e308)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SamplingWarning)
        (row,) = _check([LaneRun(_scenario(**fields), ctrl, 1)], MetricSettings())
    expected = {"singular": "singular", "not finite": "not_finite"}.get(case, "diverged")
    assert row.metrics["status"] == expected


def test_a_torpedo_lane_does_not_depend_on_its_batch(monkeypatch: pytest.MonkeyPatch) -> None:
    # Lanes that differ in vehicle, path (and its number of waypoints), current, start, noise,
    # servo, autopilot, law and gains, with a diverging one among them: each equals its scalar
    # run, and (same machine) a run alone and in batches of 3 and 8 gives the same bits.
    straight = {**DOGLEG, "waypoints": [[0.0, 0.0], [60.0, 0.0]]}
    scenarios = [
        _scenario(),
        _scenario(vehicle="npsauv", speed=1.8),
        _scenario(guidance={**straight, "law": "ilos", "kappa": 0.05}),
        _scenario(current={"speed": 0.0, "direction": 0.0}, start={"east": -6.0}),
        _scenario(rudder={"time_constant": 0.2}, noise_psi=0.0, noise_r=0.0),
        _scenario(heading={"autopilot": "mss-pid"}),
        _scenario(divergence_bound=20.0),
    ]
    controllers = [controller(name, **GAINS[name]) for name in LAWS]
    runs = [
        LaneRun(scenarios[i % len(scenarios)], controllers[i % len(controllers)], 20 + i)
        for i in range(10)
    ]
    reference = _check(runs, lanes=1)
    assert {row.metrics["status"] for row in reference} == {"ok", "diverged"}
    for lanes in (3, 8):
        for alone, together in zip(reference, run_lanes(runs, WINDOWS, lanes=lanes), strict=True):
            assert together.metrics == nan_safe(alone.metrics, together.metrics)
            assert together.final_state == alone.final_state


def test_paper_and_torpedo_runs_share_one_call() -> None:
    # run_lanes groups by family: a mixed list comes back in its order, each row its run's.
    paper = auvsmc.paper_scenario(duration=3.0)
    settings = MetricSettings(steady_start=2.0, chattering_start=1.5)
    runs = [
        LaneRun(paper, controller("asmc"), 0),
        LaneRun(_scenario(duration=3.0), controller("blc", **GAINS["blc"]), 0),
        LaneRun(paper, controller("blc"), 1),
    ]
    rows = run_lanes(runs, settings)
    assert ["cte_rms" in row.metrics for row in rows] == [False, True, False]
    assert rows[0].metrics == run_lanes(runs[:1], settings)[0].metrics


class Relay(auvsmc.SlidingModeController):
    """A plug-in law: written in Python, so its runs go to the scalar engine."""

    def reach(self, s, state):  # type: ignore[no-untyped-def]
        return tuple(-0.1 * math.copysign(1.0, si) for si in s)


def test_what_a_torpedo_lane_can_hold() -> None:
    assert lane_ready(_scenario(), controller("asmc", **GAINS["asmc"]))
    assert lane_ready(_scenario(heading={"autopilot": "zigzag"}), controller("blc"))
    assert not lane_ready(_scenario(), Relay(lam=(0.5, 0.5)))
    assert not lane_ready("remus_lawnmower.toml", controller("blc"))  # no family's scenario
    with pytest.raises(auvsmc.InputError, match=r"runs\[0\]: not lane-ready"):
        run_lanes([LaneRun(_scenario(), Relay(lam=(0.5, 0.5)), 0)])


EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _torpedo_examples() -> dict[str, list[str]]:
    """Every shipped torpedo file, grouped by what it runs (its scenario, controllers and
    metric windows): the study's 11 tuning files differ from its Monte Carlo file only in
    ``[tune]``, so they share its group."""
    groups: dict[str, list[str]] = {}
    for path in sorted([*EXAMPLES.glob("*.toml"), *EXAMPLES.glob("remus_study/*.toml")]):
        spec = auvsmc.load(path)
        if isinstance(spec.scenario, TorpedoScenario):
            runs = (spec.scenario, list(spec.controllers.values()), spec.metrics)
            groups.setdefault(repr(runs), []).append(str(path.relative_to(EXAMPLES)))
    return groups


TORPEDO_EXAMPLES = _torpedo_examples()


def test_the_torpedo_examples_are_found() -> None:
    files = [name for group in TORPEDO_EXAMPLES.values() for name in group]
    assert len(files) >= 16  # 5 files and the study's 11 tuning files
    assert len(TORPEDO_EXAMPLES) >= 6  # what they run: 5 files and the study's tuning files


@pytest.mark.parametrize("name", [group[0] for group in TORPEDO_EXAMPLES.values()])
def test_every_torpedo_example_equals_its_scalar_runs(name: str) -> None:
    spec = auvsmc.load(EXAMPLES / name)
    # A 600 s survey shortened to 120 s (the first leg and the first turn).
    sc = spec.scenario.model_copy(update={"duration": min(spec.scenario.duration, 120.0)})
    runs = [LaneRun(sc, ctrl, 0) for ctrl in spec.controllers.values()]
    assert all(lane_ready(run.scenario, run.controller) for run in runs)
    _check(runs, spec.metrics)


def test_simulate_many_runs_torpedo_scenarios_on_both_engines() -> None:
    # A torpedo scenario and a paper one in one call: lanes and scalar agree to 1e-10; the
    # torpedo rows carry the path metrics, the paper rows leave them empty.
    scenarios = [_scenario(duration=20.0), auvsmc.paper_scenario(duration=3.0)]
    settings = MetricSettings(steady_start=2.0, chattering_start=1.5)
    kwargs: dict[str, Any] = {"seeds": 2, "workers": 1, "metrics": settings}
    ctrl = controller("blc", **GAINS["blc"])
    lanes = auvsmc.simulate_many(scenarios, ctrl, **kwargs)
    scalar = auvsmc.simulate_many(scenarios, ctrl, engine="scalar", **kwargs)
    assert list(lanes.columns) == list(scalar.columns)
    for column in lanes.columns:
        a, b = lanes[column].to_numpy(), scalar[column].to_numpy()
        if a.dtype.kind == "f":
            np.testing.assert_allclose(a, b, rtol=METRIC_RTOL, atol=METRIC_ATOL, err_msg=column)
        else:
            assert a.tolist() == b.tolist(), column
    torpedo = lanes["scenario"] == 0
    assert lanes.loc[torpedo, "cte_rms"].notna().all()
    assert lanes.loc[~torpedo, "cte_rms"].isna().all()


def test_simulate_many_names_a_scenario_of_no_family() -> None:
    with pytest.raises(auvsmc.InputTypeError, match=r"scenarios\[1\]: expected a Scenario or"):
        auvsmc.simulate_many([_scenario(), "paper.toml"], controller("blc"), workers=1)
