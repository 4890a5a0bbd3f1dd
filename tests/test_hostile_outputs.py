"""Hostile round 3 (issue 22), output directories and the tuning storage: a tune whose every
trial fails, a failing or corrupt storage, the SQLite URL of ``--out``, the marker of the
command that owns a directory, a failed start that leaves nothing behind, ``tune-compare``'s
output, ``study.db``'s mode and an empty ``--out``."""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path

import pandas as pd
import pytest

optuna = pytest.importorskip("optuna")

import sqlalchemy  # noqa: E402

from auvsmc.cli import main  # noqa: E402
from auvsmc.io import OUTPUT_MARKER, STUDY_MANIFEST, exclusive_writer  # noqa: E402
from auvsmc.studies.storage import MANIFEST  # noqa: E402

# Half-second runs, one drawn field, BLC with one tuned gain: a tune of 2 trials x 2 samples.
TUNE = """\
seed = 0
duration = 0.5
[metrics]
steady_start = 0.2
chattering_start = 0.1
[uncertainty]
"variation.phase" = { dist = "uniform", low = 0.0, high = 6.283185307179586 }
[controllers.blc]
[tune]
controller = "blc"
trials = 2
samples = 2
holdout = 0
objectives = ["rms_y", "hf_amplitude_b"]
[tune.space]
"controllers.blc.k" = { low = 1.0, high = 30.0 }
"""
# Heading at +-pi/2 from the start: BLC's B_n is singular at once, every run fails.
SINGULAR = TUNE.replace("[metrics]", "[initial_state]\npsi = 1.5707\n[metrics]")
STUDY = """\
seed = 3
duration = 0.5
[metrics]
steady_start = 0.2
chattering_start = 0.1
[controllers.blc]
[uncertainty]
"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }
"""


