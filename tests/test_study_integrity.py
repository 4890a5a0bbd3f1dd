"""Studies that cannot be corrupted: one writer, --force on studies only, identity, checked parts,
workers that die with their parent (issue 11).

Short runs (T = 1) keep these fast; a process is signalled only after an event (a stored part
on disk), never after a number of seconds.
"""

import contextlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from auvsmc.cli.app import main
from auvsmc.files.scenario_file import loads
from auvsmc.io import DirectoryLockedError, exclusive_writer
from auvsmc.studies.storage import StudyMismatchError, read_results
from auvsmc.studies.study import Study, run_study

FILE = """
seed = 2
duration = 1.0
[metrics]
steady_start = 0.5
chattering_start = 0.5
[controllers.asmc]
[controllers.blc]
[uncertainty]
"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }
"controllers.blc.phi" = { dist = "uniform", low = 0.02, high = 0.2 }
"""
REORDERED = FILE.replace(
    '"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }\n'
    '"controllers.blc.phi" = { dist = "uniform", low = 0.02, high = 0.2 }',
    '"controllers.blc.phi" = { dist = "uniform", low = 0.02, high = 0.2 }\n'
    '"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }',
)


def _study(text=FILE, runs=6, seed=None):
    return Study(loads(text), runs=runs, seed=seed)


@pytest.fixture(scope="module")
def expected(tmp_path_factory):
    """The uninterrupted study: 6 samples x 2 controllers in chunks of 4."""
    out = tmp_path_factory.mktemp("ref") / "ref.parquet"
    run_study(_study(), out, workers=1, chunk_size=4)
    return read_results(out)


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(FILE)
    return path


# --- one writer --------------------------------------------------------------------------------


def test_a_second_writer_is_refused_and_the_first_stays_exact(
    scenario_file, tmp_path, expected, capsys
):
    out = tmp_path / "w.parquet"
    codes = []

    def second_writers(done, total):
        if done and not codes:  # the first chunk is stored; the first writer holds the lock
            for extra in (["--resume"], ["--force", "--seed", "1"]):
                args = ["montecarlo", str(scenario_file), "--runs", "6", "--out", str(out)]
                codes.append(main([*args, "--workers", "1", *extra]))

    run_study(_study(), out, workers=1, chunk_size=4, progress=second_writers)
    assert codes == [2, 2]
    err = " ".join(capsys.readouterr().err.split())
    assert f"is being written by PID {os.getpid()}" in err
    pd.testing.assert_frame_equal(read_results(out), expected)


def test_a_lock_held_elsewhere_refuses_run_study(tmp_path):
    out = tmp_path / "l.parquet"
    with exclusive_writer(out), pytest.raises(DirectoryLockedError, match="PID"):
        run_study(_study(runs=1), out, workers=1)
    run_study(_study(runs=1), out, workers=1)  # a released lock is taken over
    assert len(read_results(out)) == 2


# --- --force replaces only a study -------------------------------------------------------------


def test_force_on_a_file_refuses_and_keeps_it(scenario_file, capsys):
    before = scenario_file.read_text()
    code = main(
        ["montecarlo", str(scenario_file), "--runs", "2", "--out", str(scenario_file), "--force"]
    )
    assert code == 2
    assert scenario_file.read_text() == before
    assert "is a file" in capsys.readouterr().err


def test_force_on_a_foreign_directory_or_a_fake_manifest_removes_nothing(tmp_path):
    foreign = tmp_path / "data"
    foreign.mkdir()
    (foreign / "precious.txt").write_text("x")
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "_study.json").write_text('{"not": "a study"}')
    (fake / "other.csv").write_text("1,2")
    for target in (foreign, fake):
        before = sorted(p.name for p in target.iterdir())
        with pytest.raises(StudyMismatchError, match="nothing was removed"):
            run_study(_study(runs=1), target, workers=1, force=True)
        assert sorted(p.name for p in target.iterdir()) == before


def test_force_on_a_study_with_a_stray_file_symlink_or_empty_name_is_refused(tmp_path):
    out = tmp_path / "s.parquet"
    run_study(_study(runs=1), out, workers=1)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(StudyMismatchError, match=r"notes\.txt"):
        run_study(_study(runs=1), out, workers=1, force=True)
    assert (out / "notes.txt").exists() and len(read_results(out)) == 2
    link = tmp_path / "link.parquet"
    link.symlink_to(out)
    with pytest.raises(StudyMismatchError, match="symbolic link"):
        run_study(_study(runs=1), link, workers=1, force=True)
    with pytest.raises(StudyMismatchError, match="empty name"):
        run_study(_study(runs=1), "", workers=1, force=True)


