"""``auvsmc tune``: best.toml, reproducibility across workers, interrupt and resume, Pareto
fronts, and bad input (exit code 2, the field named, nothing run)."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

optuna = pytest.importorskip("optuna")

from optuna.trial import FrozenTrial, TrialState  # noqa: E402

import auvsmc  # noqa: E402
from auvsmc.cli import main  # noqa: E402
from auvsmc.files.scenario_file import load  # noqa: E402
from auvsmc.sim.engine import simulate  # noqa: E402
from auvsmc.tuning.evaluate import PendingScore, Score  # noqa: E402
from auvsmc.tuning.runner import INDEX, STUDY_NAME  # noqa: E402

# 2 s runs (metric windows inside them), two drawn fields, BLC with two tuned ranges.
BASE = """\
seed = 0
duration = 2.0
[metrics]
steady_start = 1.0
chattering_start = 0.5
[uncertainty]
"variation.phase" = { dist = "uniform", low = 0.0, high = 6.283185307179586 }
"disturbances.0.amplitude" = { dist = "normal", mean = 0.5, std = 0.1 }
[controllers.blc]
[controllers.asmc]
[tune]
controller = "blc"
trials = 8
samples = 3
holdout = 4
"""
SINGLE = "objective = { rms_y = 1.0, rms_psi = 1.0, hf_amplitude_b = 0.1 }\n"
MULTI = 'objectives = [{ rms_y = 1.0, rms_psi = 1.0 }, "hf_amplitude_b"]\n'
SPACE = """\
[tune.space]
"controllers.blc.phi" = { low = 0.005, high = 0.5, log = true }
"controllers.blc.k" = { low = 1.0, high = 30.0 }
"""


def _file(tmp_path: Path, objective: str = SINGLE, space: str = SPACE, extra: str = "") -> Path:
    path = tmp_path / "tune.toml"
    path.write_text(BASE + extra + objective + space)
    return path


def _tune(file: Path, out: Path, *args: str) -> int:
    return main(["tune", str(file), "--out", str(out), *args])


def test_tiny_budget_writes_a_best_toml_that_validates_and_runs(tmp_path: Path) -> None:
    file = _file(tmp_path)
    assert _tune(file, tmp_path / "out") == 0
    trials = pd.read_csv(tmp_path / "out" / "trials.csv")
    assert list(trials["number"]) == list(range(8))
    for column in ("state", "controllers.blc.phi", "controllers.blc.k", "rms_y", "failure_rate"):
        assert column in trials.columns
    feasible = trials[(trials["state"] == "COMPLETE") & trials["feasible"]]
    best = feasible.loc[feasible["objective"].idxmin()]
    # The objective column is the weighted sum of the metric statistics (mean over 3 samples).
    weighted = best["rms_y"] + best["rms_psi"] + 0.1 * best["hf_amplitude_b"]
    assert best["objective"] == pytest.approx(weighted, rel=1e-12)
    spec = load(tmp_path / "out" / "best.toml")
    blc = spec.controllers["blc"]
    assert blc.phi == pytest.approx(best["controllers.blc.phi"], rel=1e-12)
    assert blc.k == pytest.approx((best["controllers.blc.k"],) * 2, rel=1e-12)  # both channels
    assert spec.controllers["asmc"] == load(file).controllers["asmc"]
    assert simulate(spec.scenario, blc, seed=0).status == "ok"
    report = (tmp_path / "out" / "report.md").read_text()
    assert "holdout (4)" in report and "file" in report
    for name in ("history.png", "importance.png", "study.db", "scores.json"):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_the_trials_of_a_file_with_drag_run_with_the_drag(tmp_path: Path) -> None:
    # The same study (seed, sampler, samples) with and without [drag]: the sampled gains are
    # the same, the metrics are not, and best.toml keeps the section.
    plain = _file(tmp_path)
    dragged = tmp_path / "drag.toml"
    drag = "[drag]\nscale = 2.0\nh = 0.1\n[tune]\n"
    dragged.write_text(plain.read_text().replace("[tune]\n", drag))
    assert _tune(plain, tmp_path / "plain", "--trials", "2", "--holdout", "0") == 0
    assert _tune(dragged, tmp_path / "drag", "--trials", "2", "--holdout", "0") == 0
    a = pd.read_csv(tmp_path / "plain" / "trials.csv")
    b = pd.read_csv(tmp_path / "drag" / "trials.csv")
    assert list(a["controllers.blc.phi"]) == list(b["controllers.blc.phi"])
    assert (a["iae_y"] != b["iae_y"]).all()
    assert load(tmp_path / "drag" / "best.toml").scenario.drag.scale == 2.0


def test_trials_table_is_identical_for_one_and_two_workers(tmp_path: Path) -> None:
    file = _file(tmp_path)
    assert _tune(file, tmp_path / "w1", "--workers", "1") == 0
    assert _tune(file, tmp_path / "w2", "--workers", "2") == 0
    one = (tmp_path / "w1" / "trials.csv").read_bytes()
    assert one == (tmp_path / "w2" / "trials.csv").read_bytes()
    # Every trial ran the same samples: the metrics differ only through the gains (a trial
    # with the file's gains would score exactly the file's score).
    assert len(set(pd.read_csv(tmp_path / "w1" / "trials.csv")["objective"])) > 1


def test_the_storage_holds_every_trial_as_sampled_in_memory(tmp_path: Path) -> None:
    """The study is sampled in memory and written through to study.db: what tune() reads back
    from the file equals the study of a run kept in memory only, trial for trial."""
    file = _file(tmp_path)
    in_memory, memory_frame = auvsmc.tune(file)
    stored, stored_frame = auvsmc.tune(file, out=tmp_path / "out")
    assert not isinstance(stored._storage, optuna.storages.InMemoryStorage)
    pd.testing.assert_frame_equal(memory_frame, stored_frame)
    assert len(stored.trials) == len(in_memory.trials) == 8
    for a, b in zip(in_memory.trials, stored.trials, strict=True):
        assert (a.number, a.state, a.params, a.values) == (b.number, b.state, b.params, b.values)
        assert a.distributions == b.distributions
        assert (a.user_attrs, a.system_attrs) == (b.user_attrs, b.system_attrs)


def test_interrupt_then_resume_reaches_exactly_the_trials(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    file = _file(tmp_path)
    assert _tune(file, tmp_path / "straight") == 0
    calls = {"n": 0}
    original = PendingScore.result

    def interrupted(self: PendingScore) -> Score:
        calls["n"] += 1
        if calls["n"] == 4:  # KeyboardInterrupt while trial 3 is awaited (an in-process hook)
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(PendingScore, "result", interrupted)
    assert _tune(file, tmp_path / "cut") == 130
    stored = _stored(tmp_path / "cut" / "study.db")
    # Trials 3 and 4 were asked (4 while 3 ran): both are marked interrupted, none is running.
    assert [t.number for t in stored if t.user_attrs.get("interrupted")] == [3, 4]
    assert all(t.state.is_finished() for t in stored) and len(stored) == 5
    monkeypatch.setattr(PendingScore, "result", original)
    assert _tune(file, tmp_path / "cut", "--resume") == 0
    cut = pd.read_csv(tmp_path / "cut" / "trials.csv")
    assert sorted(cut["number"]) == list(range(8))  # each number once, none lost
    # The interrupted trials (storage trials 3 and 4) failed and ran again as indices 3, 4.
    assert not {3, 4} & set(cut["optuna_trial"]) and cut["optuna_trial"].nunique() == 8
    straight = pd.read_csv(tmp_path / "straight" / "trials.csv")
    # A resumed study asks exactly what the uninterrupted one asked.
    pd.testing.assert_frame_equal(
        cut.drop(columns="optuna_trial"), straight.drop(columns="optuna_trial")
    )
    # --resume with more trials continues up to them; with a changed file it is refused.
    assert _tune(file, tmp_path / "cut", "--resume", "--trials", "10") == 0
    assert len(pd.read_csv(tmp_path / "cut" / "trials.csv")) == 10


def _stored(db: Path) -> list[FrozenTrial]:
    """The trials in a study.db, read by optuna in this process."""
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{db}")
    return study.get_trials(deepcopy=False)


def _counted_in(db: Path) -> int:
    """Trials told and not interrupted in a study.db, read with sqlite3 (WAL: while written)."""
    if not db.exists():
        return 0
    with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30)) as con:
        try:
            (n,) = con.execute(
                "SELECT COUNT(*) FROM trials WHERE state IN ('COMPLETE', 'FAIL') AND trial_id "
                "NOT IN (SELECT trial_id FROM trial_user_attributes WHERE key = 'interrupted')"
            ).fetchone()
        except sqlite3.OperationalError:  # the tables are not created yet
            return 0
    return int(n)


def test_sigint_then_resume_reaches_exactly_the_trials(tmp_path: Path) -> None:
    """A real SIGINT to the process group of ``auvsmc tune`` (as Ctrl-C in a terminal) once a
    trial is stored (an event in study.db, polled); --resume then counts exactly the asked
    trials, each index once, as an uninterrupted run does.

    The interrupted run asks for 100 000 trials, so it cannot end before the signal however
    fast or loaded the machine; --resume asks for a few more than the signal left stored.
    Its output goes to files (a pipe nobody reads could block it).
    """
    file = _file(tmp_path)
    out = tmp_path / "cut"
    log = tmp_path / "tune.log"
    script = "import sys; from auvsmc.cli import main; sys.exit(main(sys.argv[1:]))"
    command = [sys.executable, "-c", script, "tune", str(file), "--out", str(out)]
    with log.open("w") as sink:
        proc = subprocess.Popen(
            [*command, "--trials", "100000", "--samples", "2", "--workers", "2"],
            stdin=subprocess.DEVNULL,
            stdout=sink,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            guard = time.monotonic() + 300.0  # against a hung run; not a timing the test needs
            while _counted_in(out / "study.db") < 1:
                assert proc.poll() is None, f"tune ended before the signal: {log.read_text()}"
                assert time.monotonic() < guard, f"no trial stored in 300 s: {log.read_text()}"
                time.sleep(0.02)
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=300)
            except subprocess.TimeoutExpired:
                pytest.fail(f"tune still running 300 s after SIGINT: {log.read_text()}")
        finally:  # a failed check must not leave a 100 000-trial run going
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    err = " ".join(log.read_text().split())
    assert proc.returncode == 130, err
    assert "--resume" in err
    before = _stored(out / "study.db")
    cut = [t for t in before if not t.user_attrs.get("interrupted")]
    assert len(cut) >= 1 and all(t.state.is_finished() for t in before)
    trials = len(cut) + 3
    assert _tune(file, out, "--resume", "--trials", str(trials), "--samples", "2") == 0
    stored = _stored(out / "study.db")
    counted = [t for t in stored if not t.user_attrs.get("interrupted")]
    assert sorted(t.user_attrs[INDEX] for t in counted) == list(range(trials))  # each once
    assert all(t.state == TrialState.COMPLETE for t in counted)
    # The trials interrupted with their gains drawn ran again with them.
    reran = {json.dumps(t.params, sort_keys=True) for t in counted}
    interrupted = [t for t in stored if t.user_attrs.get("interrupted")]
    assert interrupted and all(t.state == TrialState.FAIL for t in interrupted)
    assert all(json.dumps(t.params, sort_keys=True) in reran for t in interrupted)
    table = pd.read_csv(out / "trials.csv")
    assert list(table["number"]) == list(range(trials))
    assert sorted(table["optuna_trial"]) == sorted(t.number for t in counted)
    # The resumed study asked exactly what an uninterrupted one asks.
    assert _tune(file, tmp_path / "straight", "--trials", str(trials), "--samples", "2") == 0
    straight = pd.read_csv(tmp_path / "straight" / "trials.csv")
    pd.testing.assert_frame_equal(
        table.drop(columns="optuna_trial"), straight.drop(columns="optuna_trial")
    )


def test_resume_refuses_a_changed_file_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _file(tmp_path)
    assert _tune(file, tmp_path / "out", "--trials", "2") == 0
    file.write_text(
        file.read_text().replace("[controllers.blc]", "[controllers.blc]\nk = [9.0, 8.0]")
    )
    capsys.readouterr()
    assert _tune(file, tmp_path / "out", "--resume") == 2
    assert "controllers.blc.k.0 (was 8.0, now 9.0)" in capsys.readouterr().err


def _dominated(points: np.ndarray, p: np.ndarray) -> bool:
    return bool(np.any(np.all(points <= p, axis=1) & np.any(points < p, axis=1)))


def test_multi_objective_front_has_no_dominated_point(tmp_path: Path) -> None:
    file = _file(tmp_path, MULTI, extra="population = 4\n")
    assert _tune(file, tmp_path / "out", "--trials", "12") == 0
    trials = pd.read_csv(tmp_path / "out" / "trials.csv")
    ok = trials[(trials["state"] == "COMPLETE") & trials["feasible"]]
    every = ok[["objective_0", "objective_1"]].to_numpy()
    front = pd.read_csv(tmp_path / "out" / "pareto.csv")
    points = front[["objective_0", "objective_1"]].to_numpy()
    assert len(points) >= 1
    assert not any(_dominated(every, p) for p in points)
    # ... and every trial that nothing dominates is on the front.
    expected = {n for n, p in zip(ok["number"], every, strict=True) if not _dominated(every, p)}
    assert set(front["number"]) == expected
    assert {"holdout_objective_0", "holdout_objective_1"} <= set(front.columns)
    # best.toml holds a front point (the knee).
    blc = load(tmp_path / "out" / "best.toml").controllers["blc"]
    assert any(math.isclose(blc.phi, v, rel_tol=1e-12) for v in front["controllers.blc.phi"])
    assert (tmp_path / "out" / "pareto.png").stat().st_size > 0


BAD = [
    (SINGLE, SPACE.replace("blc.phi", "blc.phu"), "", "tune.space.controllers.blc.phu", "phi"),
    (SINGLE, SPACE.replace("high = 0.5", "high = 0.005"), "", "empty range", "controllers.blc.phi"),
    (
        SINGLE,
        SPACE.replace("low = 1.0, high = 30.0", "low = 30.0, high = 1.0"),
        "",
        "inverted range",
        "controllers.blc.k",
    ),
    (
        SINGLE,
        SPACE + '"controllers.blc.label" = { low = 0.0, high = 1.0 }\n',
        "",
        "not tunable",
        "controllers.blc.label",
    ),
    (
        SINGLE,
        SPACE + '"noise.y.snr_db" = { low = 10.0, high = -40.0 }\n',
        "",
        "inverted range",
        "tune.space.noise.y.snr_db",
    ),
    ("objective = { rms_yy = 1.0 }\n", SPACE, "", "tune.objective.rms_yy", "did you mean 'rms_y'"),
    (SINGLE, SPACE, "", "--trials", "--trials=0"),
    (SINGLE, SPACE, "", "--samples", "--samples=0"),
    (SINGLE, SPACE, "", "--storage", "--storage=sqlite:////nonexistent-dir/x/y/study.db"),
    (
        SINGLE.replace("1.0, rms_psi", "1.0, rms_psi"),
        SPACE,
        "controller = 'blx'\n",
        "tune.controller",
        "did you mean 'blc'",
    ),
]


@pytest.mark.parametrize(("objective", "space", "extra", "field", "detail"), BAD)
def test_bad_input_exits_2_naming_the_field_before_anything_runs(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    objective: str,
    space: str,
    extra: str,
    field: str,
    detail: str,
) -> None:
    text = BASE.replace('controller = "blc"\n', "") if extra else BASE
    path = tmp_path / "tune.toml"
    path.write_text(text.replace("[tune]\n", "[tune]\n" + extra) + objective + space)
    options = [detail] if detail.startswith("--") else []
    out = tmp_path / "out"
    assert _tune(path, out, *options) == 2
    err = capsys.readouterr().err
    assert field in err
    if not detail.startswith("--"):
        assert detail in err
    assert not (out / "trials.csv").exists() and not (out / "study.db").exists()


@pytest.mark.parametrize(("key", "line"), [("trials", "trials = 8"), ("samples", "samples = 3")])
def test_trials_or_samples_in_the_file_below_one_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], key: str, line: str
) -> None:
    path = tmp_path / "tune.toml"
    path.write_text(BASE.replace(line, f"{key} = 0") + SINGLE + SPACE)
    assert _tune(path, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert f"tune.{key}" in err and "greater than or equal to 1" in err


def test_python_api_returns_the_study_and_the_trials_table(tmp_path: Path) -> None:
    import auvsmc
    from auvsmc.tuning import tune

    assert auvsmc.tune is tune
    study, frame = auvsmc.tune(_file(tmp_path), "blc", trials=3, samples=2)  # in memory
    assert len(study.trials) == 3 and list(frame["number"]) == [0, 1, 2]
    assert frame["objective"].min() == pytest.approx(min(t.value for t in study.trials))


def _front_dir(path: Path, label: str, points: list[tuple[float, float]]) -> Path:
    import json

    path.mkdir()
    record = {
        "controller": label,
        "objectives": ["tracking", "chattering"],
        "best_trial": 0,
        "scores": {"file@holdout": {"values": [1.0, 1.0], "failure_rate": 0.0}},
    }
    (path / "scores.json").write_text(json.dumps(record))
    frame = pd.DataFrame(
        {
            "holdout_objective_0": [p[0] for p in points],
            "holdout_objective_1": [p[1] for p in points],
            "holdout_failure_rate": [0.0] * len(points),
        }
    )
    frame.to_csv(path / "pareto.csv", index=False)
    return path


def test_tune_compare_reports_the_least_chattering_at_equal_tracking(tmp_path: Path) -> None:
    # Law a: (0.1, 4), (0.2, 2), (0.4, 1); law b: (0.1, 3), (0.4, 2) and a point that the
    # holdout shows dominated, (0.3, 2.5). Common tracking range: [0.1, 0.4].
    a = _front_dir(tmp_path / "a", "a", [(0.1, 4.0), (0.2, 2.0), (0.4, 1.0)])
    b = _front_dir(tmp_path / "b", "b", [(0.1, 3.0), (0.4, 2.0), (0.45, 2.5)])
    out = tmp_path / "fronts.png"
    assert main(["tune-compare", str(a), str(b), "--out", str(out), "--levels", "3"]) == 0
    rows = [line for line in out.with_suffix(".md").read_text().splitlines() if line[:3] == "| 0"]
    # Levels 0.1, 0.2, 0.4 (geometric): a chatters 4, 2, 1; b 3, 3, 2.
    assert rows == ["| 0.1 | 4 | 3 | b |", "| 0.2 | 2 | 3 | a |", "| 0.4 | 1 | 2 | a |"]
    assert out.stat().st_size > 0


def test_cma_es_is_selectable_and_a_locked_directory_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import auvsmc
    from auvsmc.io import exclusive_writer

    study, frame = auvsmc.tune(_file(tmp_path), trials=3, samples=1, sampler="cmaes")
    assert type(study.sampler).__name__ == "CmaEsSampler" and len(frame) == 3
    with exclusive_writer(tmp_path / "busy"):
        assert _tune(_file(tmp_path), tmp_path / "busy") == 2
    assert "is being written by" in capsys.readouterr().err


def test_a_scenario_field_is_tuned_and_written_into_the_best_file(tmp_path: Path) -> None:
    # Beside the controller's gains, a scenario field (here the noise's SNR; on a torpedo AUV
    # the guidance's lookahead, SPEC §11) is a tuned parameter: every trial's scenario has the
    # trial's value, and best.toml writes it at its place.
    path = _file(tmp_path)
    text = path.read_text().replace(
        "[tune.space]\n", '[tune.space]\n"noise.y.snr_db" = { low = 20.0, high = 40.0 }\n'
    )
    path.write_text(text)
    assert _tune(path, tmp_path / "out", "--trials", "3", "--holdout", "0") == 0
    trials = pd.read_csv(tmp_path / "out" / "trials.csv")
    assert trials["noise.y.snr_db"].between(20.0, 40.0).all()
    best = (tmp_path / "out" / "best.toml").read_text()
    assert float(tomllib.loads(best)["noise"]["y"]["snr_db"]) in set(trials["noise.y.snr_db"])
