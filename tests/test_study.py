"""Studies: field paths, the study sections, the plan, executors, failures, resume, trajectories.

Short runs (T = 2) keep the suite fast; every check holds for any duration.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from auvsmc import controller, simulate
from auvsmc.files.fieldpaths import PathError, assign, lookup, split
from auvsmc.files.scenario_file import ConfigError, loads
from auvsmc.files.sections import parse_set
from auvsmc.io import OutputExistsError
from auvsmc.sim.metrics import summary, summary_columns
from auvsmc.studies.storage import StudyMismatchError, read_results
from auvsmc.studies.study import Study, dask_executor, run_study
from auvsmc.studies.trajectories import read_trajectories

BASE = """
seed = 4
duration = 2.0
[metrics]
steady_start = 1.0
chattering_start = 1.0
[controllers.asmc]
[controllers.blc]
"""

UNCERTAIN = (
    BASE
    + """
[uncertainty]
"initial_state.psi" = { dist = "uniform", low = -0.8, high = -0.2 }
"controllers.blc.phi" = { dist = "choice", values = [0.05, 0.1, 0.2] }
"""
)


def _study(text=UNCERTAIN, **kwargs):
    return Study(loads(text), **kwargs)


# --- field paths -------------------------------------------------------------------------------


def test_split_and_coefficient_aliases():
    assert split("noise.y.snr_db") == ("noise", "y", "snr_db")
    assert split("coefficients.a21") == ("coefficients", "A", 1, 0)
    with pytest.raises(PathError, match="dot-separated"):
        split("noise..y")


def test_lookup_reads_defaults_and_expands_a_named_coefficient_source():
    doc = loads(BASE).document()
    assert lookup(doc, "noise.y.snr_db") == 40.0
    assert lookup(doc, "initial_state.psi") == pytest.approx(-math.pi / 6)
    assert lookup(doc, "coefficients.a11") == -1.4776  # SPEC §1 printed A
    assert lookup(doc, "controllers.blc.k.1") == 8.0
    changed = assign(doc, {"coefficients.b22": 1.0})
    assert changed["coefficients"]["B"][1][1] == 1.0
    assert doc["coefficients"] == "printed"  # the original is untouched


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ("initial_state.psii", "did you mean 'initial_state.psi'"),
        ("current.x", "current is off in the file"),
        ("disturbances.3.amplitude", "is a list of 1"),
        ("reference", "is a table of fields"),
        ("duration.x", "is a value"),
        ("seed", "study seed"),
        ("coefficients.Yv", "coefficients = 'table1'"),
        ("controllers.smc.k", "no such field"),
    ],
)
def test_lookup_errors_say_what_is_wrong(path, message):
    with pytest.raises(PathError, match=message):
        lookup(loads(BASE).document(), path)


# --- the study sections of a scenario file -----------------------------------------------------


def test_study_sections_parse():
    spec = loads(
        UNCERTAIN
        + """
[study]
runs = 7
seed = 11
[sweep]
"noise.y.snr_db,noise.psi.snr_db" = [50, 30]
[sweep.controllers.asmc]
omega = [1, 3]
"""
    )
    assert spec.study.runs == 7 and spec.study.seed == 11
    assert list(spec.uncertainty) == ["initial_state.psi", "controllers.blc.phi"]
    assert [a.paths for a in spec.sweep] == [
        ("noise.y.snr_db", "noise.psi.snr_db"),
        ("controllers.asmc.omega",),
    ]
    assert spec.sweep[1].values == (1.0, 3.0)


def test_study_section_errors_are_all_reported_with_their_paths():
    with pytest.raises(ConfigError) as info:
        loads(
            BASE
            + """
