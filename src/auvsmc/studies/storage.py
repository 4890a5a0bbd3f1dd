"""Where a study's results live, so that nothing finished is ever lost.

Results are a Parquet *dataset*: a directory (``RESULTS.parquet/``) with one file per finished
chunk of runs, each written to a temporary name and renamed (a chunk is on disk whole or not at
all), and ``_study.json``, the study's definition. ``pandas.read_parquet`` reads the directory
as one table; :func:`read_results` also orders it by run. An interrupted study leaves a
readable dataset, and a resumed one recomputes exactly the runs without a file.

Trajectories of selected runs go to one Zarr store (format 2), a group per chunk written the
same way; :func:`read_trajectories` returns them as one :class:`xarray.Dataset`.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from auvsmc.io import OutputExistsError
from auvsmc.sim.result import SimulationResult

__all__ = [
    "ResultStore",
    "StudyMismatchError",
    "TrajectoryStore",
    "read_results",
    "read_trajectories",
]

MANIFEST = "_study.json"
FORMAT = "auvsmc-study/1"


class StudyMismatchError(ValueError):
    """``--resume`` on results of a different study."""


def _differences(old: Mapping[str, Any], new: Mapping[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key}: {json.dumps(a)} in the results, {json.dumps(b)} now")
    return out


class ResultStore:
    """A study's results directory: its manifest and one Parquet file per finished chunk."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    @property
    def manifest_path(self) -> Path:
        return self.path / MANIFEST

    def manifest(self) -> dict[str, Any]:
        """The stored manifest (definition, total runs, status)."""
        try:
            data: dict[str, Any] = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise StudyMismatchError(
                f"{self.path}: not the results of an auvsmc study ({exc})"
            ) from None
        if data.get("format") != FORMAT:
            raise StudyMismatchError(f"{self.path}: unknown results format {data.get('format')!r}")
        return data

    def _write_manifest(self, data: Mapping[str, Any]) -> None:
        fd, tmp = tempfile.mkstemp(dir=self.path, prefix=".manifest.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(data, handle, indent=2, sort_keys=True)
        os.replace(tmp, self.manifest_path)

    @classmethod
    def create(
        cls,
        path: str | Path,
        definition: Mapping[str, Any],
        total: int,
        columns: Sequence[str],
        force: bool = False,
    ) -> ResultStore:
        """A new, empty results directory (an existing one only with ``force``)."""
        store = cls(path)
        if store.path.exists():
            if not force:
                raise OutputExistsError(
                    f"{store.path} exists; use --resume to continue that "
                    "study or --force to start again"
                )
            if (
                store.path.is_dir()
                and not store.manifest_path.exists()
                and any(store.path.iterdir())
            ):
                raise OutputExistsError(
                    f"{store.path} is a directory that holds no study; not removing it"
                )
            if store.path.is_dir():
                shutil.rmtree(store.path)
            else:
                store.path.unlink()
        store.path.mkdir(parents=True)
        store._write_manifest(
            {
                "format": FORMAT,
                "definition": definition,
                "total_runs": total,
                "columns": list(columns),
            }
        )
        return store

    @classmethod
    def resume(cls, path: str | Path, definition: Mapping[str, Any], total: int) -> ResultStore:
        """An existing results directory of the same study (its run count may grow)."""
        store = cls(path)
        if not store.path.is_dir():
            raise StudyMismatchError(
                f"{store.path}: no results to resume (start the study without --resume)"
            )
        data = store.manifest()
        stored = json.loads(json.dumps(data["definition"]))
        current = json.loads(json.dumps(definition))
        differences = _differences(stored, current)
        if differences:
            raise StudyMismatchError(
                f"{store.path} holds a different study; --resume continues only the same one:\n"
                + "\n".join(f"  {line}" for line in differences)
            )
        if data.get("total_runs") != total:
            store._write_manifest({**data, "total_runs": total})
        return store

    def parts(self) -> list[Path]:
        return sorted(self.path.glob("part-*.parquet"))

    def done(self) -> set[int]:
        """Ids of the runs on disk."""
        runs: set[int] = set()
        for part in self.parts():
            runs.update(pq.read_table(part, columns=["run"]).column("run").to_pylist())
        return runs

    def append(self, rows: Sequence[Mapping[str, Any]], schema: pa.Schema) -> Path:
        """Write one finished chunk (atomically: whole or not at all)."""
        table = pa.Table.from_pylist(list(rows), schema=schema)
        runs = table.column("run")
        first, last = pa.compute.min(runs).as_py(), pa.compute.max(runs).as_py()
        target = self.path / f"part-{first:012d}-{last:012d}.parquet"
        fd, tmp = tempfile.mkstemp(dir=self.path, prefix=".part.", suffix=".tmp")
        os.close(fd)
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, target)
        finally:
            Path(tmp).unlink(missing_ok=True)
        return target


