"""The reproduction: metrics table, claims report with numbers, verdicts decided by numbers."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pandas as pd
import pytest

from auvsmc.paper.claims import (
    CHATTER_AMPLITUDE,
    FAILS,
    HOLDS,
    NOT_MEASURED,
    PARTLY,
    evaluate_claims,
)
from auvsmc.paper.reproduce import PAPER_CONTROLLERS, reproduce


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("results")
    return out, reproduce(out, seed=0, figures=True)


def test_files_written(reproduction) -> None:  # type: ignore[no-untyped-def]
    out, _ = reproduction
    for n in range(2, 11):
        for ext in ("png", "svg"):
            path = out / f"fig{n:02d}.{ext}"
            assert path.is_file() and path.stat().st_size > 10_000, path
    assert (out / "metrics.csv").is_file()
    assert (out / "claims.md").is_file()
    assert not list(out.glob(".*.tmp"))  # atomic writes leave no temporary file


def test_metrics_one_row_per_controller_and_noise(reproduction) -> None:  # type: ignore[no-untyped-def]
    out, _ = reproduction
    df = pd.read_csv(out / "metrics.csv")
    assert len(df) == 8
    assert set(zip(df["controller"], df["noise"], strict=True)) == {
        (c, n) for c in PAPER_CONTROLLERS for n in (True, False)
    }
    assert (df["status"] == "ok").all()
    # Noise sensitivity is 1 by definition for the noise-free rows.
    assert (df.loc[~df["noise"], "noise_sensitivity_b"] == 1.0).all()
    assert df["k_hat_1_max"].notna().sum() == 2  # adaptive gains only for asmc


def test_claims_report_carries_numbers(reproduction) -> None:  # type: ignore[no-untyped-def]
    out, _ = reproduction
    text = (out / "claims.md").read_text()
    for i in range(1, 8):
        pattern = rf"## C{i} \(Fig\. [^)]*\): (holds|partly|does not hold)\n(.*?)(?=\n## |\Z)"
        section = re.search(pattern, text, re.S)
        assert section, f"C{i} missing"
        assert re.search(r"\d\.\d", section.group(2)), f"C{i} has no numbers"
    claims = json.loads((out / "claims.json").read_text())
    assert [c["id"] for c in claims] == [f"C{i}" for i in range(1, 8)]
    assert all(c["verdict"] in (HOLDS, PARTLY, FAILS) for c in claims)


def test_claim_numbers_match_metrics(reproduction) -> None:  # type: ignore[no-untyped-def]
    _, rep = reproduction
    m = rep.metrics.set_index(["controller", "noise"])
    c6 = next(c for c in rep.claims if c.id == "C6")
    kmax = m.loc[("asmc", True), "k_hat_1_max"]
    assert f"max Khat_1 = {kmax:.4g}" in c6.evidence[0]
    # Khat is the integral of a non-negative rate from 0: its maximum is its final value.
    assert kmax == pytest.approx(m.loc[("asmc", True), "k_hat_1_final"])


def _rows(**over: float) -> tuple[dict, dict]:
    base = {
        "status": "ok",
        "convergence_time_y": 0.5,
        "convergence_time_psi": 0.5,
        "hf_amplitude_s": 0.01,
        "hf_amplitude_b": 0.01,
        "k_hat_1_max": math.nan,
        "k_hat_2_max": math.nan,
        "noise_sensitivity_b": 2.0,
        "chattering_b": 1.0,
    }
    noisy = {n: dict(base) for n in PAPER_CONTROLLERS}
    clean = {n: dict(base) for n in PAPER_CONTROLLERS}
    for key, value in over.items():
        name, field = key.split("__")
        noisy[name.replace("_", "-") if name.startswith("bart") else name][field] = value
    return noisy, clean


def test_verdicts_follow_the_numbers() -> None:
    # C1: the proposed controller faster on both channels -> holds; on one -> partly.
    noisy, clean = _rows(asmc__convergence_time_y=0.1, asmc__convergence_time_psi=0.1)
    assert evaluate_claims(noisy, clean)[0].verdict == HOLDS
    noisy, clean = _rows(asmc__convergence_time_y=0.1, asmc__convergence_time_psi=math.inf)
    assert evaluate_claims(noisy, clean)[0].verdict == PARTLY
    # C4: case 1 below the chattering threshold with and without noise -> does not hold.
    noisy, clean = _rows()
    assert evaluate_claims(noisy, clean)[3].verdict == FAILS
    amp = 10 * CHATTER_AMPLITUDE
    noisy, clean = _rows(bartoszewicz_1__hf_amplitude_s=amp, bartoszewicz_1__hf_amplitude_b=amp)
    clean["bartoszewicz-1"].update(hf_amplitude_s=amp, hf_amplitude_b=amp)
    assert evaluate_claims(noisy, clean)[3].verdict == HOLDS
    # C6: gains below every fixed gain -> holds; above 6 but below 8 -> partly.
    noisy, clean = _rows(asmc__k_hat_1_max=3.0, asmc__k_hat_2_max=4.0)
    assert evaluate_claims(noisy, clean)[5].verdict == HOLDS
    noisy, clean = _rows(asmc__k_hat_1_max=7.0, asmc__k_hat_2_max=4.0)
    assert evaluate_claims(noisy, clean)[5].verdict == PARTLY
    # A deciding run that stopped early: not measured, and said so.
    noisy, clean = _rows(asmc__k_hat_1_max=3.0, asmc__k_hat_2_max=4.0)
    clean["asmc"]["status"] = "singular"
    c6 = evaluate_claims(noisy, clean)[5]
    assert c6.verdict == NOT_MEASURED and "asmc (without noise: singular)" in c6.evidence[0]
    assert evaluate_claims(noisy, clean)[3].verdict == FAILS  # C4 does not use asmc


def test_reproduce_cli_within_budget(tmp_path: Path) -> None:
    from auvsmc.cli.app import main

    assert main(["reproduce", "--out", str(tmp_path), "--seed", "3"]) == 0
    assert (tmp_path / "fig10.png").is_file()
    text = (tmp_path / "claims.md").read_text()
    assert "seed 3" in text
