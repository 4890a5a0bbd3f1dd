"""The lane engine against the scalar engine (SPEC §4-§6): runs, stop reasons and metrics.

The reference of every comparison is an independent computation on the same machine: the
scalar kernel's full signals reduced by :func:`auvsmc.sim.metrics.summary` (numpy's pairwise
reductions, trapezoid and FFT per run), against the lane kernel's running sums. The run
itself (the state at the last sample) is compared to 1e-12 relative, each metric to 1e-10;
statuses, failure times and messages must be equal. Repeats of the lane engine on one machine
(other batch sizes and companions, workers) must be bit-identical.
"""

from __future__ import annotations

import contextlib
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from tests.lane_checks import METRIC_ATOL, METRIC_RTOL, assert_same_row, nan_safe

import auvsmc
from auvsmc import (
    InputError,
    SamplingWarning,
    controller,
    paper_scenario,
    simulate,
)
from auvsmc.model.actuators import RudderLimits
from auvsmc.model.parts import InitialState
from auvsmc.sim.lanes import LaneRun, lane_ready, run_lanes
from auvsmc.sim.metrics import MetricSettings

LAWS = auvsmc.controller_names()


def _short(**fields: Any) -> auvsmc.Scenario:
    # Variation, disturbance (from t = 1) and noise on, over 3 s.
    return paper_scenario(duration=3.0, **fields)


#: Windows inside a 3 s run (SPEC §6's start inside the default 20 s).
SHORT_WINDOWS = MetricSettings(steady_start=2.0, chattering_start=1.5)


@pytest.mark.parametrize("name", LAWS)
def test_every_law_on_lanes_equals_the_scalar_engine(name: str) -> None:
    sc = _short()
    runs = [LaneRun(sc, controller(name), seed) for seed in (0, 1, 2)]
    rows = run_lanes(runs, SHORT_WINDOWS, lanes=2)
    for run, row in zip(runs, rows, strict=True):
        assert_same_row(row, simulate(run.scenario, run.controller, seed=run.seed), SHORT_WINDOWS)


@pytest.mark.parametrize("name", ["asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"])
def test_the_paper_runs_on_lanes_with_spec_windows(name: str) -> None:
    # The paper's 20 s scenario with SPEC §6's default windows (no settings).
    sc = paper_scenario()
    (row,) = run_lanes([LaneRun(sc, controller(name), 7)])
    assert_same_row(row, simulate(sc, controller(name), seed=7), None)
    assert row.metrics["status"] == "ok" and math.isfinite(row.metrics["hf_share_s"])


def test_continuous_adaptation_on_lanes() -> None:
    ctrl = controller("asmc", adaptation="continuous")
    sc = _short()
    (row,) = run_lanes([LaneRun(sc, ctrl, 3)], SHORT_WINDOWS)
    assert_same_row(row, simulate(sc, ctrl, seed=3), SHORT_WINDOWS)


def test_rudder_limits_on_lanes_count_the_saturated_samples() -> None:
    rudders = RudderLimits(max_angle=(0.05, 0.3), max_rate=(2.0, 50.0))
    sc = _short(rudders=rudders)
    ctrl = controller("asmc")
    (row,) = run_lanes([LaneRun(sc, ctrl, 0)], SHORT_WINDOWS)
    res = simulate(sc, ctrl, seed=0)
    assert_same_row(row, res, SHORT_WINDOWS)
    assert 0.0 < row.metrics["saturated_s"] <= 1.0
    assert row.metrics["saturated_s"] == float(np.mean(res["saturated_s"]))


def test_metric_settings_reach_the_lanes() -> None:
    settings = MetricSettings(
        steady_start=0.5, chattering_start=0.25, tolerance=0.2, cutoff=3.0, disturbance_onset=2.0
    )
    sc = _short()
    runs = [LaneRun(sc, controller(name), 0) for name in ("asmc", "super-twisting")]
    for run, row in zip(runs, run_lanes(runs, settings), strict=True):
        assert_same_row(row, simulate(sc, run.controller, seed=0), settings)


def _stop_scenario(**fields: Any) -> auvsmc.Scenario:
    return paper_scenario(noise=False, disturbance=False, variation=False, **fields)


# Every stop reason, built as tests/test_stop_reasons.py builds it (there checked in detail).
STOPS = {
    "singular at t = 0": (
        _stop_scenario(duration=1.0, initial_state=InitialState(psi=math.pi / 2)),
        controller("asmc"),
    ),
    "singular in the band": (
        _stop_scenario(
            duration=0.5, singular_tol=0.05, initial_state=InitialState(r=20.0, psi=0.0)
        ),
        controller("constant-rate"),
    ),
    "singular by sign change": (
        _stop_scenario(duration=2.0, ts=0.1, initial_state=InitialState(r=20.0, psi=0.0)),
        controller("constant-rate"),
    ),
    "singular on the way back": (
        _stop_scenario(duration=2.0, ts=0.1, initial_state=InitialState(r=-10.0, psi=2.6)),
        controller("constant-rate"),
    ),
    "diverged beyond the bound": (paper_scenario(divergence_bound=1.0), controller("blc")),
    "diverged, not finite": (
        _stop_scenario(duration=1.0, divergence_bound=1e100),
        controller("blc", k=(1e308, 1e308)),
    ),
}


