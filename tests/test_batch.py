"""simulate_many: one row per run, independent of the number of workers, failures kept."""

from __future__ import annotations

import math
import signal
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import auvsmc
from auvsmc.sim.engine import measurement_noise
from auvsmc.sim.metrics import summary

SHORT = auvsmc.paper_scenario(duration=1.0)


@pytest.mark.parametrize("engine", ["scalar", "lanes"])
def test_rows_match_single_runs(engine: str) -> None:
    # The scalar engine's rows are the single runs' summaries to the bit; the lane engine's
    # sum the same samples in another order (tests/test_lanes.py): 1e-10.
    controllers = [auvsmc.controller("asmc"), auvsmc.controller("bartoszewicz-2")]
    scenarios = [SHORT, auvsmc.paper_scenario(duration=1.0, noise=False)]
    frame = auvsmc.simulate_many(
        scenarios,
        controllers,
        seeds=[3, 5],
        workers=1,
        engine=engine,  # type: ignore[arg-type]
    )
    rel = 0.0 if engine == "scalar" else 1e-10
    assert len(frame) == 2 * 2 * 2
    assert list(frame["run"]) == list(range(8))
    expected = [(si, c.display_name, seed) for si in (0, 1) for c in controllers for seed in (3, 5)]
    assert list(zip(frame["scenario"], frame["controller"], frame["seed"], strict=True)) == expected
    for row in frame.itertuples():
        single = summary(
            auvsmc.simulate(
                scenarios[row.scenario],
                controllers[0 if row.controller == "asmc" else 1],
                seed=row.seed,
            )
        )
        for key, value in single.items():
            got = getattr(row, key)
            if isinstance(value, str) or not rel:
                assert got == value or (
                    isinstance(value, float) and math.isnan(value) and math.isnan(got)
                ), key
            else:
                assert got == pytest.approx(value, rel=rel, abs=1e-14, nan_ok=True), key


def test_bit_identical_whatever_the_workers() -> None:
    ctrl = auvsmc.controller("blc")
    serial = auvsmc.simulate_many(SHORT, ctrl, seeds=12, workers=1, chunk_size=5)
    parallel = auvsmc.simulate_many(SHORT, ctrl, seeds=12, workers=2, chunk_size=5)
    pd.testing.assert_frame_equal(serial, parallel, check_exact=True)
    assert serial["iae_y"].nunique() == 12  # the seeds really differ


def test_failed_runs_are_rows() -> None:
    bad = auvsmc.paper_scenario(
        duration=1.0, noise=False, initial_state=auvsmc.InitialState(psi=1.5707)
    )
    frame = auvsmc.simulate_many([SHORT, bad], auvsmc.controller("asmc"), seeds=2, workers=1)
    assert list(frame["status"]) == ["ok", "ok", "singular", "singular"]
    assert frame.loc[frame["status"] == "singular", "failure_time"].eq(0.0).all()
    assert frame.loc[frame["status"] == "singular", "message"].str.contains("singular").all()


def test_trajectories_on_request() -> None:
    frame = auvsmc.simulate_many(
        SHORT, auvsmc.controller("asmc"), seeds=2, workers=1, trajectories=True
    )
    results = list(frame["result"])
    assert all(isinstance(r, auvsmc.SimulationResult) for r in results)
    # Each kept result owns its arrays (no shared workspace).
    assert not np.array_equal(results[0].y_m, results[1].y_m)
    again = auvsmc.simulate(SHORT, auvsmc.controller("asmc"), seed=1)
    np.testing.assert_array_equal(results[1].delta_b, again.delta_b)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"seeds": 0}, "seeds"),
        ({"seeds": [-1]}, "seeds"),
        ({"workers": 0}, "workers"),
        ({"chunk_size": 0}, "chunk_size"),
    ],
)
def test_bad_arguments(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        auvsmc.simulate_many(SHORT, auvsmc.controller("blc"), **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seeds": [1.5]}, "seeds: each seed must be a non-negative integer, got 1.5"),
        ({"seeds": [0, "1"]}, "seeds: each seed must be a non-negative integer, got '1'"),
        ({"seeds": [True]}, "seeds: each seed must be a non-negative integer, got True"),
        (
            {"seeds": 2.0},
            "seeds: must be a count (an integer >= 1) or an iterable of non-negative "
            "integers, got 2.0",
        ),
        ({"workers": 1.5}, "workers: must be a positive integer or None (all cores), got 1.5"),
        ({"workers": True}, "workers: must be a positive integer or None (all cores), got True"),
        ({"chunk_size": 2.5}, "chunk_size: must be a positive integer, got 2.5"),
    ],
)
def test_non_integer_seeds_and_workers_are_refused(kwargs: dict, message: str) -> None:
    # Issue 22 item 21: seeds=[1.5] ran seed 1 and workers=1.5 was accepted.
    with pytest.raises(ValueError) as caught:
        auvsmc.simulate_many(SHORT, auvsmc.controller("blc"), **kwargs)
    assert str(caught.value) == message


def test_integer_like_seeds_and_workers_are_accepted() -> None:
    frame = auvsmc.simulate_many(
        SHORT, auvsmc.controller("blc"), seeds=[np.int64(3)], workers=np.int64(1)
    )
    assert list(frame["seed"]) == [3]


def test_bad_objects() -> None:
    with pytest.raises(ValueError, match="controllers"):
        auvsmc.simulate_many(SHORT, [], seeds=1)
    with pytest.raises(TypeError, match="scenarios"):
        auvsmc.simulate_many(["paper"], auvsmc.controller("blc"), seeds=1)  # type: ignore[list-item]


def test_handwritten_baseline_agrees() -> None:
    # The benchmark's baseline, written by hand without auvsmc's kernels, runs the same paper
    # run: both must agree to rounding, or the speed comparison would compare different work.
    sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
    from handwritten import simulate_handwritten

    sc = auvsmc.paper_scenario(duration=5.0)
    for name in ("asmc", "blc"):
        res = auvsmc.simulate(sc, auvsmc.controller(name), seed=4)
        noise = measurement_noise(sc.packed, 4)
        hand = simulate_handwritten(name, noise[:, 4], noise[:, 2])
        np.testing.assert_allclose(hand["x"][:, 4], res.y, rtol=0, atol=1e-9)
        np.testing.assert_allclose(hand["delta"][:, 1], res.delta_b, rtol=0, atol=1e-8)
        np.testing.assert_allclose(hand["d"][:, 0], res.d_v, rtol=0, atol=0)


def test_pool_workers_ignore_ctrl_c() -> None:
    """Ctrl-C in a terminal reaches the whole process group: a worker must not die of it (an
    idle one did, and the pool broke: ``auvsmc tune`` then failed with BrokenProcessPool
    instead of exiting 130, 1 run in 10 of its SIGINT test at load 2), the command stops it."""
    from auvsmc.sim.batch import worker_pool

    with worker_pool(1) as pool:
        assert pool.submit(signal.getsignal, signal.SIGINT).result() == signal.SIG_IGN
