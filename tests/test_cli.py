"""The command line: files, columns and exit codes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from auvsmc.cli.app import main

#: The rudders as actuators (SPEC §9), after the other signals.
ACTUATOR_COLUMNS = ["delta_s_act", "delta_b_act", "saturated_s", "saturated_b"]
SPEC_COLUMNS = [
    "t",
    "v",
    "r",
    "psi",
    "x_n",
    "y",
    "y_m",
    "psi_m",
    "y_d",
    "psi_d",
    "e_y",
    "e_psi",
    "s_1",
    "s_2",
    "delta_s",
    "delta_b",
]


def test_simulate_csv_has_spec_columns(tmp_path: Path) -> None:
    out = tmp_path / "asmc.csv"
    code = main(["simulate", "--controller", "asmc", "--out", str(out), "--duration", "2"])
    assert code == 0
    df = pd.read_csv(out)
    assert list(df.columns) == [
        *SPEC_COLUMNS,
        "k_hat_1",
        "k_hat_2",
        "d_v",
        "d_r",
        *ACTUATOR_COLUMNS,
    ]
    assert len(df) == 2001
    assert df["t"].iloc[-1] == pytest.approx(2.0)


def test_simulate_parquet_switches(tmp_path: Path) -> None:
    out = tmp_path / "blc.parquet"
    code = main(
        [
            "simulate",
            "--controller",
            "blc",
            "--out",
            str(out),
            "--no-noise",
            "--no-disturbance",
            "--no-variation",
            "--duration",
            "1",
            "--dt",
            "0.002",
            "--coefficients",
            "table1",
        ]
    )
    assert code == 0
    df = pd.read_parquet(out)
    assert list(df.columns) == [*SPEC_COLUMNS, "d_v", "d_r", *ACTUATOR_COLUMNS]
    assert len(df) == 501
    assert (df["y_m"] == df["y"]).all()  # no noise
    assert (df["d_v"] == 0).all()  # no disturbance


def test_simulate_seed_changes_noise(tmp_path: Path) -> None:
    frames = []
    for seed in ("1", "1", "2"):
        out = tmp_path / f"run{len(frames)}.csv"
        assert (
            main(
                [
                    "simulate",
                    "--controller",
                    "blc",
                    "--out",
                    str(out),
                    "--seed",
                    seed,
                    "--duration",
                    "0.5",
                ]
            )
            == 0
        )
        frames.append(pd.read_csv(out))
    assert frames[0].equals(frames[1])
    assert not frames[0]["y_m"].equals(frames[2]["y_m"])


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--controller", "nope", "--out", "x.csv"], "--controller"),
        (["--controller", "blc", "--out", "x.txt"], "--out"),
        (["--controller", "blc", "--out", "x.csv", "--dt", "-1"], "--dt"),
        (
            ["--controller", "blc", "--out", "x.csv", "--dt", "0.3", "--duration", "1"],
            "integer multiple",
        ),
        (["--controller", "blc", "--out", "x.csv", "--seed", "-3"], "--seed"),
        (["--out", "x.csv"], "--controller"),
        (["--controller", "blc", "--out", "x.csv", "--coefficients", "fancy"], "--coefficients"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(
    args: list[str],
    fragment: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(["simulate", *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert fragment in err
    assert "Traceback" not in err
    assert not any(tmp_path.iterdir())  # nothing written


def test_failed_run_writes_samples_and_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Ts = 0.2 is far too coarse for BLC (k Ts / Phi = 16): the sampled loop goes unstable and
    # the heading swings through +-pi/2, where B_n is singular.
    out = tmp_path / "failed.csv"
    code = main(["simulate", "--controller", "blc", "--out", str(out), "--dt", "0.2"])
    err = capsys.readouterr().err
    assert code == 1
    assert "singular at t =" in err or "diverged at t =" in err
    df = pd.read_csv(out)
    assert 1 < len(df) < 101  # the samples before the failure, not the full 20 s
    assert df["t"].iloc[-1] < 20.0
    assert df[["v", "r", "psi", "y"]].abs().to_numpy().max() <= 1e6


def test_console_script_help() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "auvsmc.cli.app", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0
    assert "reproduce" in proc.stdout and "simulate" in proc.stdout