@pytest.mark.parametrize("case", list(STOPS))
def test_every_stop_reason_on_lanes(case: str) -> None:
    sc, ctrl = STOPS[case]
    overflow = case == "diverged, not finite"  # a gain of 1e308: simulate() warns too
    with pytest.warns(SamplingWarning) if overflow else contextlib.nullcontext():
        (row,) = run_lanes([LaneRun(sc, ctrl, 1)])
    with pytest.warns(SamplingWarning) if overflow else contextlib.nullcontext():
        res = simulate(sc, ctrl, seed=1)
    assert res.status != "ok"
    assert_same_row(row, res, None)


def test_a_stopped_lane_leaves_the_others_running() -> None:
    # One batch: a lane that stops at t = 0, one that diverges, two that run to the end.
    fine = _short()
    runs = [
        LaneRun(fine, controller("asmc"), 0),
        LaneRun(*STOPS["singular at t = 0"], 0),
        LaneRun(paper_scenario(duration=3.0, divergence_bound=1.0), controller("blc"), 1),
        LaneRun(fine, controller("blc"), 2),
    ]
    rows = run_lanes(runs, SHORT_WINDOWS, lanes=4)
    assert [r.metrics["status"] for r in rows] == ["ok", "singular", "diverged", "ok"]
    for run, row in zip(runs, rows, strict=True):
        res = simulate(run.scenario, run.controller, seed=run.seed)
        assert_same_row(row, res, SHORT_WINDOWS)


def test_a_lane_does_not_depend_on_its_batch() -> None:
    # Lanes differ in all a study draws (start, variation, disturbance, noise, law and
    # gains): each equals its scalar run, and (same machine) a run alone and among others, in
    # batches of 1, 3 and 8, gives the same bits.
    base = _short()
    assert base.variation is not None and base.disturbances
    step = base.disturbances[0]
    scenarios = [
        base,
        _short(initial_state=InitialState(y=0.5, psi=0.2)),
        _short(noise=False),
        base.model_copy(update={"variation": base.variation.model_copy(update={"phase": 1.0})}),
        base.model_copy(update={"disturbances": (step.model_copy(update={"start": 2.0}),)}),
    ]
    gains = [controller(name) for name in LAWS] + [controller("blc", phi=0.2)]
    runs = [LaneRun(scenarios[i % 5], gains[i % len(gains)], 10 + i) for i in range(13)]
    reference = [run_lanes([run], SHORT_WINDOWS)[0] for run in runs]
    for run, alone in zip(runs, reference, strict=True):
        res = simulate(run.scenario, run.controller, seed=run.seed)
        assert_same_row(alone, res, SHORT_WINDOWS)
    for lanes in (3, 8):
        rows = run_lanes(runs, SHORT_WINDOWS, lanes=lanes)
        for alone, together in zip(reference, rows, strict=True):
            assert together.metrics == nan_safe(alone.metrics, together.metrics)
            assert together.final_state == alone.final_state


def test_lanes_group_runs_of_different_lengths() -> None:
    short, longer = _short(), paper_scenario(duration=4.0)
    runs = [LaneRun(short, controller("asmc"), 0), LaneRun(longer, controller("asmc"), 0)]
    rows = run_lanes(runs, SHORT_WINDOWS)
    for run, row in zip(runs, rows, strict=True):
        assert_same_row(row, simulate(run.scenario, run.controller, seed=0), SHORT_WINDOWS)


def test_what_a_lane_can_hold() -> None:
    sc = _short()
    assert lane_ready(sc, controller("asmc"))
    assert lane_ready(_short(rudders=RudderLimits(max_angle=(0.1, 0.1))), controller("blc"))
    assert not lane_ready(
        _short(rudders=RudderLimits(time_constant=(0.05, 0.05))), controller("blc")
    )
    assert not lane_ready(_short(rudders=RudderLimits(delay=(1, 0))), controller("blc"))
    with pytest.raises(InputError, match=r"runs\[0\]: not lane-ready"):
        run_lanes([LaneRun(_short(rudders=RudderLimits(delay=(1, 0))), controller("blc"), 0)])


@pytest.mark.parametrize("lanes", [0, -1, 1.5, True, np.int64(0)])
def test_lanes_must_be_a_positive_integer(lanes: Any) -> None:
    with pytest.raises(InputError, match="lanes: must be a positive integer"):
        run_lanes([LaneRun(_short(), controller("asmc"), 0)], lanes=lanes)


# --- the lane engine behind simulate_many and the studies -------------------------------------


def _frames_agree(lanes: Any, scalar: Any) -> None:
    """Two tables of the same runs: the same columns, statuses and messages; numbers to
    1e-10."""
    assert list(lanes.columns) == list(scalar.columns)
    for column in lanes.columns:
        a, b = lanes[column].to_numpy(), scalar[column].to_numpy()
        if a.dtype.kind == "f" and b.dtype.kind == "f":
            np.testing.assert_allclose(a, b, rtol=METRIC_RTOL, atol=METRIC_ATOL, err_msg=column)
        else:
            assert a.tolist() == b.tolist(), column


