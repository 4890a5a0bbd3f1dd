"""A decision-grade study report (issue 27, item 1): failure rates with Wilson intervals and the
stop reasons, statistics under a stated failure policy, pairwise comparisons that count a
failure as a loss, rank probabilities by a paired bootstrap, failure drivers of the drawn
fields, "—" for a channel on the reference from t = 0, and piped tables of at most 100
columns (item 6). Each against an independent computation written out here."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from auvsmc.studies.drivers import failure_drivers, strongest_driver
from auvsmc.studies.pairwise import pairwise
from auvsmc.studies.report_text import STARTS_ON_REFERENCE, headline_section
from auvsmc.studies.statistics import (
    failures,
    rank_probabilities,
    rank_table,
    starts_on_reference,
    statistics,
    wilson_interval,
)

Z = 1.959963984540054  # the 97.5 % quantile of the standard normal


def _wilson(k: int, n: int) -> tuple[float, float]:
    """The Wilson score interval, written out: centre and half-width (Wilson 1927)."""
    p = k / n
    centre = (p + Z * Z / (2 * n)) / (1 + Z * Z / n)
    half = Z / (1 + Z * Z / n) * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n))
    return centre - half, centre + half


def _runs(rows: list[tuple[int, str, str, float]], metric: str = "m") -> pd.DataFrame:
    """A results table: (sample, controller, status, metric value) per run, one grid point."""
    return pd.DataFrame(
        [
            {"point": 0, "sample": s, "controller": c, "status": st, metric: v}
            for s, c, st, v in rows
        ]
    )


@pytest.mark.parametrize(("k", "n"), [(0, 20), (7, 20), (13, 20), (20, 20), (141, 200)])
def test_the_wilson_interval_is_the_closed_form(k: int, n: int) -> None:
    low, high = wilson_interval(k, n)
    want = _wilson(k, n)
    assert low == pytest.approx(want[0], abs=1e-12) and high == pytest.approx(want[1], abs=1e-12)
    # and scipy's, an implementation of its own
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert low == pytest.approx(ci.low, abs=1e-9) and high == pytest.approx(ci.high, abs=1e-9)


def test_failures_count_each_stop_reason_and_give_the_rate_with_its_interval() -> None:
    statuses = ["ok"] * 6 + ["singular"] * 3 + ["diverged"]
    frame = _runs([(s, "a", st, 1.0) for s, st in enumerate(statuses)])
    row = failures(frame).iloc[0]
    assert (row["runs"], row["ok"], row["singular"], row["diverged"]) == (10, 6, 3, 1)
    assert row["invalid"] == 0 and row["failed"] == 4 and row["failure_rate"] == 0.4
    low, high = _wilson(4, 10)
    assert row["ci_low"] == pytest.approx(low, abs=1e-12)
    assert row["ci_high"] == pytest.approx(high, abs=1e-12)


def test_statistics_state_the_policy_and_rank_a_failure_last() -> None:
    # a: 1, 2, 3 finished and two failures; under "last" the failures are +inf.
    rows = [(0, "a", "ok", 1.0), (1, "a", "ok", 2.0), (2, "a", "ok", 3.0)]
    rows += [(3, "a", "diverged", 0.5), (4, "a", "singular", math.nan)]
    frame = _runs(rows, "rms_y")
    last = statistics(frame, "last").set_index("metric").loc["rms_y"]
    assert last["policy"] == "last" and (last["runs"], last["finished"]) == (5, 3)
    assert (last["n"], last["n_inf"]) == (3, 2)
    # The order statistics of [1, 2, 3, inf, inf] (linear interpolation, written out).
    assert last["p50"] == 3.0 and last["min"] == 1.0 and last["max"] == math.inf
    assert last["p25"] == 2.0 and last["p75"] == math.inf
    assert last["mean"] == 2.0  # the finite values' mean, apart from the infinite ones
    kept = statistics(frame, "exclude").set_index("metric").loc["rms_y"]
    assert kept["policy"] == "exclude" and (kept["n"], kept["n_inf"]) == (3, 0)
    assert kept["p50"] == 2.0 and kept["max"] == 3.0
    text = "\n".join(
        headline_section(statistics(frame, "exclude"), ["rms_y"], ["n"], "exclude", {})
    )
    assert "3 of 5 finished" in text and "finished runs only" in text


def test_pairwise_counts_a_failure_as_a_loss_and_a_double_failure_as_a_tie() -> None:
    # Per sample (a, b): 0 both ok a better, 1 both ok b better, 2 a failed, 3 b failed,
    # 4 both failed, 5 a failed, 6 both ok equal.
    cases = [
        (("ok", 1.0), ("ok", 2.0)),
        (("ok", 3.0), ("ok", 2.0)),
        (("diverged", 0.1), ("ok", 2.0)),
        (("ok", 9.0), ("singular", 0.1)),
        (("singular", 0.1), ("diverged", 0.1)),
        (("invalid", math.nan), ("ok", 5.0)),
        (("ok", 4.0), ("ok", 4.0)),
    ]
    rows = [
        (s, c, st, v) for s, pair in enumerate(cases) for c, (st, v) in zip("ab", pair, strict=True)
    ]
    frame = _runs(rows)
    row = pairwise(frame, ["m"]).iloc[0]
    # By hand: a wins samples 0 and 3; b wins 1, 2 and 5; ties 4 (double failure) and 6.
    assert (row["wins_a"], row["ties"], row["n"]) == (2, 2, 5)
    assert (row["failed_a"], row["failed_b"], row["failed_both"], row["pairs"]) == (3, 2, 1, 7)
    assert row["share_a"] == pytest.approx(2 / 5)
    assert (row["ci_low"], row["ci_high"]) == pytest.approx(_wilson(2, 5), abs=1e-12)
    kept = pairwise(frame, ["m"], policy="exclude").iloc[0]
    # Excluding every pair with a failure: samples 0, 1 and 6 remain: 1 win, 1 loss, 1 tie.
    assert (kept["wins_a"], kept["ties"], kept["n"], kept["policy"]) == (1, 1, 2, "exclude")


def _bootstrap_by_hand(values: np.ndarray, replicates: int, seed: int) -> np.ndarray:
    """The rank bootstrap, written out replicate by replicate: rank the laws in each sample
    (average ranks for ties, +inf last), then the lowest mean rank over the drawn samples."""
    ranks = np.empty_like(values)
    for i, row in enumerate(values):
        for j, v in enumerate(row):
            ranks[i, j] = 1 + (row < v).sum() + ((row == v).sum() - 1) / 2
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, values.shape[0], size=(replicates, values.shape[0]))
    wins = np.zeros(values.shape[1])
    for b in range(replicates):
        means = [ranks[rows[b], j].mean() for j in range(values.shape[1])]
        best = [j for j, m in enumerate(means) if m == min(means)]
        for j in best:
            wins[j] += 1 / len(best)
    return wins / replicates


def test_rank_probabilities_are_the_paired_bootstrap_written_out() -> None:
    rng = np.random.default_rng(5)
    values = rng.lognormal(size=(15, 3)) + np.array([0.0, 0.2, 0.3])
    values[[2, 7], 1] = math.inf  # two failures of the second law (ranked last)
    values[7, 2] = math.inf  # and a double failure (the last places shared)
    got = rank_probabilities(values, replicates=300, seed=11)
    np.testing.assert_allclose(got, _bootstrap_by_hand(values, 300, 11), atol=1e-12)
    assert got.sum() == pytest.approx(1.0) and 0 < got[0] < 1


def test_a_law_that_fails_less_is_ranked_above_one_failing_in_most_samples() -> None:
    # a fails in 12 of 20 samples, b in 16: both medians are +inf, but by hand the ranks are
    # 1.5 each where both failed (12 samples) and a 1, b 2 elsewhere (8): a's mean rank is
    # 1.3, b's 1.7, and a is never worse in a sample, so a is best unless a replicate draws
    # only double failures ((12/20)^20 < 1e-4).
    rows = []
    for s in range(20):
        rows += [(s, "a", "singular" if s < 12 else "ok", 1.0)]
        rows += [(s, "b", "singular" if s < 16 else "ok", 2.0)]
    ranks = rank_table(_runs(rows), ["m"], seed=1, replicates=500).set_index("controller")
    assert ranks.loc["a", "p_best"] > 0.99 and ranks["p_best"].sum() == pytest.approx(1.0)


def test_a_law_better_on_every_sample_is_best_with_probability_one() -> None:
    rows = []
    for s in range(12):
        rows += [(s, "a", "ok", 1.0 + s), (s, "b", "ok", 2.0 + s), (s, "c", "diverged", 0.0)]
    ranks = rank_table(_runs(rows), ["m"], seed=3, replicates=200)
    assert ranks.set_index("controller")["p_best"].to_dict() == {"a": 1.0, "b": 0.0, "c": 0.0}
    assert set(ranks["samples"]) == {12} and set(ranks["policy"]) == {"last"}


def test_failure_drivers_find_the_field_that_failure_depends_on() -> None:
    # 100 samples on a 10 x 10 grid of (T, U); law a fails iff T >= 0.5, law b never.
    grid = [(t / 10, u / 10) for t in range(10) for u in range(10)]
    frame = pd.DataFrame(
        [
            {"sample": i, "controller": c, "T": t, "U": u}
            | {"status": "singular" if c == "a" and t >= 0.5 else "ok"}
            for i, (t, u) in enumerate(grid)
            for c in ("a", "b")
        ]
    )
    table = failure_drivers(frame, ["T", "U"], bins=5)
    a_t = table[(table["field"] == "T") & (table["controller"] == "a")]
    # Quintile bins of T (0.0 ... 0.9, 10 each): {0, .1}, {.2, .3}, {.4, .5}, {.6, .7}, {.8, .9}
    assert a_t["runs"].tolist() == [20] * 5
    assert a_t["failed"].tolist() == [0, 0, 10, 20, 20]
    low, high = _wilson(10, 20)
    third = a_t.iloc[2]
    assert third["ci_low"] == pytest.approx(low, abs=1e-12)
    assert third["ci_high"] == pytest.approx(high, abs=1e-12)
    a_u = table[(table["field"] == "U") & (table["controller"] == "a")]
    assert a_u["failure_rate"].tolist() == [0.5] * 5  # U does not matter
    assert set(table.loc[table["controller"] == "b", "failed"]) == {0}
    driver = strongest_driver(table)
    assert driver is not None and (driver.field, driver.controller) == ("T", "a")
    assert (driver.lowest, driver.highest) == (0.0, 1.0)


def test_a_channel_on_the_reference_from_the_start_shows_a_dash_with_the_reason() -> None:
    rows = [
        {"point": 0, "sample": s, "controller": "a", "status": "ok"}
        | {"convergence_time_y": 0.0, "convergence_time_psi": 1.0 + s}
        for s in range(4)
    ]
    frame = pd.DataFrame(rows)
    assert starts_on_reference(frame) == ["y"]
    stats = statistics(frame)
    metrics = ["convergence_time_y", "convergence_time_psi"]
    text = "\n".join(headline_section(stats, metrics, ["n"], "last", {(0, "a"): ["y"]}))
    table_row = next(line for line in text.splitlines() if line.startswith("| a "))
    assert STARTS_ON_REFERENCE in table_row and "0 [0, 0]" not in table_row
    assert "2.5 [1.15, 3.85]" in table_row  # psi: median and 5/95th percentiles of 1, 2, 3, 4


def test_compare_tables_show_a_dash_for_a_run_on_the_reference() -> None:
    from auvsmc.studies.compare import ON_REFERENCE, headline_latex, headline_markdown

    frame = pd.DataFrame(
        {"status": ["ok", "ok"], "rms_y": [0.1, 0.2], "convergence_time_y": [0.0, 2.5]},
        index=pd.Index(["a", "b"], name="controller"),
    )
    lines = headline_markdown(frame).splitlines()
    assert ON_REFERENCE in lines[2] and "2.5" in lines[3] and ON_REFERENCE not in lines[3]
    rows = {line.split("&")[0].strip(): line for line in headline_latex(frame).splitlines()}
    assert "---" in rows["a"] and "2.5" in rows["b"] and "---" not in rows["b"]
    assert "on the reference from t = 0" in headline_latex(frame)
    # Without a run on the reference the tables are numbers and the caption says nothing more.
    moved = frame.assign(convergence_time_y=[1.0, 2.5])
    assert "---" not in headline_latex(moved) and "on the reference" not in headline_latex(moved)


def test_piped_tables_fit_100_columns(capsys: pytest.CaptureFixture[str]) -> None:
    from auvsmc.cli.app import main

    assert main(["controllers"]) == 0  # about 270 columns wide before
    out = capsys.readouterr().out
    assert max(len(line) for line in out.splitlines()) <= 100
    assert "super-twisting" in out


# --- end to end: a Monte Carlo with a drawn servo lag ---------------------------------------

SERVO_MC = """
seed = 1
duration = 6.0
surge_speed = 4.0
variation = false
[initial_state]
psi = 0.0
y = 0.0
[[reference.y]]
kind = "smooth_step"
height = 0.25
start = 2.0
rise = 8.0
[[reference.psi]]
kind = "constant"
value = 0.0
[[disturbances]]
kind = "step"
amplitude = 0.1
start = 5.0
stop = 10.0
[noise.y]
std = 5e-4
[noise.psi]
std = 5e-4
[rudders]
max_angle = [0.35, 0.35]
max_rate = [10.0, 10.0]
time_constant = [0.05, 0.05]
delay = [5, 5]
[metrics]
steady_start = 4.0
chattering_start = 3.0
tolerance = 0.5
[uncertainty]
"rudders.time_constant.1" = { dist = "uniform", low = 0.0, high = 0.4 }
"disturbances.0.amplitude" = { dist = "uniform", low = 0.05, high = 0.15 }
[controllers.asmc]
[controllers.blc]
"""
LAG = "rudders.time_constant.1"


def test_the_report_of_a_servo_lag_monte_carlo_shows_what_a_decision_needs(
    tmp_path, capsys: pytest.CaptureFixture[str]
) -> None:
    from auvsmc.cli.app import main
    from auvsmc.studies.storage import read_results

    doc = tmp_path / "servo.toml"
    doc.write_text(SERVO_MC)
    results, out = tmp_path / "mc.parquet", tmp_path / "report"
    assert (
        main(["montecarlo", str(doc), "--runs", "20", "--workers", "1", "--out", str(results)]) == 0
    )
    capsys.readouterr()
    assert main(["report", str(results), "--out", str(out), "--format", "png"]) == 0
    terminal = capsys.readouterr()
    frame = read_results(results)
    failed = frame["status"] != "ok"
    # The lag drives failure: every law fails somewhere, and not everywhere.
    assert 0 < failed.sum() < len(frame)
    # Failure rates with the closed-form Wilson interval, and the stop reasons counted.
    fails = pd.read_csv(out / "failures.csv").set_index("controller")
    for ctrl, group in frame.groupby("controller"):
        k = int((group["status"] != "ok").sum())
        assert fails.loc[ctrl, "failed"] == k and fails.loc[ctrl, "runs"] == 20
        assert fails.loc[ctrl, "ci_low"] == pytest.approx(_wilson(k, 20)[0], abs=1e-12)
        assert (
            fails.loc[ctrl, "ok"]
            + fails.loc[ctrl, "singular"]
            + fails.loc[ctrl, "diverged"]
            + fails.loc[ctrl, "invalid"]
            + fails.loc[ctrl, "error"]
            == 20
        )
    # pairwise.csv: a failure is a loss, a double failure a tie (counted here from the table).
    pairs = pd.read_csv(out / "pairwise.csv").set_index("metric").loc["rms_y"]
    a = frame[frame["controller"] == "asmc"].set_index("sample")
    b = frame[frame["controller"] == "blc"].set_index("sample")
    x = a["rms_y"].where(a["status"] == "ok", math.inf)
    y = b["rms_y"].where(b["status"] == "ok", math.inf)
    assert pairs["wins_a"] == int((x < y).sum()) and pairs["ties"] == int((x == y).sum())
    assert pairs["failed_a"] == int((a["status"] != "ok").sum())
    # Rank probabilities: per metric, the laws' shares sum to 1; a figure is there.
    ranks = pd.read_csv(out / "rank_probabilities.csv")
    sums = ranks.groupby("metric")["p_best"].sum().to_numpy()
    np.testing.assert_allclose(sums, 1.0, atol=1e-12)
    assert (out / "rank_probabilities.png").stat().st_size > 0
    # Failure drivers: the lag, not the disturbance amplitude, moves failure most.
    drivers = pd.read_csv(out / "failure_drivers.csv")
    assert set(drivers["field"]) == {LAG, "disturbances.0.amplitude"}
    assert (out / "failure_drivers.png").stat().st_size > 0
    text = (out / "summary.md").read_text()
    assert f"`{LAG}` moves failure most" in text
    assert f"{LAG} moves failure most" in terminal.out + terminal.err
    # Statistics over all runs under a stated policy, failure rates with intervals.
    assert "failure policy: last" in text and "a failed run counts as +∞ (ranks last)" in text
    assert "Wilson" in text and "## Ranking" in text and "P(best)" not in text
    # With a tolerance of 0.5 no finished run leaves it: "—" and the reason, not "0 ± 0".
    assert STARTS_ON_REFERENCE in text and "0 ± 0" not in text
    stats = pd.read_csv(out / "statistics.csv")
    assert set(stats["policy"]) <= {"last", "exclude"} and (stats["runs"] == 20).all()
    for line in terminal.out.splitlines():
        assert len(line) <= 100, line
