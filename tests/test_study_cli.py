"""The study commands: montecarlo, sweep and report, a killed study resumed, and the report's
numbers against the results computed directly."""

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from auvsmc.cli.app import _dask_flag, main
from auvsmc.files.scenario_file import loads
from auvsmc.files.sections import parse_set
from auvsmc.studies.report import noise_curve
from auvsmc.studies.statistics import failures, statistics
from auvsmc.studies.storage import read_results
from auvsmc.studies.study import Study, run_study

FILE = """
seed = 1
duration = 2.0
[metrics]
steady_start = 1.0
chattering_start = 1.0
[controllers.asmc]
[controllers.blc]
[uncertainty]
"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }
"controllers.blc.phi" = { dist = "normal", mean = 0.05, std = 0.05 }
"""


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(FILE)
    return path


def test_dask_alone_means_a_local_cluster():
    assert _dask_flag(["montecarlo", "f.toml", "--dask"]) == [
        "montecarlo",
        "f.toml",
        "--dask",
        "local",
    ]
    assert _dask_flag(["--dask", "--runs", "3"]) == ["--dask", "local", "--runs", "3"]
    assert _dask_flag(["--dask", "tcp://10.0.0.1:8786"]) == ["--dask", "tcp://10.0.0.1:8786"]
    assert _dask_flag(["--dask", "f.toml"]) == ["--dask", "local", "f.toml"]


def test_montecarlo_sweep_and_report_from_the_command_line(scenario_file, tmp_path, capsys):
    out = tmp_path / "mc.parquet"
    assert main(["montecarlo", str(scenario_file), "--runs", "6", "--out", str(out)]) == 0
    frame = read_results(out)
    assert len(frame) == 12 and set(frame["controller"]) == {"asmc", "blc"}
    err = capsys.readouterr().err
    assert "12 runs = 1 grid point(s) x 6 sample(s) x 2 controller(s)" in err
    assert "12 of 12 are in" in err
    # the same study again refuses to overwrite, and --resume has nothing to do
    assert main(["montecarlo", str(scenario_file), "--runs", "6", "--out", str(out)]) == 2
    assert "use --resume" in capsys.readouterr().err
    assert (
        main(["montecarlo", str(scenario_file), "--runs", "6", "--out", str(out), "--resume"]) == 0
    )
    assert "computed 0 runs" in capsys.readouterr().err

    sweep = tmp_path / "sw.parquet"
    assert (
        main(
            [
                "sweep",
                str(scenario_file),
                "--set",
                "noise.y.snr_db,noise.psi.snr_db=50,30",
                "--runs",
                "4",
                "--out",
                str(sweep),
                "--controllers",
                "blc",
                "--trajectories",
                "0-1",
                "--trajectory-store",
                str(tmp_path / "t.zarr"),
            ]
        )
        == 0
    )
    frame = read_results(sweep)
    assert len(frame) == 8 and set(frame["noise.y.snr_db"]) == {50.0, 30.0}
    report = tmp_path / "report"
    assert main(["report", str(sweep), "--out", str(report)]) == 0
    for name in (
        "summary.md",
        "statistics.csv",
        "failures.csv",
        "distributions.png",
        "noise_sensitivity.png",
        "noise_sensitivity.csv",
    ):
        assert (report / name).stat().st_size > 0, name
    text = (report / "summary.md").read_text()
    assert "runs: 8 of 8 (complete)" in text and "Noise sensitivity" in text
    assert main(["report", str(sweep), "--out", str(report)]) == 2  # no silent overwrite


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["montecarlo", "{file}", "--out", "{out}"], "--runs: give the number of samples"),
        (["sweep", "{file}", "--out", "{out}"], "sweep: no axis"),
        (
            ["sweep", "{file}", "--out", "{out}", "--set", "noise.y.snr=1"],
            "--set noise.y.snr: no such field; did you mean 'noise.y.snr_db'?",
        ),
        (["sweep", "{file}", "--out", "{out}", "--set", "ts=0"], "ts: Input should be greater"),
        (
            ["montecarlo", "{file}", "--out", "{out}", "--runs", "2", "--controllers", "smc"],
            "smc not in the file",
        ),
        (
            ["montecarlo", "{file}", "--out", "{out}", "--runs", "2", "--resume", "--force"],
            "give one",
        ),
        (
            ["montecarlo", "{file}", "--out", "{out}", "--runs", "2", "--trajectories", "0"],
            "--trajectory-store",
        ),
        (
            [
                "montecarlo",
                "{file}",
                "--out",
                "{out}",
                "--runs",
                "2",
                "--trajectories",
                "5",
                "--trajectory-store",
                "t.zarr",
            ],
            "samples must be in 0..1",
        ),
        (
            ["montecarlo", "{file}", "--out", "{out}", "--runs", "2", "--resume"],
            "no results to resume",
        ),
        (["report", "{out}", "--out", "{out}"], "not the results of an auvsmc study"),
    ],
)
def test_study_usage_errors_exit_2_with_a_message(scenario_file, tmp_path, capsys, args, message):
    out = tmp_path / "none.parquet"
    argv = [a.format(file=scenario_file, out=out) for a in args]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def _cli(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "auvsmc.cli.app", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _wait_for_parts(out: Path, n: int, proc, timeout=120.0):
    start = time.monotonic()
    while time.monotonic() - start < timeout:
        if len(list(out.glob("part-*.parquet"))) >= n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"the study ended first: {proc.communicate()}")
        time.sleep(0.01)
    raise AssertionError("no chunk stored in time")