def _file(tmp_path: Path, text: str = TUNE, name: str = "tune.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _tune(file: Path, out: Path | str, *args: str) -> int:
    return main(["tune", str(file), "--out", str(out), *args])


def _one_line_error(err: str) -> str:
    lines = [line for line in err.splitlines() if line.startswith("auvsmc: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _listing(path: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir()) if p.is_file()}


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("study")
    file = _file(root, STUDY, "study.toml")
    assert main(["montecarlo", str(file), "--out", str(root / "r"), "--runs", "2"]) == 0
    return root / "r"


# --- item 8: every trial fails -------------------------------------------------------------


def test_item8_a_tune_whose_every_trial_fails_writes_the_tables_and_says_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert _tune(_file(tmp_path, SINGULAR), out) == 1  # like a failed `run`: outputs, code 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "all 2 trials failed: singular (2 of 2 trials" in err
    for name in ("trials.csv", "pareto.csv", "report.md", "scores.json"):
        assert (out / name).is_file(), name
    assert not list(out.glob("*.png"))  # nothing to draw
    assert "All 2 trials failed: singular" in (out / "report.md").read_text()
    assert set(pd.read_csv(out / "trials.csv")["state"]) == {"FAIL"}


# --- item 9: a failing or corrupt storage --------------------------------------------------


def _disk_full_after(monkeypatch: pytest.MonkeyPatch, calls: int) -> None:
    """Make the storage's trial writes fail as SQLite does on a full disk after ``calls``."""
    original = optuna.storages.RDBStorage.create_new_trial
    count = [0]

    def create_new_trial(self, study_id, template_trial=None):  # type: ignore[no-untyped-def]
        count[0] += 1
        if count[0] > calls:
            full = sqlite3.OperationalError("database or disk is full")
            cause = sqlalchemy.exc.OperationalError("INSERT INTO trials", {}, full)
            # As optuna's _create_scoped_session wraps a failed commit.
            raise optuna.exceptions.StorageInternalError("An exception is raised") from cause
        return original(self, study_id, template_trial=template_trial)

    monkeypatch.setattr(optuna.storages.RDBStorage, "create_new_trial", create_new_trial)


def test_item9_a_full_disk_mid_run_is_a_clear_error_and_resume_finishes_after(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    file, out = _file(tmp_path), tmp_path / "out"
    _disk_full_after(monkeypatch, 2)  # trials 0 and 1 are stored, trial 2 is not
    assert _tune(file, out, "--trials", "3") == 2
    line = _one_line_error(capsys.readouterr().err)
    assert str(out / "study.db") in line and "database or disk is full" in line
    assert "--resume" in line
    monkeypatch.undo()  # space again
    assert _tune(file, out, "--trials", "3", "--resume") == 0
    assert list(pd.read_csv(out / "trials.csv")["number"]) == [0, 1, 2]


def _corrupt_table(db: Path, table: str) -> None:
    """Overwrite the page type of ``table``'s root page: SQLite finds the file malformed."""
    with sqlite3.connect(db) as connection:
        connection.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        (page,) = connection.execute(
            "SELECT rootpage FROM sqlite_master WHERE name = ?", (table,)
        ).fetchone()
        (size,) = connection.execute("PRAGMA page_size").fetchone()
    connection.close()
    data = bytearray(db.read_bytes())
    data[(page - 1) * size] = 0xFF  # not a b-tree page type
    db.write_bytes(bytes(data))


def test_item9_resume_on_a_bit_flipped_study_db_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file, out = _file(tmp_path), tmp_path / "out"
    assert _tune(file, out) == 0
    _corrupt_table(out / "study.db", "trials")
    capsys.readouterr()
    assert _tune(file, out, "--trials", "3", "--resume") == 2
    line = _one_line_error(capsys.readouterr().err)
    assert str(out / "study.db") in line and "malformed" in line
    assert (out / "study.db").is_file()  # what is stored is left as it is


# --- item 11: the SQLite URL of --out ------------------------------------------------------


def test_item11_the_storage_url_of_out_is_escaped(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    file = _file(tmp_path)
    name = "x?mode=ro&a%41b#c"
    assert _tune(file, name) == 0
    assert (tmp_path / name / "study.db").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["tune.toml", name])


# --- item 13: whose directory it is ---------------------------------------------------------


def test_item13_report_and_compare_refuse_a_study_directory_even_while_it_is_locked(
    study_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = _listing(study_dir)
    with exclusive_writer(study_dir):
        assert main(["report", str(study_dir), "--out", str(study_dir), "--format", "png"]) == 2
    assert "holds a study's results" in _one_line_error(capsys.readouterr().err)
    file = _file(tmp_path, STUDY, "s.toml")
    assert main(["compare", str(file), "--out", str(study_dir), "--format", "png"]) == 2
    assert "holds a study's results" in _one_line_error(capsys.readouterr().err)
    assert _listing(study_dir) == before
    assert MANIFEST == STUDY_MANIFEST


def test_item13_tune_and_reproduce_force_only_replace_their_own_directory(
    study_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _file(tmp_path)
    report = tmp_path / "report"
    assert main(["report", str(study_dir), "--out", str(report), "--format", "png"]) == 0
    assert json.loads((report / OUTPUT_MARKER).read_text())["command"] == "report"
    user = tmp_path / "user"
    user.mkdir()
    for name in ("report.md", "trials.csv", "summary.md", "metrics.csv", "claims.md"):
        (user / name).write_text("the user's own\n")
    targets = (study_dir, report, user)
    before = {d: _listing(d) for d in targets}
    capsys.readouterr()
    for target in targets:
        assert _tune(file, target, "--force") == 2
        assert _one_line_error(capsys.readouterr().err)
        assert main(["reproduce", "--out", str(target), "--force", "--format", "png"]) == 2
        assert _one_line_error(capsys.readouterr().err)
        assert main(["compare", str(_file(tmp_path, STUDY, "s.toml")), "--out", str(target)]) == 2
        assert _one_line_error(capsys.readouterr().err)
    assert {d: _listing(d) for d in targets} == before
    # A tuning directory is the tune's: --force replaces it; a report refuses it.
    tuned = tmp_path / "tuned"
    assert _tune(file, tuned) == 0 and _tune(file, tuned, "--force") == 0
    assert main(["report", str(study_dir), "--out", str(tuned)]) == 2
    assert "holds the outputs of `auvsmc tune`" in _one_line_error(capsys.readouterr().err)


# --- item 14: a failed start leaves nothing behind ------------------------------------------


def test_item14_a_failed_resume_leaves_the_directory_as_it_was(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _file(tmp_path)
    empty, missing = tmp_path / "empty", tmp_path / "missing"
    empty.mkdir()
    assert _tune(file, empty, "--resume") == 2
    assert _tune(file, missing, "--resume") == 2
    assert "holds no tuning study" in capsys.readouterr().err
    assert list(empty.iterdir()) == [] and not missing.exists()
    assert _tune(file, empty) == 0  # a plain start is not refused afterwards


def test_item14_a_tune_that_fails_at_start_on_a_full_disk_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    file, out, empty = _file(tmp_path), tmp_path / "out", tmp_path / "empty"
    empty.mkdir()
    _disk_full_after(monkeypatch, 0)
    assert _tune(file, out) == 2
    assert "database or disk is full" in _one_line_error(capsys.readouterr().err)
    assert _tune(file, empty) == 2
    assert not out.exists() and list(empty.iterdir()) == []
    monkeypatch.undo()
    assert _tune(file, out) == 0


def test_item14_a_disk_full_when_the_lock_is_recorded_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import errno

    import auvsmc.io

    def full(path: object, data: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(auvsmc.io, "write_atomic", full)  # the lock's holder record fails
    assert _tune(_file(tmp_path), tmp_path / "out") == 2
    assert "No space left on device" in _one_line_error(capsys.readouterr().err)
    assert not (tmp_path / "out").exists()


# --- item 20: tune-compare's --out ----------------------------------------------------------


def _front_dir(path: Path, label: str) -> Path:
    path.mkdir()
    record = {
        "controller": label,
        "objectives": ["tracking", "chattering"],
        "best_trial": 0,
        "scores": {"file@holdout": {"values": [1.0, 1.0], "failure_rate": 0.0}},
    }
    (path / "scores.json").write_text(json.dumps(record))
    pd.DataFrame(
        {
            "holdout_objective_0": [0.1, 0.4],
            "holdout_objective_1": [2.0, 1.0],
            "holdout_failure_rate": [0.0, 0.0],
        }
    ).to_csv(path / "pareto.csv", index=False)
    return path


def test_item20_tune_compare_keeps_an_existing_out_and_writes_the_format_asked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, b = _front_dir(tmp_path / "a", "a"), _front_dir(tmp_path / "b", "b")
    png = tmp_path / "fronts.png"
    png.write_bytes(b"mine")
    assert main(["tune-compare", str(a), str(b), "--out", str(png)]) == 2
    assert "exists" in _one_line_error(capsys.readouterr().err)
    assert png.read_bytes() == b"mine" and not png.with_suffix(".md").exists()
    assert main(["tune-compare", str(a), str(b), "--out", str(png), "--force"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    pdf = tmp_path / "x.pdf"
    assert main(["tune-compare", str(a), str(b), "--out", str(pdf)]) == 0
    assert pdf.read_bytes()[:4] == b"%PDF" and not (tmp_path / "x.png").exists()
    assert main(["tune-compare", str(a), str(b), "--out", str(tmp_path / "x.txt2")]) == 2
    assert "not a figure file" in _one_line_error(capsys.readouterr().err)


# --- item 21: study.db's mode, an empty --out -----------------------------------------------


def test_item21b_study_db_follows_the_umask(tmp_path: Path) -> None:
    previous = os.umask(0o002)
    try:
        assert _tune(_file(tmp_path), tmp_path / "out") == 0
    finally:
        os.umask(previous)
    assert (tmp_path / "out" / "study.db").stat().st_mode & 0o777 == 0o664
    assert (tmp_path / "out" / "trials.csv").stat().st_mode & 0o777 == 0o664


def test_item21d_an_empty_out_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--out", "", "--format", "png"]) == 2
    assert "--out" in _one_line_error(capsys.readouterr().err)
    assert _tune(_file(tmp_path), "") == 2
    assert "--out" in _one_line_error(capsys.readouterr().err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tune.toml"]


def test_item13_a_reproduction_of_an_older_auvsmc_is_replaced_only_if_every_file_is_its_own(
    tmp_path: Path,
) -> None:
    # auvsmc 0.2.0 wrote no marker: its provenance.json names the command and lists the files.
    from auvsmc.io import check_output_dir, output_owner

    out = tmp_path / "results"
    out.mkdir()
    (out / "claims.md").write_text("# Claims (0.2.0)\n")
    (out / "provenance.json").write_text(
        json.dumps({"command": ".venv/bin/auvsmc reproduce --out results", "files": ["claims.md"]})
    )
    assert output_owner(out) == "reproduce"
    check_output_dir(out, "reproduce", ["claims.md"], force=True)  # make reproduce goes on
    with pytest.raises(FileExistsError, match="auvsmc reproduce"):
        check_output_dir(out, "report", ["claims.md"], force=True)
    (out / "notes.txt").write_text("the user's")
    assert output_owner(out) is None
    with pytest.raises(FileExistsError, match=r"no _auvsmc_output\.json"):
        check_output_dir(out, "reproduce", ["claims.md"], force=True)
