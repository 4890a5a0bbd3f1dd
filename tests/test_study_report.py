"""Study reports and outputs (issue 15): the paired comparison with Wilson intervals, the count
of infinite values on the box plots, provenance in every output, ``t`` as a coordinate of the
trajectories, and the metric windows of simulate_many."""

import json
import math

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

import auvsmc
from auvsmc.files.scenario_file import loads
from auvsmc.sim.metrics import MetricSettings
from auvsmc.studies.pairwise import pairwise
from auvsmc.studies.report import HEADLINE, write_report
from auvsmc.studies.report_figures import distributions_figure
from auvsmc.studies.storage import read_results
from auvsmc.studies.study import Study, run_study
from auvsmc.studies.trajectories import read_trajectories

FILE = """
seed = 3
duration = 1.0
[metrics]
steady_start = 0.5
chattering_start = 0.5
[controllers.asmc]
[controllers.blc]
[uncertainty]
"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }
"""


def _wilson(k, n, z=1.959963984540054):
    """The Wilson score interval, written out (Wilson 1927)."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "r.parquet"
    run_study(Study(loads(FILE), runs=12), out, workers=1, chunk_size=8)
    return out


def test_pairwise_shares_and_wilson_intervals_match_a_count_by_hand(study_dir):
    frame = read_results(study_dir)
    table = pairwise(frame, ["rms_y"])
    row = table.iloc[0]
    assert (row["a"], row["b"]) == ("asmc", "blc")
    a = frame[frame["controller"] == "asmc"].set_index("sample")["rms_y"]
    b = frame[frame["controller"] == "blc"].set_index("sample")["rms_y"]
    wins, ties = int((a < b).sum()), int((a == b).sum())
    n = len(a) - ties
    assert (row["n"], row["wins_a"], row["ties"]) == (n, wins, ties)
    low, high = _wilson(wins, n)
    assert row["ci_low"] == pytest.approx(low, rel=1e-9)
    assert row["ci_high"] == pytest.approx(high, rel=1e-9)


def test_report_writes_the_pairwise_table_and_provenance(study_dir, tmp_path):
    out = tmp_path / "report"
    names = {p.name for p in write_report(study_dir, out)}
    assert {"pairwise.csv", "summary.md"} <= names
    pairs = pd.read_csv(out / "pairwise.csv")
    assert set(pairs["metric"]) <= set(HEADLINE) and len(pairs) > 0
    text = (out / "summary.md").read_text()
    assert "## Paired comparison" in text and "Wilson" in text
    assert "## Provenance" in text and f"auvsmc: {auvsmc.__version__}" in text


def test_the_manifest_and_every_part_carry_the_provenance(study_dir):
    manifest = json.loads((study_dir / "_study.json").read_text())
    record = manifest["provenance"]
    assert record["auvsmc"] == auvsmc.__version__ and record["seed"] == 3
    for part in study_dir.glob("part-*.parquet"):
        meta = pq.read_schema(part).metadata
        assert json.loads(meta[b"auvsmc.provenance"])["seed"] == 3


def test_box_plots_count_the_infinite_values():
    rows = [
        {"point": 0, "sample": s, "controller": "asmc", "status": "ok", "convergence_time_y": v}
        for s, v in enumerate([1.0, 2.0, math.inf, math.inf, math.inf])
    ]
    fig = distributions_figure(pd.DataFrame(rows), ["nominal"], "", False, HEADLINE)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "∞ 3" in texts


def test_trajectories_have_time_as_a_coordinate(tmp_path):
    study = Study(loads(FILE), runs=2)
    store = tmp_path / "t.zarr"
    run_study(study, tmp_path / "r.parquet", workers=1, trajectories=store, trajectory_samples=[1])
    ds = read_trajectories(store)
    assert "t" in ds.coords and ds["t"].dims == ("t",) and ds["t"].attrs["units"] == "normalized"
    np.testing.assert_allclose(ds["t"].values[:3], [0.0, 1e-3, 2e-3])


def test_simulate_many_takes_the_metric_windows():
    short = auvsmc.paper_scenario(duration=5.0)
    ctrl = auvsmc.controller("asmc")
    default = auvsmc.simulate_many(short, ctrl, seeds=1, workers=1)
    assert math.isnan(default["rms_y"].iloc[0])  # [15, T] is empty for T = 5
    windows = MetricSettings(steady_start=2.0, chattering_start=2.0)
    frame = auvsmc.simulate_many(short, ctrl, seeds=1, workers=1, metrics=windows)
    expected = windows.summary(auvsmc.simulate(short, ctrl, seed=0))
    # The lane engine sums what summary() reduces: equal to 1e-10 (tests/test_lanes.py).
    assert frame["rms_y"].iloc[0] == pytest.approx(expected["rms_y"], rel=1e-10)
    assert np.isfinite(expected["rms_y"])


def test_set_accepts_a_scalar_for_a_pair_as_the_file_does(tmp_path):
    from auvsmc.files.sections import parse_set

    spec = loads(FILE.replace("[uncertainty]", "[study]").replace('"initial_state.y"', "# "))
    both = parse_set("controllers.blc.k=4,8", spec.document(), spec.controllers)
    one = parse_set("controllers.blc.k.0=4", spec.document(), spec.controllers)
    out = tmp_path / "k.parquet"
    run_study(Study(spec, axes=[both], controllers=["blc"]), out, workers=1)
    frame = read_results(out)
    assert frame["controllers.blc.k"].tolist() == [4.0, 8.0]
    res = auvsmc.simulate(spec.scenario, auvsmc.controller("blc", k=(8.0, 8.0)), seed=0)
    row = frame.iloc[1]
    again = auvsmc.simulate(
        spec.scenario, auvsmc.controller("blc", k=(8.0, 8.0)), seed=int(row["noise_seed"])
    )
    assert row["rms_y"] == pytest.approx(spec.metrics.summary(again)["rms_y"], rel=1e-10)
    assert res.status == "ok"
    assert one.paths == ("controllers.blc.k.0",)


@pytest.mark.parametrize("engine", ["scalar", "lanes"])
def test_a_sweep_of_one_controllers_parameter_runs_the_others_once(engine, monkeypatch, tmp_path):
    from auvsmc.files.sections import parse_set
    from auvsmc.studies import chunks

    calls = []
    real = chunks.simulate
    real_lanes = chunks.run_lanes

    def counting(scenario, ctrl, **kwargs):
        calls.append(ctrl.display_name)
        return real(scenario, ctrl, **kwargs)

    def counting_lanes(runs, *args):
        calls.extend(run.controller.display_name for run in runs)
        return real_lanes(runs, *args)

    monkeypatch.setattr(chunks, "simulate", counting)
    monkeypatch.setattr(chunks, "run_lanes", counting_lanes)
    spec = loads(FILE)
    axis = parse_set("controllers.blc.phi=0.05,0.1,0.2", spec.document(), spec.controllers)
    study = Study(spec, runs=2, axes=[axis])
    out = tmp_path / "d.parquet"
    run_study(study, out, workers=1, engine=engine)
    frame = read_results(out)
    assert len(frame) == 2 * 3 * 2  # every row is there
    asmc_calls = [c for c in calls if "ASMC" in c.upper()]
    assert len(asmc_calls) == 2 and len(calls) == 2 + 6  # asmc once per sample, blc per point
    asmc = frame[frame["controller"] == "asmc"]
    for _, group in asmc.groupby("sample"):  # the same run at the three points
        assert group["rms_y"].nunique() == 1 and len(group) == 3
    row = asmc.iloc[-1]
    sc = spec.scenario
    scenario = sc.model_copy(
        update={"initial_state": sc.initial_state.model_copy(update={"y": row["initial_state.y"]})}
    )
    res = real(scenario, auvsmc.controller("asmc"), seed=int(row["noise_seed"]))
    expected = spec.metrics.summary(res)["rms_y"]
    assert row["rms_y"] == pytest.approx(expected, rel=0 if engine == "scalar" else 1e-10)
    one_by_one = tmp_path / "one.parquet"  # chunks of one run: nothing to copy, all computed
    run_study(study, one_by_one, workers=1, chunk_size=1, engine=engine)
    pd.testing.assert_frame_equal(read_results(one_by_one), frame)


def test_the_terminal_summary_of_a_sweep_is_per_grid_point(tmp_path, capsys):
    from auvsmc.cli.app import main

    path = tmp_path / "s.toml"
    path.write_text(FILE)
    out = tmp_path / "sw.parquet"
    args = ["sweep", str(path), "--set", "noise.y.snr_db=40,20", "--out", str(out)]
    assert main([*args, "--workers", "1"]) == 0
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert "grid point" in text
    rows = [line for line in text.splitlines() if "asmc" in line and ("40" in line or "20" in line)]
    assert len(rows) == 2  # one row per point, not pooled


def test_report_writes_the_chosen_formats_and_a_latex_table(tmp_path) -> None:
    # Issue 15: `report --format png,svg,pdf` and report's metrics.tex (booktabs, units).
    from auvsmc.cli import main

    doc = tmp_path / "mc.toml"
    doc.write_text(
        "duration = 1.0\n[metrics]\nsteady_start = 0.5\nchattering_start = 0.5\n"
        '[uncertainty]\n"initial_state.y" = { dist = "uniform", low = 0.7, high = 0.9 }\n'
        "[controllers.asmc]\n[controllers.blc]\n"
    )
    out = tmp_path / "mc.parquet"
    assert main(["montecarlo", str(doc), "--runs", "3", "--workers", "1", "--out", str(out)]) == 0
    report = tmp_path / "report"
    assert main(["report", str(out), "--out", str(report), "--format", "png,pdf"]) == 0
    assert (report / "distributions.pdf").read_bytes().startswith(b"%PDF")
    assert (report / "distributions.png").is_file()
    assert not (report / "distributions.svg").exists()
    tex = (report / "metrics.tex").read_text()
    assert "\\toprule" in tex and "\\bottomrule" in tex
    assert "asmc" in tex and "blc" in tex and "(rad)" in tex