@pytest.fixture(scope="module")
def long_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("long") / "long.toml"
    path.write_text(FILE.replace("duration = 2.0", "duration = 10.0"))
    return path


def _uninterrupted(path, runs, out):
    study = Study(loads(path.read_text()), runs=runs)
    run_study(study, out, workers=1)
    return read_results(out)


def _kill_after_parts(args, out: Path, n: int) -> None:
    """Start the study of ``args`` and SIGKILL it and its workers once ``n`` chunks are stored
    (an event on disk, polled). A study that ends first is left to end: a loaded machine can
    keep the test from looking for as long as the rest of the study takes."""
    proc = _cli(*args)
    guard = time.monotonic() + 120.0  # against a hung study; not a timing the test needs
    while len(list(out.glob("part-*.parquet"))) < n and proc.poll() is None:
        assert time.monotonic() < guard, "no chunk stored in 120 s"
        time.sleep(0.01)
    with contextlib.suppress(ProcessLookupError):  # it may have ended, workers and all
        os.killpg(proc.pid, signal.SIGKILL)
    _, err = proc.communicate()
    assert proc.returncode in (0, -signal.SIGKILL), err


def test_a_killed_study_resumed_equals_the_uninterrupted_one(long_file, tmp_path):
    """SIGKILL the study and its worker processes mid-way; --resume finishes it exactly.

    The kill follows the second stored chunk. A study that stored every chunk before the
    signal is run again with twice the samples, so the kill lands mid-way however fast or
    loaded the machine, and the test's result does not depend on it."""
    runs = 150
    while True:
        out = tmp_path / f"k{runs}.parquet"
        args = ["montecarlo", str(long_file), "--runs", str(runs), "--out", str(out)]
        args += ["--workers", "2", "--chunk-size", "10"]
        _kill_after_parts(args, out, 2)
        partial = read_results(out)  # readable: every stored chunk is whole
        if len(partial) < 2 * runs:
            break
        runs *= 2
    assert 20 <= len(partial) and partial["run"].is_unique
    proc = _cli(*args, "--resume")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert f"computed {2 * runs - len(partial)} runs" in " ".join(err.split())
    expected = _uninterrupted(long_file, runs, tmp_path / "u.parquet")
    pd.testing.assert_frame_equal(read_results(out), expected)