def test_force_replaces_a_study_and_leaves_no_lock_file(tmp_path, expected):
    out = tmp_path / "f.parquet"
    run_study(_study(seed=1), out, workers=1, chunk_size=5)
    run_study(_study(), out, workers=1, chunk_size=4, force=True)
    assert not list(out.glob("*.lock")) and not (out / "_writer.json").exists()
    pd.testing.assert_frame_equal(read_results(out), expected)


# --- identity ----------------------------------------------------------------------------------


def test_reordered_uncertainty_is_refused_before_the_plan(scenario_file, tmp_path, capsys):
    out = tmp_path / "o.parquet"
    run_study(_study(runs=2), out, workers=1)
    with pytest.raises(StudyMismatchError, match=r"\[uncertainty\] order"):
        run_study(_study(REORDERED, runs=2), out, workers=1, resume=True)
    scenario_file.write_text(
        REORDERED.replace("[controllers.asmc]", "[controllers.asmc]\nomega = 2.0")
    )
    capsys.readouterr()
    code = main(["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert code == 2
    assert "controllers.asmc.omega" in err and "document." not in err
    assert "runs =" not in err  # refused before the plan is printed


def test_resume_with_fewer_runs_is_refused(tmp_path):
    out = tmp_path / "r.parquet"
    run_study(_study(runs=4), out, workers=1)
    with pytest.raises(StudyMismatchError, match="not shrink"):
        run_study(_study(runs=2), out, workers=1, resume=True)
    assert len(read_results(out)) == 8


def test_a_manifest_without_definition_is_a_clear_error(tmp_path):
    out = tmp_path / "m.parquet"
    run_study(_study(runs=1), out, workers=1)
    manifest = json.loads((out / "_study.json").read_text())
    del manifest["definition"]
    (out / "_study.json").write_text(json.dumps(manifest))
    with pytest.raises(StudyMismatchError, match="definition"):
        run_study(_study(runs=1), out, workers=1, resume=True)
    with pytest.raises(StudyMismatchError, match="definition: missing"):
        read_results(out)


# --- checked parts -----------------------------------------------------------------------------


def _parts(out: Path) -> list[Path]:
    return sorted(out.glob("part-*.parquet"))


def test_a_duplicated_part_is_refused_naming_the_file(tmp_path):
    out = tmp_path / "d.parquet"
    run_study(_study(), out, workers=1, chunk_size=4)
    copy = out / "part-copy.parquet"
    shutil.copy(_parts(out)[0], copy)
    with pytest.raises(StudyMismatchError, match=r"part-copy\.parquet"):
        read_results(out)
    with pytest.raises(StudyMismatchError, match="duplicated"):
        run_study(_study(), out, workers=1, resume=True)


def test_a_part_of_another_study_is_refused(tmp_path):
    out, other = tmp_path / "a.parquet", tmp_path / "b.parquet"
    run_study(_study(runs=2), out, workers=1, chunk_size=2)
    run_study(_study(runs=4, seed=1), other, workers=1, chunk_size=2)
    foreign = _parts(other)[-1]
    shutil.copy(foreign, out / foreign.name)
    with pytest.raises(StudyMismatchError, match="another study"):
        read_results(out)
    with pytest.raises(StudyMismatchError, match=foreign.name):
        run_study(_study(runs=4), out, workers=1, resume=True)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_a_corrupt_part_is_moved_aside_and_recomputed(tmp_path, expected, damage):
    out = tmp_path / "c.parquet"
    run_study(_study(), out, workers=1, chunk_size=4)
    part = _parts(out)[1]
    data = part.read_bytes()
    part.write_bytes(
        {"truncate": data[: len(data) // 2], "garbage": b"x" * 100, "empty": b""}[damage]
    )
    with pytest.raises(StudyMismatchError, match="corrupt"):
        read_results(out)
    notices = []
    outcome = run_study(_study(), out, workers=1, chunk_size=4, resume=True, notice=notices.append)
    assert outcome.computed == 4
    assert len(notices) == 1 and part.name in notices[0] and "recomputed" in notices[0]
    pd.testing.assert_frame_equal(read_results(out), expected)


def test_a_part_whose_values_changed_fails_its_checksum(tmp_path):
    import pyarrow.parquet as pq

    out = tmp_path / "x.parquet"
    run_study(_study(runs=2), out, workers=1)
    part = _parts(out)[0]
    table = pq.read_table(part)
    rms = table.column("rms_y").to_pylist()
    rms[0] = 123.0
    changed = table.set_column(table.column_names.index("rms_y"), "rms_y", [rms])
    pq.write_table(changed, part)  # the metadata (and its checksum) kept
    with pytest.raises(StudyMismatchError, match="checksum"):
        read_results(out)


def test_a_removed_part_of_a_complete_study_is_reported(tmp_path):
    out = tmp_path / "g.parquet"
    run_study(_study(), out, workers=1, chunk_size=4)
    _parts(out)[0].unlink()
    with pytest.raises(StudyMismatchError, match="missing"):
        read_results(out)


# --- processes ---------------------------------------------------------------------------------


def test_killing_the_parent_leaves_no_process_of_the_study(scenario_file, tmp_path):
    psutil = pytest.importorskip("psutil")
    out = tmp_path / "k.parquet"
    # 20 000 samples: the study cannot finish before it is killed.
    args = ["montecarlo", str(scenario_file), "--runs", "20000", "--out", str(out)]
    # Output to a file, not a pipe: a surviving child holding a pipe would block the test.
    with (tmp_path / "log.txt").open("w") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "auvsmc.cli.app", *args, "--workers", "2", "--chunk-size", "4"],
            stdout=log,
            stderr=log,
            start_new_session=True,
        )
    children = []
    try:
        deadline = time.monotonic() + 120
        while not _parts(out):
            assert proc.poll() is None, (tmp_path / "log.txt").read_text()
            assert time.monotonic() < deadline, "no chunk stored in time"
            time.sleep(0.02)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 3  # the fork server and two workers (and the resource tracker)
        os.kill(proc.pid, signal.SIGKILL)  # the parent only, not its process group
        proc.wait(timeout=60)
        _, alive = psutil.wait_procs(children, timeout=30)
        assert not alive, [p.cmdline() for p in alive]
    finally:  # never leave a process behind, whatever failed
        for child in children:
            with contextlib.suppress(psutil.NoSuchProcess):
                child.kill()
        if proc.poll() is None:
            proc.kill()
            proc.wait()


ARMED_CHILD = """
import ctypes, os, signal
from auvsmc.sim.pool_lifetime import arm_forked_children

arm_forked_children()
r, w = os.pipe()
pid = os.fork()
if pid == 0:  # the child: is the kernel watching its parent, the server?
    value = ctypes.c_int(0)
    ctypes.CDLL(None).prctl(2, ctypes.byref(value), 0, 0, 0)  # PR_GET_PDEATHSIG
    os.write(w, str(value.value).encode())
    os._exit(0)
os.waitpid(pid, 0)
print(os.read(r, 16).decode())
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux's")
def test_a_forked_worker_is_watched_from_the_moment_it_exists():
    # The server arms each child in the child right after fork(), before it reads its task:
    # a server killed while a worker starts cannot leave that worker behind.
    run = subprocess.run([sys.executable, "-c", ARMED_CHILD], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(int(signal.SIGKILL))


def test_a_process_whose_parent_is_already_gone_exits_at_once():
    # The check after arming compares PIDs: a parent that died before (here: a PID that is not
    # this process's parent) makes the process exit with status 1, whatever that PID is now.
    code = (
        "import os\n"
        "from auvsmc.sim.pool_lifetime import die_with_parent\n"
        "die_with_parent(os.getppid() + 1)\n"
        "print('still running')\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert (run.returncode, run.stdout) == (1, "")


# --- numbered defects of issue 11 --------------------------------------------------------------


def test_item5_resume_with_fewer_runs_keeps_the_table_as_it_is(scenario_file, tmp_path, capsys):
    out = tmp_path / "five.parquet"
    assert main(["montecarlo", str(scenario_file), "--runs", "4", "--out", str(out)]) == 0
    code = main(["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out), "--resume"])
    assert code == 2 and "not shrink" in capsys.readouterr().err
    assert len(read_results(out)) == 8


@pytest.mark.parametrize(
    ("fields", "named"),
    [
        ({"ts": 5e-324}, "RK4 steps"),  # item 6: an overflow before
        ({"noise": {"y": {"snr_db": 4000.0}}}, "snr_db"),  # item 7
        ({"noise": {"psi": {"snr_db": -1e308}}}, "snr_db"),
        ({"reference": {"y": [{"kind": "sinusoid", "amplitude": 1e200}]}}, "amplitude"),
        ({"initial_state": {"y": 1e300}}, "initial_state"),
        ({"current": {"omega": 1e300}}, "omega"),
    ],
)
def test_items6_7_out_of_range_numbers_are_refused_naming_the_field(fields, named):
    from pydantic import ValidationError

    from auvsmc import paper_scenario

    with pytest.raises(ValidationError, match=named):
        paper_scenario(**fields)


def test_item8_a_non_finite_heading_ends_the_run_diverged_with_its_time():
    from auvsmc import controller, paper_scenario, simulate

    # A reference so steep that psi_m leaves the floats in one step (before: math domain error).
    scenario = paper_scenario(
        duration=0.01, reference={"psi": [{"kind": "sinusoid", "amplitude": 1e9, "omega": 1e6}]}
    )
    res = simulate(scenario, controller("asmc"), seed=0)
    assert res.status in ("diverged", "singular")
    assert res.failure_time is not None and res.failure_time <= 0.01
    assert "state" in res.message


def test_item9_compare_with_no_controller_label_is_a_clear_error(scenario_file, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", str(scenario_file), "--controllers", ",", "--out", str(out)]) == 2
    assert "--controllers" in capsys.readouterr().err
    assert not out.exists()


def test_item10_a_uniform_wider_than_the_floats_is_refused():
    from auvsmc.files.scenario_file import ConfigError

    text = FILE.replace("low = 0.4, high = 1.2", "low = -1e308, high = 1e308")
    with pytest.raises(ConfigError, match="high - low: must be finite"):
        loads(text)


def test_item14_the_scenario_cache_is_bounded_by_bytes(monkeypatch):
    from auvsmc.studies import chunks

    monkeypatch.setattr(chunks, "SCENARIO_CACHE_BYTES", 3 * 400 * 1001)  # about 3 scenarios
    monkeypatch.setattr(chunks, "_SCENARIOS", chunks.OrderedDict())
    study = _study(runs=8)
    context = chunks.ChunkContext(
        "test",
        study.definition.document,
        study.controllers,
        study.definition.metrics,
        study.owners,
    )
    rows, _ = chunks.run_chunk(context, study.planned_runs(range(16)))
    assert len(rows) == 16 and {r["status"] for r in rows} == {"ok"}
    held = sum(chunks._scenario_bytes(s) for s in chunks._SCENARIOS.values())
    assert 1 <= len(chunks._SCENARIOS) < 8  # 8 distinct scenarios were built
    assert held <= chunks.SCENARIO_CACHE_BYTES


def test_item15_an_empty_set_is_refused(scenario_file, tmp_path, capsys):
    out = tmp_path / "e.parquet"
    assert main(["sweep", str(scenario_file), "--set", "noise.y.snr_db=,,", "--out", str(out)]) == 2
    assert "no value" in capsys.readouterr().err and not out.exists()


def test_item16_the_same_set_path_twice_is_refused(scenario_file, tmp_path, capsys):
    out = tmp_path / "t.parquet"
    args = ["sweep", str(scenario_file), "--out", str(out)]
    code = main([*args, "--set", "noise.y.snr_db=40", "--set", "noise.y.snr_db=30"])
    assert code == 2 and "given twice" in capsys.readouterr().err and not out.exists()


def test_item17_a_bad_trajectory_store_is_refused_before_anything_is_created(
    scenario_file, tmp_path, capsys
):
    out = tmp_path / "s.parquet"
    args = ["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out)]
    code = main([*args, "--trajectories", "0", "--trajectory-store", str(tmp_path / "t.zip")])
    assert code == 2 and ".zarr" in capsys.readouterr().err
    assert not out.exists()


def test_item18_no_resume_advice_when_nothing_was_stored(scenario_file, tmp_path, capsys):
    out = tmp_path / "a-file" / "s.parquet"  # cannot be created: its parent is a file
    (tmp_path / "a-file").write_text("x")
    code = main(["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out)])
    err = capsys.readouterr().err
    assert code != 0 and "stopped" in err and "--resume" not in err


def test_item19_output_files_honour_the_umask(tmp_path):
    out = tmp_path / "u.parquet"
    old = os.umask(0o027)
    try:
        run_study(_study(runs=1), out, workers=1)
    finally:
        os.umask(old)
    for path in [out / "_study.json", *_parts(out)]:
        assert path.stat().st_mode & 0o777 == 0o640, path


def test_item21_paper_scenario_takes_the_parts_themselves():
    from auvsmc import paper_scenario
    from auvsmc.model.parts import ChannelNoise, Noise, ParameterVariation

    noise = Noise(y=ChannelNoise(snr_db=20.0))
    variation = ParameterVariation(amplitude=0.1)
    sc = paper_scenario(noise=noise, variation=variation)
    assert sc.noise == noise and sc.variation == variation
    with pytest.raises(TypeError, match="Noise"):
        paper_scenario(noise=3)


def test_item13_ctrl_c_with_dask_is_quiet(scenario_file, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "dask.parquet"
    args = ["montecarlo", str(scenario_file), "--runs", "20000", "--out", str(out), "--dask"]
    log = tmp_path / "log.txt"
    with log.open("w") as handle:
        proc = subprocess.Popen(
            [sys.executable, "-m", "auvsmc.cli.app", *args, "--workers", "2", "--chunk-size", "4"],
            stdout=subprocess.DEVNULL,
            stderr=handle,
            start_new_session=True,
        )
    try:
        deadline = time.monotonic() + 180
        while not _parts(out):
            assert proc.poll() is None, log.read_text()
            assert time.monotonic() < deadline, "no chunk stored in time"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C: the whole process group
        assert proc.wait(timeout=120) == 130
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    text = log.read_text()
    # Before: 102 lines of stderr with 5 KeyboardInterrupt tracebacks from the workers.
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text[-3000:]
    assert "interrupted" in text


# --- issue 22: manifests and parts that were edited, --force on user files ---------------------


def _edit_manifest(out: Path, **fields) -> None:
    manifest = json.loads((out / "_study.json").read_text())
    manifest.update(fields)
    (out / "_study.json").write_text(json.dumps(manifest))


@pytest.mark.parametrize(
    ("fields", "named"),
    [
        ({"definition": "x"}, "definition"),
        ({"total_runs": 10**12, "complete": True}, "total_runs"),  # before: MemoryError
        ({"total_runs": 3}, "total_runs"),  # not a whole number of samples
        ({"total_runs": "4"}, "total_runs"),
        ({"study_id": "0" * 16}, "study_id"),
        ({"complete": "yes"}, "complete"),
        ({"definition": {"seed": "2"}}, "definition"),
    ],
)
def test_i22_item7_a_corrupt_manifest_is_refused_naming_the_field(tmp_path, fields, named):
    out = tmp_path / "m.parquet"
    run_study(_study(runs=2), out, workers=1)
    _edit_manifest(out, **fields)
    for attempt in (
        lambda: read_results(out),
        lambda: run_study(_study(runs=2), out, workers=1, resume=True),
    ):
        with pytest.raises(StudyMismatchError, match=rf"_study\.json: {named}"):
            attempt()


def test_i22_item7_resume_and_report_on_a_corrupt_manifest_exit_2(scenario_file, tmp_path, capsys):
    out = tmp_path / "m.parquet"
    args = ["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out)]
    assert main(args) == 0
    _edit_manifest(out, definition="x")  # before: AttributeError: 'str' object has no attribute
    capsys.readouterr()
    assert main([*args, "--resume"]) == 2
    assert main(["report", str(out), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("_study.json: definition") == 2 and "Traceback" not in err


@pytest.mark.parametrize("name", ["part-mine.parquet", ".notes.tmp", "part-x.parquet.corrupt"])
def test_i22_item15_force_keeps_user_files_named_like_the_study_s(tmp_path, name):
    out = tmp_path / "f.parquet"
    run_study(_study(runs=2), out, workers=1)
    (out / name).write_text("mine")
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(StudyMismatchError, match=re.escape(name)):
        run_study(_study(runs=2, seed=1), out, workers=1, force=True)
    assert (out / name).read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == before


def test_i22_item15_force_keeps_a_directory_or_a_foreign_part_named_like_a_part(tmp_path):
    out, other = tmp_path / "f.parquet", tmp_path / "o.parquet"
    run_study(_study(runs=2), out, workers=1)
    before = sorted(p.name for p in out.iterdir())
    folder = out / "part-000000000100-000000000101.parquet"
    folder.mkdir()
    (folder / "data.bin").write_text("mine")
    # Before: the manifest and the parts deleted, then IsADirectoryError.
    with pytest.raises(StudyMismatchError, match=folder.name):
        run_study(_study(runs=2, seed=1), out, workers=1, force=True)
    assert (folder / "data.bin").exists()
    assert sorted(p.name for p in out.iterdir()) == sorted([*before, folder.name])
    shutil.rmtree(folder)
    run_study(_study(runs=4, seed=1), other, workers=1, chunk_size=2)
    foreign = _parts(other)[-1]  # a real part, of another study, with a name of this one's
    shutil.copy(foreign, out / "part-000000000100-000000000101.parquet")
    with pytest.raises(StudyMismatchError, match="not the study's"):
        run_study(_study(runs=2, seed=1), out, workers=1, force=True)
    parts_before = [name for name in before if name.startswith("part-")]
    assert len(list(out.glob("part-*.parquet"))) == len(parts_before) + 1


def _rewrite_part(part: Path, drop=(), meta_updates=None, rms=None) -> None:
    import pyarrow.parquet as pq

    table = pq.read_table(part)
    meta = {k: v for k, v in (table.schema.metadata or {}).items() if k not in drop}
    meta.update(meta_updates or {})
    if rms is not None:
        values = table.column("rms_y").to_pylist()
        values[0] = rms
        table = table.set_column(table.column_names.index("rms_y"), "rms_y", [values])
    pq.write_table(table.replace_schema_metadata(meta), part)


def test_i22_item19_a_part_whose_checksum_was_removed_is_refused(tmp_path, scenario_file, capsys):
    out = tmp_path / "x.parquet"
    run_study(_study(runs=2), out, workers=1)
    part = _parts(out)[0]
    _rewrite_part(part, drop=[b"auvsmc.checksum"], rms=123.0)
    with pytest.raises(StudyMismatchError, match=rf"{re.escape(part.name)}: .*without a checksum"):
        read_results(out)
    with pytest.raises(StudyMismatchError, match="without a checksum"):
        run_study(_study(runs=2), out, workers=1, resume=True)
    capsys.readouterr()
    assert main(["report", str(out), "--out", str(tmp_path / "r")]) == 2
    assert part.name in capsys.readouterr().err and not (tmp_path / "r").exists()


def test_i22_item21f_a_part_with_a_garbage_run_record_is_named(tmp_path, expected, capsys):
    out = tmp_path / "g.parquet"
    run_study(_study(), out, workers=1, chunk_size=4)
    part = _parts(out)[1]
    _rewrite_part(part, meta_updates={b"auvsmc.runs": b"\xff garbage"})
    assert main(["report", str(out), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert part.name in err and "run record" in err and "Expecting value" not in err
    notices = []
    outcome = run_study(_study(), out, workers=1, chunk_size=4, resume=True, notice=notices.append)
    assert outcome.computed == 4 and part.name in notices[0]
    pd.testing.assert_frame_equal(read_results(out), expected)


# --- issue 22, item 10: bounded memory, and studies too large refused with the estimate --------


class _StopError(Exception):
    pass


def test_i22_item10_a_study_of_1e8_samples_streams_with_bounded_memory(tmp_path):
    import tracemalloc

    from auvsmc.studies.runner import missing_chunks

    assert next(missing_chunks(10**12, {0, 2}, 3)) == [1, 3, 4]  # lazy: no list of 10**12

    def stop(done, total):
        if done:  # the first chunk is stored
            raise _StopError

    run_study(_study(runs=1), tmp_path / "warm.parquet", workers=1)  # numba compiled, untraced
    study = _study(runs=10**8)  # 2e8 runs: before, a list of 2e8 run ids (about 8 GB)
    tracemalloc.start()
    try:
        with pytest.raises(_StopError):
            run_study(study, tmp_path / "big.parquet", workers=1, chunk_size=2, progress=stop,
                      max_memory=2**62, max_disk=2**62)  # fmt: skip
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 * 2**20
    assert len(read_results(tmp_path / "big.parquet")) == 2


def test_i22_item10_1e8_runs_are_refused_with_the_estimate_before_anything(
    scenario_file, tmp_path, capsys
):
    import tracemalloc

    out = tmp_path / "huge.parquet"
    args = ["montecarlo", str(scenario_file), "--runs", "100000000", "--out", str(out)]
    tracemalloc.start()
    try:
        code = main([*args, "--max-memory", "1G"])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and not out.exists() and peak < 64 * 2**20
    assert "200,000,000 rows x" in err and "bytes per row" in err and "--max-memory" in err


@pytest.mark.parametrize(
    ("limits", "refused", "named"),
    [
        (["--max-memory", "1k"], True, "rows x"),
        (["--max-disk", "1k"], True, "rows x"),
        (
            ["--max-disk", "50k", "--trajectories", "0-1"],
            True,
            "4 trajectories x 1,001 samples x 20 signals",
        ),
        (["--max-memory", "1G", "--max-disk", "1G", "--trajectories", "0-1"], False, ""),
        (["--max-memory", "lots"], True, "--max-memory: a size"),
    ],
)
def test_i22_item10_max_memory_and_max_disk_both_ways(
    scenario_file, tmp_path, capsys, limits, refused, named
):
    out, store = tmp_path / "s.parquet", tmp_path / "t.zarr"
    args = ["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out), "--workers", "1"]
    code = main([*args, "--trajectory-store", str(store), *limits])
    err = " ".join(capsys.readouterr().err.split())
    if refused:
        assert code == 2 and named in err and not out.exists() and not store.exists()
    else:
        assert code == 0 and len(read_results(out)) == 4


# --- issue 22, item 12: a trajectory store has one writer and one study ------------------------


def test_i22_item12_a_store_being_written_is_refused(scenario_file, tmp_path, capsys):
    store = tmp_path / "t.zarr"
    out = tmp_path / "b.parquet"
    args = ["montecarlo", str(scenario_file), "--runs", "2", "--out", str(out), "--seed", "1"]
    with exclusive_writer(store):  # study A is writing the store
        code = main([*args, "--trajectories", "0", "--trajectory-store", str(store)])
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and "is being written by" in err and str(store) in err
    assert sorted(p.name for p in store.iterdir()) == []  # study A's lock went with it
    assert not list(out.glob("part-*"))
    # The refused start left nothing in the way: the same command now runs.
    assert main([*args, "--trajectories", "0", "--trajectory-store", str(store)]) == 0


def test_i22_item12_a_store_of_another_study_is_refused(scenario_file, tmp_path, capsys):
    pytest.importorskip("zarr")
    from auvsmc.studies.trajectories import read_trajectories

    store = tmp_path / "t.zarr"
    a, b = tmp_path / "a.parquet", tmp_path / "b.parquet"
    keep = ["--trajectories", "0", "--trajectory-store", str(store)]
    base = ["montecarlo", str(scenario_file), "--workers", "1"]
    assert main([*base, "--runs", "2", "--out", str(a), "--seed", "0", *keep]) == 0
    runs_a = sorted(read_trajectories(store)["run"].values.tolist())
    assert main([*base, "--runs", "1", "--out", str(b), "--seed", "1"]) == 0
    capsys.readouterr()
    code = main([*base, "--runs", "2", "--out", str(b), "--seed", "1", "--resume", *keep])
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and "another study" in err and str(store) in err
    assert sorted(read_trajectories(store)["run"].values.tolist()) == runs_a
    assert len(read_results(b)) == 2  # B was not continued either


def test_i22_item21a_after_a_failure_the_stored_runs_are_counted_on_disk(
    scenario_file, tmp_path, capsys
):
    out = tmp_path / "l.parquet"
    args = ["montecarlo", str(scenario_file), "--out", str(out), "--workers", "1"]
    assert main([*args, "--runs", "2"]) == 0
    (out / "_writer.lock").mkdir()  # the lock cannot be taken: the command fails at start
    capsys.readouterr()
    assert main([*args, "--runs", "2", "--resume"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "all 4 runs are stored" in err and "0 of 4" not in err and "--resume" not in err
    _edit_manifest(out, total_runs=8, complete=False)  # as if interrupted: 4 of 8 runs stored
    capsys.readouterr()
    assert main([*args, "--runs", "4", "--resume"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "4 of 8 runs are stored" in err and "--resume to finish" in err