def read_results(path: str | Path) -> pd.DataFrame:
    """A study's results as one table, one row per finished run, ordered by ``run``.

    Works on a finished, interrupted or running study (it reads the chunks on disk).
    """
    store = ResultStore(path)
    manifest = store.manifest()
    parts = store.parts()
    if not parts:
        return pd.DataFrame(columns=manifest.get("columns", ["run"]))
    table = pa.concat_tables([pq.read_table(p) for p in parts])
    frame = table.to_pandas()
    return frame.sort_values("run", kind="stable").reset_index(drop=True)


class TrajectoryStore:
    """Full signals of selected runs, one Zarr store (format 2) with a group per chunk.

    Variables have dimensions ``(run, step)``; ``t`` is a variable too, so that grid points of
    different ``ts`` or duration share the store. Steps after a failure, or after the end of a
    shorter run, are NaN.
    """

    def __init__(self, path: str | Path, variables: Sequence[str], steps: int) -> None:
        self.path = Path(path)
        self.variables = tuple(variables)
        self.steps = steps

    def open(self) -> TrajectoryStore:
        import zarr

        zarr.open_group(str(self.path), mode="a", zarr_format=2)
        return self

    def runs(self) -> set[int]:
        """Ids of the runs stored."""
        import xarray as xr

        out: set[int] = set()
        for group in sorted(self.path.glob("part-*")):
            ds = xr.open_zarr(group, consolidated=False)
            out.update(int(r) for r in ds["run"].values)
        return out

    def write(self, entries: Sequence[tuple[Mapping[str, Any], SimulationResult]]) -> None:
        """Store ``(row, result)`` pairs of one chunk (the row gives run, point, sample,
        controller and status)."""
        import xarray as xr

        if not entries:
            return
        n = len(entries)
        data = {name: np.full((n, self.steps), np.nan) for name in ("t", *self.variables)}
        for i, (_, res) in enumerate(entries):
            m = min(len(res), self.steps)
            for name, values in data.items():
                if name in res.signals:
                    values[i, :m] = res.signals[name][:m]
        rows = [row for row, _ in entries]
        ds = xr.Dataset(
            {name: (("run", "step"), values) for name, values in data.items()},
            coords={"run": [int(r["run"]) for r in rows]},
        )
        for key in ("point", "sample", "noise_seed"):
            ds[key] = ("run", np.array([int(r[key]) for r in rows], dtype=np.int64))
        for key in ("controller", "status"):
            ds[key] = ("run", np.array([str(r[key]) for r in rows]))
        first = int(rows[0]["run"])
        target = self.path / f"part-{first:012d}"
        tmp = Path(tempfile.mkdtemp(dir=self.path.parent, prefix=f".{self.path.name}."))
        try:
            ds.to_zarr(tmp / "group", mode="w", consolidated=False, zarr_format=2)
            if target.exists():  # a chunk rerun after a crash between the two writes
                shutil.rmtree(target)
            os.replace(tmp / "group", target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def read_trajectories(path: str | Path) -> Any:
    """The trajectories of a study as one :class:`xarray.Dataset` with dimensions
    ``(run, step)``, ordered by run."""
    import xarray as xr

    groups = sorted(Path(path).glob("part-*"))
    if not groups:
        raise FileNotFoundError(f"{path}: no stored trajectories")
    parts = [xr.open_zarr(g, consolidated=False).load() for g in groups]
    combined = xr.concat(parts, dim="run") if len(parts) > 1 else parts[0]
    return combined.sortby("run")