def test_ctrl_c_stops_with_code_130_and_keeps_what_finished(long_file, tmp_path):
    """SIGINT after the first stored chunk (an event on disk); 100 000 samples of 10 s runs
    cannot finish before the signal, however loaded the machine (issue 11, item 24)."""
    out = tmp_path / "c.parquet"
    proc = _cli(
        "montecarlo",
        str(long_file),
        "--runs",
        "100000",
        "--out",
        str(out),
        "--workers",
        "1",
        "--chunk-size",
        "10",
    )
    try:
        _wait_for_parts(out, 1, proc)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:  # a failed check must not leave a 100 000-sample study running
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "--resume" in err and "interrupted" in err
    done = len(read_results(out))
    assert 10 <= done < 200_000 and done % 10 == 0  # whole chunks only


# --- report numbers against the results --------------------------------------------------------


@pytest.fixture(scope="module")
def sweep_results(tmp_path_factory):
    spec = loads(FILE)
    axis = parse_set("noise.y.snr_db,noise.psi.snr_db=50,30", spec.document(), spec.controllers)
    study = Study(spec, runs=10, axes=[axis])
    out = tmp_path_factory.mktemp("sweep") / "s.parquet"
    run_study(study, out, workers=1)
    return read_results(out)


def test_statistics_are_those_of_the_finished_rows(sweep_results):
    stats = statistics(sweep_results, "exclude")
    rows = sweep_results[
        (sweep_results["point"] == 1)
        & (sweep_results["controller"] == "blc")
        & (sweep_results["status"] == "ok")
    ]
    assert len(rows) > 0
    rec = stats[
        (stats["point"] == 1) & (stats["controller"] == "blc") & (stats["metric"] == "rms_y")
    ].iloc[0]
    values = rows["rms_y"].to_numpy()
    assert rec["n"] == len(values)
    assert rec["mean"] == pytest.approx(values.mean(), rel=1e-12)
    assert rec["std"] == pytest.approx(values.std(ddof=1), rel=1e-12)
    assert rec["p50"] == pytest.approx(np.median(values), rel=1e-12)
    assert rec["max"] == values.max() and rec["min"] == values.min()


def test_failure_rates_count_the_invalid_draws(sweep_results):
    # phi ~ N(0.05, 0.05): about 16 % of the draws are <= 0, so those blc runs are invalid
    table = failures(sweep_results)
    for _, rec in table.iterrows():
        group = sweep_results[
            (sweep_results["point"] == rec["point"])
            & (sweep_results["controller"] == rec["controller"])
        ]
        assert rec["runs"] == len(group)
        assert rec["failure_rate"] == pytest.approx((group["status"] != "ok").mean())
    blc = sweep_results[sweep_results["controller"] == "blc"]
    assert ((blc["status"] == "invalid") == (blc["controllers.blc.phi"] <= 0)).all()


def test_noise_curve_is_the_median_per_snr(sweep_results):
    curve = noise_curve(sweep_results, "noise.y.snr_db")
    assert sorted(curve["snr_db"].unique()) == [30.0, 50.0]
    for _, rec in curve.iterrows():
        rows = sweep_results[
            (sweep_results["controller"] == rec["controller"])
            & (sweep_results["noise.y.snr_db"] == rec["snr_db"])
            & (sweep_results["status"] == "ok")
        ]
        assert rec["chattering_b_median"] == pytest.approx(np.median(rows["chattering_b"]))
    # more noise, more chattering: every controller chatters more at 30 dB than at 50 dB
    for ctrl, part in curve.groupby("controller"):
        by_snr = part.set_index("snr_db")["chattering_b_median"]
        assert by_snr[30.0] > by_snr[50.0], ctrl


@pytest.mark.parametrize("name", ["montecarlo.toml", "noise_sweep.toml"])
def test_study_examples_run(name, tmp_path):
    from auvsmc.files.scenario_file import load

    spec = load(Path(__file__).parents[1] / "examples" / name)
    study = Study(spec, runs=2)
    run_study(study, tmp_path / "r.parquet", workers=1)
    frame = read_results(tmp_path / "r.parquet")
    assert len(frame) == study.n_runs == 2 * study.n_points * 4
    assert (frame["status"] == "ok").all()
    assert set(study.varied) <= set(frame.columns)
