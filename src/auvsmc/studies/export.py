"""Conversion of a study's outputs to the formats colleagues use (``auvsmc export``).

A study's results table (the results directory, one row per run) or its trajectory store
(``.zarr``, :func:`~auvsmc.studies.trajectories.read_trajectories`) becomes one file:

* ``nc``: NetCDF-4 through xarray (the ``netcdf`` extra); a table has the dimension ``run``,
  trajectories keep their dimensions and coordinates;
* ``mat``: MATLAB format 5 (:func:`scipy.io.savemat`), one variable per column or signal
  (MATLAB identifiers, :func:`auvsmc.sim.export.mat_names`; text columns as cell arrays) and
  a struct ``meta`` with the study id, the provenance, the original names and the units;
* ``csv``: the table as it is; trajectories in long form, one row per (controller, sample,
  t), a column per signal.

Every file is written atomically.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from auvsmc.errors import InputError
from auvsmc.io import check_new, write_atomic
from auvsmc.sim.export import mat_names
from auvsmc.studies.storage import ResultStore, read_results
from auvsmc.studies.trajectories import read_trajectories

__all__ = ["EXPORT_FORMATS", "default_output", "export", "read_source"]

#: The formats :func:`export` writes.
EXPORT_FORMATS = ("nc", "mat", "csv")


def default_output(source: Path, fmt: str) -> Path:
    """``source`` with the format's suffix, beside it (``results.parquet`` -> ``results.nc``)."""
    return source.with_suffix(f".{fmt}")


def read_source(source: Path) -> tuple[Any, str, dict[str, Any]]:
    """What ``source`` holds: ``(data, kind, meta)`` with ``kind`` ``table`` (a DataFrame of a
    results directory) or ``trajectories`` (an xarray Dataset of a ``.zarr`` store), and its
    metadata (study id, provenance).

    Raises
    ------
    FileNotFoundError
        If ``source`` does not exist.
    ValueError
        If it is neither a study's results directory nor a trajectory store (one line).
    """
    if not source.exists():
        raise FileNotFoundError(f"{source}: no such file or directory")
    if source.suffix == ".zarr" or (source / ".zgroup").exists():
        ds = read_trajectories(source)
        return ds, "trajectories", {"study_id": ds.attrs.get("auvsmc_study_id", "")}
    if not source.is_dir():
        raise InputError(
            f"{source}: not a study's results directory nor a trajectory store (.zarr); "
            "a single run's file converts with SimulationResult.save or `auvsmc run --out`"
        )
    manifest = ResultStore(source).manifest()  # StudyMismatchError (a ValueError): one line
    meta = {
        "study_id": manifest["study_id"],
        "total_runs": manifest["total_runs"],
        "complete": manifest["complete"],
        "provenance": json.dumps(manifest.get("provenance", {}), default=str),
    }
    return read_results(source), "table", meta


def _table_dataset(frame: pd.DataFrame, meta: dict[str, Any]) -> Any:
    import xarray as xr

    ds = xr.Dataset.from_dataframe(frame.set_index("run"))
    ds.attrs.update({k: (str(v) if isinstance(v, bool) else v) for k, v in meta.items()})
    return ds


def _mat_content(data: Any, kind: str, meta: dict[str, Any]) -> dict[str, Any]:
    """The variables of the MAT file and its struct ``meta``."""
    content: dict[str, Any] = {}
    info: dict[str, Any] = {k: (str(v) if isinstance(v, bool) else v) for k, v in meta.items()}
    if kind == "table":
        names = mat_names([str(c) for c in data.columns])
        for column, ident in names.items():
            values = data[column].to_numpy()
            if values.dtype == object or pd.api.types.is_string_dtype(data[column]):
                values = np.array(["" if v is None else str(v) for v in values], dtype=object)
            content[ident] = values
    else:
        names = mat_names([str(n) for n in (*data.coords, *data.data_vars)])
        units = {}
        for name, ident in names.items():
            values = data[name].values
            content[ident] = values.astype(object) if values.dtype.kind in "UO" else values
            units[ident] = data[name].attrs.get("units", "")
        info["units"] = units
        info["dims"] = {names[n]: ",".join(map(str, data[n].dims)) for n in data.data_vars}
    info["names"] = {ident: name for name, ident in names.items()}
    content["meta"] = info
    return content


def export(
    source: str | Path, fmt: str, out: str | Path | None = None, force: bool = False
) -> Path:
    """Convert a study's results table or trajectory store to ``fmt``.

    Parameters
    ----------
    source : path
        A results directory (``auvsmc montecarlo/sweep --out``) or a trajectory store.
    fmt : str
        ``nc``, ``mat`` or ``csv``.
    out : path, optional
        The file to write; default: :func:`default_output`.
    force : bool
        Overwrite an existing ``out``.

    Returns
    -------
    Path
        The file written.
    """
    if fmt not in EXPORT_FORMATS:
        raise InputError(f"format: must be one of {', '.join(EXPORT_FORMATS)}, got {fmt!r}")
    source = Path(source)
    target = Path(out) if out is not None else default_output(source, fmt)
    if target.resolve() == source.resolve():
        raise InputError(f"out: {target} is the source itself; give another path")
    check_new(target, force)
    data, kind, meta = read_source(source)
    if fmt == "nc":
        try:
            import netCDF4  # noqa: F401  (the engine)
        except ImportError:
            raise ImportError(
                "writing .nc needs the netCDF4 package: pip install 'auvsmc[netcdf]'"
            ) from None
        ds = _table_dataset(data, meta) if kind == "table" else data
        return write_atomic(target, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))
    if fmt == "mat":
        from scipy.io import savemat

        content = _mat_content(data, kind, meta)

        def write(tmp: Path) -> None:
            with tmp.open("wb") as fh:
                savemat(fh, content, oned_as="column", long_field_names=True)

        return write_atomic(target, write)
    frame = data if kind == "table" else data.to_dataframe().reset_index()
    return write_atomic(target, lambda tmp: frame.to_csv(tmp, index=False, float_format="%.17g"))
