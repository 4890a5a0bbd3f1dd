"""Issue 27, item 3: a run and a study's outputs in the formats colleagues use (xarray, NetCDF,
MAT, the trajectory store as ``xr.open_zarr`` reads it, ``auvsmc export``)."""

from __future__ import annotations

import json
import shutil
import time
import warnings

import numpy as np
import pandas as pd
import pytest

import auvsmc
from auvsmc.files.scenario_file import loads
from auvsmc.sim.labels import SIGNAL_UNITS
from auvsmc.studies.runner import run_study
from auvsmc.studies.storage import ResultStore, read_results
from auvsmc.studies.study import Study
from auvsmc.studies.trajectories import read_trajectories
from in_process import cli

xr = pytest.importorskip("xarray")
scipy_io = pytest.importorskip("scipy.io")


@pytest.fixture(scope="module")
def result():
    return auvsmc.simulate(auvsmc.paper_scenario(duration=2.0), auvsmc.controller("asmc"), seed=4)


def test_to_xarray_has_t_as_the_index_and_units_and_metadata(result):
    ds = result.to_xarray()
    assert ds["t"].dims == ("t",) and "t" in ds.indexes
    assert list(ds.data_vars) == [n for n in result.names if n != "t"]
    for name in result.names:
        np.testing.assert_array_equal(ds[name].values, result[name])
        assert ds[name].attrs["units"] == SIGNAL_UNITS[name][1]
        assert ds[name].attrs["long_name"]
    assert ds["psi"].attrs["units"] == "rad" and ds["y"].attrs["units"] == "normalized"
    assert ds.attrs["status"] == "ok" and ds.attrs["law"] == "asmc" and ds.attrs["seed"] == 4
    settings = json.loads(ds.attrs["settings"])
    assert (
        settings["scenario"]["duration"] == 2.0 and settings["controller"]["controller"] == "asmc"
    )
    assert json.loads(ds.attrs["provenance"])["seed"] == 4


@pytest.mark.netcdf
def test_save_nc_reads_back_with_xarray_exactly(result, tmp_path):
    path = result.save(tmp_path / "x.nc")
    with xr.open_dataset(path) as back:
        for name in result.names:
            np.testing.assert_array_equal(back[name].values, result[name])
        assert back["delta_b"].attrs["units"] == "rad"
        assert back.attrs["status"] == "ok" and back.attrs["message"] == result.message
        assert json.loads(back.attrs["settings"]) == json.loads(
            result.to_xarray().attrs["settings"]
        )


def test_save_mat_reads_back_with_loadmat_exactly(result, tmp_path):
    path = result.save(tmp_path / "x.mat")
    mat = scipy_io.loadmat(path, simplify_cells=True)
    for name in result.names:
        assert len(name) <= 31 and name.isidentifier()
        np.testing.assert_array_equal(np.ravel(mat[name]), result[name])
    assert mat["t"].shape == (len(result),)
    meta = mat["meta"]
    assert meta["status"] == "ok" and meta["law"] == "asmc" and meta["seed"] == 4
    assert meta["units"]["psi"] == "rad" and meta["names"]["delta_b_act"] == "delta_b_act"


def test_save_names_the_allowed_suffixes(result, tmp_path):
    with pytest.raises(ValueError, match=r"\.csv, \.parquet, \.nc or \.mat, got .*x\.h5"):
        result.save(tmp_path / "x.h5")


def test_repr_html_has_status_law_metrics_and_a_cheap_plot(result):
    start = time.perf_counter()
    page = result._repr_html_()
    elapsed = time.perf_counter() - start
    assert "status <b>ok</b>" in page and "law asmc" in page and "duration 2" in page
    assert "RMS e_y" in page and "<svg" in page and page.count("<polyline") == 2
    assert elapsed < 0.5  # the metrics and a hand-made SVG: no matplotlib
    quick = time.perf_counter()
    result._repr_html_()
    assert time.perf_counter() - quick < 0.05


