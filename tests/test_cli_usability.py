"""The command line as a new user meets it: help text, version, warnings, stdout vs stderr."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from auvsmc import __version__
from auvsmc.cli.app import app, main


def _commands() -> dict[str, object]:
    return {cmd.name or cmd.callback.__name__: cmd for cmd in app.registered_commands}  # type: ignore[union-attr]


def _bracketed_words(command: typer.models.CommandInfo) -> set[str]:
    """Every word with square brackets in a command's docstring and option help."""
    import inspect

    texts = [inspect.getdoc(command.callback) or ""]
    for param in inspect.signature(command.callback).parameters.values():  # type: ignore[arg-type]
        for meta in getattr(param.annotation, "__metadata__", ()):
            texts.append(getattr(meta, "help", None) or "")
    return {w for text in texts for w in re.findall(r"\S*\[[^\]\s]+\]\S*", text)}


def test_help_keeps_every_word_in_square_brackets(capsys: pytest.CaptureFixture[str]) -> None:
    from typing import get_type_hints

    assert _commands(), "no command registered"
    seen: set[str] = set()
    for name, command in _commands().items():
        command.callback.__annotations__ = get_type_hints(command.callback, include_extras=True)  # type: ignore[union-attr]
        words = _bracketed_words(command)  # type: ignore[arg-type]
        assert main([name, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        for word in words:
            assert word.strip("().,;'") in text, (name, word)
        seen |= words
    # The words the issue found lost, each in the command that has them.
    assert main(["montecarlo", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for word in ("[uncertainty]", "[study]", "auvsmc[dask]"):
        assert word in text
    assert any("[uncertainty]" in w for w in seen)


def test_version_prints_the_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"auvsmc {__version__}"


def test_short_duration_warns_about_empty_metric_windows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "short.toml"
    file.write_text("duration = 10\n[controllers.blc]\n")
    assert main(["validate", str(file)]) == 0
    err = capsys.readouterr().err
    # SPEC §6 windows [15, T] and [12, T] are empty for T = 10; the fix is named.
    assert "[metrics] steady_start = 15 is not before the end T = 10" in err
    assert "set [metrics] steady_start = 7.5" in err
    assert "set [metrics] chattering_start = 6" in err
    fixed = tmp_path / "fixed.toml"
    fixed.write_text("duration = 10\n[metrics]\nsteady_start = 7.5\nchattering_start = 6\n")
    assert main(["validate", str(fixed)]) == 0
    assert "[metrics]" not in capsys.readouterr().err


def test_run_warns_and_does_not_claim_metrics_in_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "short.toml"
    file.write_text("duration = 0.5\n[controllers.blc]\n")
    assert main(["run", str(file), "--out", str(tmp_path / "r.csv")]) == 0
    captured = capsys.readouterr()
    assert "steady_start = 15 is not before" in captured.err
    assert "blc" in captured.out  # the table is a result: stdout
    assert "all metrics in the output files" not in captured.out + captured.err
    assert "the output file holds the signals" in " ".join(captured.out.split())


def test_a_study_warns_about_empty_metric_windows_before_it_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "short.toml"
    file.write_text("duration = 0.5\n[controllers.blc]\n")
    out = tmp_path / "mc.parquet"
    assert main(["montecarlo", str(file), "--runs", "2", "--workers", "1", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.index("steady_start = 15 is not before the end T = 0.5") < err.index("2 runs")
    assert err.count("steady_start = 15 is not before") == 1


def test_tune_warns_about_empty_metric_windows_before_any_trial(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("optuna")
    file = tmp_path / "tune.toml"
    file.write_text(
        "duration = 0.5\n[controllers.blc]\n[tune]\ncontroller = 'blc'\ntrials = 2\n"
        "samples = 1\nholdout = 0\nobjectives = [{ rms_y = 1.0 }]\n[tune.space]\n"
        "'controllers.blc.phi' = { low = 0.05, high = 0.5 }\n"
    )
    # rms_y is NaN in every trial: the warning says why before the failure says that it did.
    assert main(["tune", str(file), "--out", str(tmp_path / "t")]) == 1
    err = capsys.readouterr().err
    assert err.index("steady_start = 15 is not before the end T = 0.5") < err.index("all 2 trials")


def test_compare_table_goes_to_stdout(tmp_path: Path) -> None:
    file = tmp_path / "s.toml"
    file.write_text(
        "duration = 0.4\n[metrics]\nsteady_start = 0.2\nchattering_start = 0.2\n"
        "[controllers.blc]\n[controllers.asmc]\n"
    )
    out = tmp_path / "out.txt"
    with out.open("w") as stdout:
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "auvsmc.cli.app",
                "compare",
                str(file),
                "--out",
                str(tmp_path / "cmp"),
                "--format",
                "png",
            ],
            stdout=stdout,
            stderr=subprocess.PIPE,
            text=True,
            check=False,
        )
    assert proc.returncode == 0, proc.stderr
    table = out.read_text()
    assert "blc" in table and "asmc" in table and "RMS e_y" in table
    assert "wrote" in proc.stderr and "wrote" not in table  # diagnostics on stderr


def test_controllers_table_in_a_pipe_is_not_cut(capsys: pytest.CaptureFixture[str]) -> None:
    # Issue 27: a piped table fits 100 columns; long cells fold inside their column, so every
    # parameter of asmc is there (on the lines of its row), none cut off with an ellipsis.
    assert main(["controllers"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= 100
    start = next(
        i for i, line in enumerate(lines) if line.startswith("│asmc ") or line.startswith("│ asmc ")
    )
    end = next(i for i in range(start + 1, len(lines)) if lines[i].split("│")[1].strip())
    row = "".join(line.split("│")[3].strip() for line in lines[start:end])
    assert "k_max=inf" in row and "sigma=0.0" in row and "…" not in row