[study]
runs = 0
[uncertainty]
"initial_state.psii" = { dist = "uniform", low = 0, high = 1 }
"noise.y.snr_db" = { dist = "uniform", low = 1, high = 0 }
"duration" = { dist = "normal", mean = 1, std = 1 }
"controllers.blc.phi" = { dist = "gauss", mean = 1, std = 1 }
"controllers.blc.k.0" = { dist = "normal", mean = 1, std = 1, extra = 3 }
"noise.y" = 3
[sweep]
"controllers.blc.phi" = [0.1, -1]
"ts" = []
"""
        )
    text = str(info.value)
    assert "study.runs: Input should be greater than or equal to 1" in text
    info.match("did you mean 'initial_state.psi'")
    info.match(r"uncertainty.noise.y.snr_db.high: must be > low")
    info.match("uncertainty.duration: duration shapes the time grid")
    info.match("uncertainty.controllers.blc.phi.dist: must be one of uniform")
    info.match("uncertainty.controllers.blc.k.0.extra: unknown key")
    info.match("uncertainty.noise.y: must be a distribution table")


def test_sweep_errors_after_a_valid_study_section():
    with pytest.raises(ConfigError) as info:
        loads(BASE + '[sweep]\n"controllers.blc.phi" = [0.1, -1]\n"ts" = []\n')
    info.match(
        r"sweep.controllers.blc.phi = -1.0: controllers.blc.phi: Input should be greater "
        "than 0"
    )
    info.match("sweep.ts: must be a non-empty list")


def test_a_field_is_either_swept_or_drawn():
    with pytest.raises(ConfigError, match="either swept or drawn"):
        loads(UNCERTAIN + '[sweep]\n"initial_state.psi" = [0.1]\n')
    spec = loads(UNCERTAIN)
    axis = parse_set("initial_state.psi=0.1,0.2", spec.document(), spec.controllers)
    with pytest.raises(ValueError, match="either swept or drawn"):
        Study(spec, axes=[axis])


def test_parse_set_reads_toml_values_and_checks_them():
    spec = loads(BASE)
    doc = spec.document()
    axis = parse_set("noise.y.snr_db,noise.psi.snr_db=60,40", doc, spec.controllers)
    assert axis.paths == ("noise.y.snr_db", "noise.psi.snr_db") and axis.values == (60.0, 40.0)
    assert parse_set("coefficients=printed,table1", doc, spec.controllers).values == (
        "printed",
        "table1",
    )
    with pytest.raises(ValueError, match="expected PATH=V1,V2"):
        parse_set("noise.y.snr_db", doc, spec.controllers)
    with pytest.raises(ValueError, match=r"--set noise.y.snr_dbb: no such field; did you mean"):
        parse_set("noise.y.snr_dbb=1", doc, spec.controllers)
    with pytest.raises(ValueError, match=r"= 0.0: .*ts: Input should be greater than 0"):
        parse_set("ts=0.001,0", doc, spec.controllers)


# --- the plan ----------------------------------------------------------------------------------


def test_run_ids_cover_the_grid_once():
    spec = loads(UNCERTAIN)
    axis = parse_set("noise.y.snr_db=50,40,30", spec.document(), spec.controllers)
    study = Study(spec, runs=4, axes=[axis])
    assert study.n_runs == 3 * 4 * 2
    specs = study.planned_runs(range(study.n_runs))
    keys = {(s.point, s.sample, s.controller) for s in specs}
    assert len(keys) == study.n_runs
    assert all(
        study.run_id(s.point, s.sample, study.labels.index(s.controller)) == s.run for s in specs
    )


def test_a_sample_is_the_same_everywhere_and_independent_of_the_run_count():
    spec = loads(UNCERTAIN)
    axis = parse_set("noise.y.snr_db=50,30", spec.document(), spec.controllers)
    small, large = Study(spec, runs=3, axes=[axis]), Study(spec, runs=30, axes=[axis])
    assert small.sample(2) == large.sample(2)
    specs = [s for s in large.planned_runs(range(large.n_runs)) if s.sample == 5]
    assert len({s.noise_seed for s in specs}) == 1
    assert len({s.values["initial_state.psi"] for s in specs}) == 1
    assert {s.values["noise.y.snr_db"] for s in specs} == {50.0, 30.0}
    assert len({large.sample(i)[0] for i in range(30)}) == 30
    assert Study(spec, runs=3, seed=5).sample(0) != small.sample(0)


def test_integer_fields_get_integer_draws():
    study = _study(
        BASE
        + """