def test_simulate_many_on_lanes_and_on_the_scalar_engine() -> None:
    # A scenario a lane can hold and one it cannot (a rudder servo): the first runs on lanes,
    # the second on the scalar engine even with engine="lanes".
    servo = _short(rudders=RudderLimits(time_constant=(0.05, 0.05)))
    scenarios = [_short(), servo]
    controllers = [controller("asmc"), controller("super-twisting")]
    kwargs: dict[str, Any] = {"seeds": 3, "workers": 1, "metrics": SHORT_WINDOWS}
    lanes = auvsmc.simulate_many(scenarios, controllers, **kwargs)
    scalar = auvsmc.simulate_many(scenarios, controllers, engine="scalar", **kwargs)
    _frames_agree(lanes, scalar)
    on_servo = lanes["scenario"] == 1
    pd.testing.assert_frame_equal(lanes[on_servo], scalar[on_servo], check_exact=True)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"engine": "vector"}, "engine: must be 'lanes' or 'scalar'"),
        ({"lanes": 0}, "lanes: must be a positive integer"),
        ({"lanes": 2.0}, "lanes: must be a positive integer"),
    ],
)
def test_simulate_many_refuses_a_bad_engine(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(InputError, match=message):
        auvsmc.simulate_many(_short(), controller("asmc"), workers=1, **kwargs)


def test_a_numpy_integer_is_a_number_of_lanes() -> None:
    # simulate_many's check took numpy's integers and run_lanes', in the workers, refused them.
    kwargs: dict[str, Any] = {"seeds": 3, "workers": 1, "metrics": SHORT_WINDOWS}
    numpy_lanes = auvsmc.simulate_many(_short(), controller("asmc"), lanes=np.int64(2), **kwargs)
    int_lanes = auvsmc.simulate_many(_short(), controller("asmc"), lanes=2, **kwargs)
    pd.testing.assert_frame_equal(numpy_lanes, int_lanes, check_exact=True)  # one machine


def test_montecarlo_engines_agree_from_the_command_line(tmp_path: Any) -> None:
    from auvsmc.cli.app import main
    from auvsmc.studies.storage import read_results

    path = tmp_path / "mc.toml"
    path.write_text(
        "duration = 3.0\n\n[controllers.asmc]\n\n[controllers.blc]\n\n[metrics]\n"
        "steady_start = 2.0\nchattering_start = 1.5\n\n[uncertainty]\n"
        '"initial_state.y" = { dist = "uniform", low = -0.5, high = 0.5 }\n'
    )
    frames = {}
    for engine in ("lanes", "scalar"):
        out = tmp_path / f"{engine}.parquet"
        args = ["montecarlo", str(path), "--out", str(out), "--runs", "4", "--workers", "1"]
        assert main([*args, "--engine", engine, "--lanes", "3"]) == 0
        frames[engine] = read_results(out).sort_values("run").reset_index(drop=True)
    _frames_agree(frames["lanes"], frames["scalar"])
    assert main(["montecarlo", str(path), "--out", str(tmp_path / "x"), "--lanes", "0"]) == 2


EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
#: The shipped files whose runs a lane can hold (the others have a servo, drag, a thruster
#: profile, or are torpedo files): SI units, an ocean current, Table 1's variation, rudder
#: limits, a heading step and the tuning files all reach the lanes.
LANE_FILES = sorted(
    path.name
    for path in EXAMPLES.glob("*.toml")
    if path.name
    not in {
        "drag_sweep.toml",
        "own_vehicle.toml",
        "realistic_rudders.toml",
        "servo_sweep.toml",
    }
    and not path.name.startswith(("remus_", "npsauv_"))
)


@pytest.mark.parametrize("name", LANE_FILES)
def test_every_lane_ready_example_equals_its_scalar_runs(name: str) -> None:
    spec = auvsmc.load(EXAMPLES / name)
    controllers = list(spec.controllers.values())
    runs = [LaneRun(spec.scenario, ctrl, 0) for ctrl in controllers]
    assert all(lane_ready(run.scenario, run.controller) for run in runs)
    for run, row in zip(runs, run_lanes(runs, spec.metrics), strict=True):
        assert_same_row(row, simulate(run.scenario, run.controller, seed=0), spec.metrics)


def test_the_lane_ready_examples_are_the_ones_listed() -> None:
    # A new example that a lane can hold joins the test above by its name; one that it
    # cannot hold must be named in the exclusions (so none is left out silently).
    held = {
        path.name
        for path in EXAMPLES.glob("*.toml")
        if isinstance(auvsmc.load(path).scenario, auvsmc.Scenario)
        and all(
            lane_ready(auvsmc.load(path).scenario, c)
            for c in auvsmc.load(path).controllers.values()
        )
    }
    assert held == set(LANE_FILES)