FILE = """
seed = 3
duration = 0.5
[metrics]
steady_start = 0.25
chattering_start = 0.25
[controllers.asmc]
[controllers.blc]
[uncertainty]
"initial_state.y" = { dist = "uniform", low = 0.4, high = 1.2 }
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("interchange")
    out, store = root / "r.parquet", root / "t.zarr"
    run_study(
        Study(loads(FILE), runs=3), out, workers=1, trajectories=store, trajectory_samples=[0, 2]
    )
    return out, store


@pytest.mark.store
def test_open_zarr_gives_controller_sample_t_with_coordinates_and_units(study):
    out, store = study
    ds = xr.open_zarr(store)
    assert ds["y"].dims == ("controller", "sample", "t")
    assert ds["controller"].values.tolist() == ["asmc", "blc"]
    assert ds["sample"].values.tolist() == [0, 2]
    assert ds["t"].dims == ("t",) and ds["t"].attrs["units"] == "normalized"
    assert ds["psi"].attrs["units"] == "rad"
    # Each cell is the run of that (controller, sample), as simulate gives it again.
    table = read_results(out)
    row = table[(table["controller"] == "blc") & (table["sample"] == 2)].iloc[0]
    cell = ds.sel(controller="blc", sample=2)
    assert int(cell["run"]) == row["run"] and str(cell["status"].values) == "ok"
    spec = loads(FILE)
    sc = spec.scenario
    scenario = sc.model_copy(
        update={"initial_state": sc.initial_state.model_copy(update={"y": row["initial_state.y"]})}
    )
    res = auvsmc.simulate(scenario, spec.controller("blc"), seed=int(row["noise_seed"]))
    np.testing.assert_array_equal(cell["y"].values, res["y"])
    np.testing.assert_array_equal(ds["t"].values, res["t"])
    xr.testing.assert_identical(ds.load(), read_trajectories(store))


@pytest.mark.store
def test_a_store_of_the_previous_layout_still_reads(study, tmp_path):
    _, store = study
    old = tmp_path / "old.zarr"
    shutil.copytree(store, old)
    # The previous layout: the chunk groups only, nothing at the root.
    for entry in old.iterdir():
        if entry.is_dir() and (entry / ".zarray").exists():
            shutil.rmtree(entry)
    (old / ".zmetadata").unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # zarr names the writer lock's files
        assert not list(xr.open_zarr(old, consolidated=False).data_vars)
    xr.testing.assert_identical(read_trajectories(old), xr.open_zarr(store).load())


@pytest.mark.store
@pytest.mark.netcdf
def test_export_converts_a_study_table_and_its_trajectories(study, tmp_path):
    out, store = study
    table = read_results(out)
    for fmt in ("nc", "mat", "csv"):
        code, stdout, stderr = cli(
            "export", str(out), "--format", fmt, "--out", str(tmp_path / f"r.{fmt}")
        )
        assert code == 0, stderr
        assert f"r.{fmt}" in stderr and not stdout
    with xr.open_dataset(tmp_path / "r.nc") as back:
        np.testing.assert_array_equal(back["rms_y"].values, table["rms_y"].to_numpy())
        assert back["controller"].values.tolist() == table["controller"].tolist()
        assert back.attrs["study_id"] == ResultStore(out).manifest()["study_id"]
    mat = scipy_io.loadmat(tmp_path / "r.mat", simplify_cells=True)
    np.testing.assert_array_equal(np.ravel(mat["rms_y"]), table["rms_y"].to_numpy())
    assert mat["meta"]["names"]["initial_state_y"] == "initial_state.y"
    pd.testing.assert_frame_equal(
        pd.read_csv(tmp_path / "r.csv")[["run", "rms_y"]], table[["run", "rms_y"]]
    )
    ds = read_trajectories(store)
    for fmt in ("nc", "mat", "csv"):
        code, _, stderr = cli(
            "export", str(store), "--format", fmt, "--out", str(tmp_path / f"t.{fmt}")
        )
        assert code == 0, stderr
    with xr.open_dataset(tmp_path / "t.nc") as back:
        assert back["y"].dims == ("controller", "sample", "t")
        np.testing.assert_array_equal(back["y"].values, ds["y"].values)
    mat = scipy_io.loadmat(tmp_path / "t.mat", simplify_cells=True)
    np.testing.assert_array_equal(mat["y"], ds["y"].values)
    assert (
        mat["meta"]["dims"]["y"] == "controller,sample,t" and mat["meta"]["units"]["psi"] == "rad"
    )
    long = pd.read_csv(tmp_path / "t.csv")
    assert len(long) == ds["y"].size
    first = long[(long["controller"] == "asmc") & (long["sample"] == 0)]
    np.testing.assert_array_equal(first["y"].to_numpy(), ds["y"].sel(controller="asmc", sample=0))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["export", "nowhere", "--format", "nc"], "RESULTS: nowhere: no such file or directory"),
        (["export", ".", "--format", "xls"], "--format: must be one of nc, mat, csv, got 'xls'"),
    ],
)
def test_export_errors_are_one_line(args, message):
    code, _, stderr = cli(*args)
    assert code == 2 and message in stderr and len(stderr.strip().splitlines()) == 1


def test_export_refuses_a_file_that_is_not_a_study(tmp_path):
    other = tmp_path / "notes.toml"
    other.write_text("x = 1\n")
    code, _, stderr = cli("export", str(other), "--format", "mat")
    assert code == 2 and "not a study's results directory" in stderr
    assert len(stderr.strip().splitlines()) == 1
    code, _, stderr = cli("export", str(tmp_path), "--format", "mat")
    assert code == 2 and "not the results of an auvsmc study" in stderr


def _parts(points, ts, steps=5):
    """A ``(run, step)`` dataset as the chunk groups hold it: one controller, two samples per
    grid point, each point with its own sample time (NaN after a shorter run's end)."""
    rows, t, y = [], [], []
    for p, h in zip(points, ts, strict=True):
        n = round(0.002 / h) + 1
        for s in (0, 1):
            rows.append((len(rows), p, s))
            t.append(np.r_[np.arange(n) * h, np.full(steps - n, np.nan)])
            y.append(np.r_[np.arange(n) + 10.0 * p + s, np.full(steps - n, np.nan)])
    ds = xr.Dataset(
        {"t": (("run", "step"), np.array(t)), "y": (("run", "step"), np.array(y))},
        coords={"run": [r for r, _, _ in rows]},
    )
    ds["point"] = ("run", np.array([p for _, p, _ in rows]))
    ds["sample"] = ("run", np.array([s for _, _, s in rows]))
    ds["noise_seed"] = ("run", np.arange(len(rows)))
    ds["controller"] = ("run", np.array(["blc"] * len(rows)))
    ds["status"] = ("run", np.array(["ok"] * len(rows)))
    return ds


def test_a_sweep_keeps_the_point_dimension_and_one_time_axis():
    from auvsmc.studies.trajectories import trajectory_dataset

    ds = trajectory_dataset(_parts([0, 1], [1e-3, 1e-3]))
    assert ds["y"].dims == ("point", "controller", "sample", "t")
    np.testing.assert_array_equal(ds["t"].values, [0.0, 1e-3, 2e-3])
    assert ds["y"].sel(point=1, controller="blc", sample=1).values.tolist() == [11, 12, 13]
    assert ds["run"].sel(point=1).values.tolist() == [[2, 3]]


def test_grid_points_of_different_ts_keep_a_time_per_point():
    from auvsmc.studies.trajectories import trajectory_dataset

    ds = trajectory_dataset(_parts([0, 1], [1e-3, 5e-4]))
    assert ds["y"].dims == ("point", "controller", "sample", "step")
    assert ds["t"].dims == ("point", "step")
    np.testing.assert_array_equal(ds["t"].sel(point=1).values, [0, 5e-4, 1e-3, 1.5e-3, 2e-3])
    np.testing.assert_array_equal(ds["t"].sel(point=0).values[:3], [0, 1e-3, 2e-3])
    assert np.isnan(ds["y"].sel(point=0, controller="blc", sample=0).values[3:]).all()