[[disturbances]]
kind = "random"
[uncertainty]
"disturbances.0.components" = { dist = "uniform", low = 2, high = 40 }
""",
        runs=20,
    )
    values = [study.sample(i)[1]["disturbances.0.components"] for i in range(20)]
    assert all(type(v) is int and 2 <= v <= 40 for v in values)


def test_study_refuses_unknown_controllers_and_bad_counts():
    spec = loads(BASE)
    with pytest.raises(ValueError, match="smc not in the file"):
        Study(spec, controllers=["smc"])
    with pytest.raises(ValueError, match=r"runs: must be in 1\.\."):
        Study(spec, runs=0)


# --- running -----------------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ["scalar", "lanes"])
def test_a_row_is_the_run_it_describes(engine, tmp_path):
    """Rebuild one run from its row with the models directly, and compare every metric: to
    the bit on the scalar engine, to 1e-10 on lanes (their sums, tests/test_lanes.py)."""
    study = _study(runs=3)
    run_study(study, tmp_path / "r.parquet", workers=1, engine=engine)
    frame = read_results(tmp_path / "r.parquet")
    assert len(frame) == study.n_runs and frame["run"].tolist() == list(range(study.n_runs))
    spec = loads(UNCERTAIN)
    for _, row in frame[frame["controller"] == "blc"].iterrows():
        sc = spec.scenario
        scenario = sc.model_copy(
            update={
                "initial_state": sc.initial_state.model_copy(
                    update={"psi": row["initial_state.psi"]}
                )
            }
        )
        ctrl = controller("blc", phi=row["controllers.blc.phi"])
        res = simulate(scenario, ctrl, seed=int(row["noise_seed"]))
        expected = spec.metrics.summary(res)
        for key, value in expected.items():
            if engine == "lanes" and isinstance(value, float) and math.isfinite(value):
                assert row[key] == pytest.approx(value, rel=1e-10, abs=1e-14), key
                continue
            assert row[key] == value or (
                isinstance(value, float) and math.isnan(value) and math.isnan(row[key])
            ), key
    # another controller's parameter is empty, not a value that did not apply
    assert frame.loc[frame["controller"] == "asmc", "controllers.blc.phi"].isna().all()


def test_summary_columns_are_the_summary_keys():
    res = simulate(loads(BASE).scenario, controller("asmc"), seed=0)
    assert tuple(summary(res)) == summary_columns()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted, serial study that the other executors must equal row for row."""
    study = _study(runs=12)
    path = tmp_path_factory.mktemp("ref") / "r.parquet"
    run_study(study, path, workers=1)
    return study, read_results(path)


def test_process_pool_and_chunking_give_the_same_table(reference, tmp_path):
    study, expected = reference
    run_study(study, tmp_path / "p.parquet", workers=2, chunk_size=5)
    pd.testing.assert_frame_equal(read_results(tmp_path / "p.parquet"), expected)
    with ThreadPoolExecutor(2) as pool:  # any concurrent.futures executor
        run_study(study, tmp_path / "t.parquet", executor=pool, chunk_size=7)
    pd.testing.assert_frame_equal(read_results(tmp_path / "t.parquet"), expected)


def test_dask_local_cluster_gives_the_same_table(reference, tmp_path):
    study, expected = reference
    with dask_executor(workers=2) as executor:
        run_study(study, tmp_path / "d.parquet", executor=executor, chunk_size=4)
    pd.testing.assert_frame_equal(read_results(tmp_path / "d.parquet"), expected)


def test_failed_runs_are_rows_with_their_status(tmp_path):
    study = _study(
        BASE
        + """
[uncertainty]
"controllers.blc.phi" = { dist = "normal", mean = 0.02, std = 0.05 }
"initial_state.psi" = { dist = "choice", values = [-0.5, 1.5706] }
""",
        runs=16,
    )
    run_study(study, tmp_path / "f.parquet", workers=1)
    frame = read_results(tmp_path / "f.parquet")
    assert len(frame) == study.n_runs
    statuses = set(frame["status"])
    assert {"ok", "invalid", "singular"} <= statuses
    invalid = frame[frame["status"] == "invalid"]
    assert (invalid["controller"] == "blc").all()
    assert (invalid["controllers.blc.phi"] <= 0).all()
    assert (
        invalid["message"].str.contains("controllers.blc.phi: Input should be greater than 0").all()
    )
    assert invalid["rms_y"].isna().all()
    singular = frame[frame["status"] == "singular"]
    assert (singular["initial_state.psi"] == 1.5706).all()
    assert (singular["failure_time"] >= 0).all()
    assert singular["message"].str.contains("singular").all()


# --- nothing lost ------------------------------------------------------------------------------


def _interrupt_after(chunks):
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) > chunks:
            raise KeyboardInterrupt

    return progress


def test_interrupted_then_resumed_equals_uninterrupted(reference, tmp_path):
    study, expected = reference
    out = tmp_path / "i.parquet"
    with pytest.raises(KeyboardInterrupt):
        run_study(study, out, workers=1, chunk_size=5, progress=_interrupt_after(2))
    partial = read_results(out)  # readable after the interrupt
    assert len(partial) == 10 and len(partial) < study.n_runs
    outcome = run_study(study, out, workers=2, chunk_size=3, resume=True)
    assert outcome.done_before == 10 and outcome.computed == study.n_runs - 10
    pd.testing.assert_frame_equal(read_results(out), expected)
    again = run_study(study, out, resume=True)  # nothing left: nothing recomputed
    assert again.computed == 0


def test_resume_can_add_samples(reference, tmp_path):
    study, expected = reference
    out = tmp_path / "g.parquet"
    run_study(_study(runs=5), out, workers=1)
    outcome = run_study(study, out, workers=1, resume=True)
    assert outcome.done_before == 10
    pd.testing.assert_frame_equal(read_results(out), expected)


def test_resume_refuses_a_different_study(tmp_path):
    out = tmp_path / "m.parquet"
    run_study(_study(runs=2), out, workers=1)
    changed = _study(UNCERTAIN.replace("high = -0.2", "high = -0.1"), runs=2)
    with pytest.raises(
        StudyMismatchError,
        match=r"uncertainty.initial_state.psi.high: -0.2 in "
        r"the results, -0.1 now",
    ):
        run_study(changed, out, resume=True)
    with pytest.raises(OutputExistsError, match="--resume"):
        run_study(changed, out)
    with pytest.raises(StudyMismatchError, match="no results to resume"):
        run_study(changed, tmp_path / "none.parquet", resume=True)


def test_force_never_removes_a_directory_that_is_not_a_study(tmp_path):
    other = tmp_path / "data"
    other.mkdir()
    (other / "precious.txt").write_text("x")
    with pytest.raises(StudyMismatchError, match="holds no study"):
        run_study(_study(runs=1), other, force=True)
    assert (other / "precious.txt").exists()


# --- trajectories ------------------------------------------------------------------------------


def test_trajectories_of_selected_samples_go_to_one_store(tmp_path):
    study = _study(runs=4)
    out, store = tmp_path / "r.parquet", tmp_path / "t.zarr"
    with pytest.raises(KeyboardInterrupt):
        run_study(
            study,
            out,
            workers=1,
            chunk_size=3,
            trajectories=store,
            trajectory_samples=[1, 3],
            progress=_interrupt_after(1),
        )
    run_study(
        study,
        out,
        workers=1,
        chunk_size=3,
        trajectories=store,
        trajectory_samples=[1, 3],
        resume=True,
    )
    ds = read_trajectories(store)
    frame = read_results(out)
    kept = frame[frame["sample"].isin([1, 3])]
    # each once, resume included: (controller, sample) cells, in the study's run order
    assert sorted(ds["run"].values.ravel().tolist()) == kept["run"].tolist()
    row = kept.iloc[-1]
    spec = loads(UNCERTAIN)
    ctrl = (
        controller("blc", phi=row["controllers.blc.phi"])
        if row["controller"] == "blc"
        else controller("asmc")
    )
    sc = spec.scenario
    scenario = sc.model_copy(
        update={
            "initial_state": sc.initial_state.model_copy(update={"psi": row["initial_state.psi"]})
        }
    )
    res = simulate(scenario, ctrl, seed=int(row["noise_seed"]))
    stored = ds.sel(controller=row["controller"], sample=row["sample"])
    assert int(stored["run"]) == row["run"]
    np.testing.assert_array_equal(stored["y"].values, res["y"])
    np.testing.assert_array_equal(stored["delta_b"].values, res["delta_b"])
    with pytest.raises(ValueError, match=r"samples: must be in 0\.\.3"):
        run_study(study, tmp_path / "x.parquet", trajectories=store, trajectory_samples=[9])
