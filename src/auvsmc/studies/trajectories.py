"""Full signals of selected runs of a study: one Zarr store (format 2).

While a study runs, each chunk's runs go to a group ``part-*`` of their own, written to a
temporary directory and renamed (whole or not at all; a resumed study adds groups), with
dimensions ``(run, step)``. When the study ends, :meth:`TrajectoryStore.consolidate` writes
the whole as the store's root dataset, the layout users read with ``xr.open_zarr(store)``
(:func:`trajectory_dataset`): dimensions ``(controller, sample, t)`` (and ``point`` first
for a study of several grid points), ``controller``, ``sample`` and ``t`` as coordinates,
``t`` 1-D (``step`` and a ``(point, step)`` time where grid points differ in ``ts``), a
``units`` and ``long_name`` per signal, and ``run``, ``noise_seed`` and ``status`` per
trajectory. :func:`read_trajectories` builds the same dataset from the parts, so a store of
an interrupted study, or one written before the root dataset existed, reads the same way.

A store belongs to one study, as its results directory does: its root group records the
study's id (:data:`STUDY_ATTR`), a study continues (``--resume``) only its own store, and
one process writes it at a time (:func:`auvsmc.io.exclusive_writer`, held by the runner).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auvsmc.errors import InputError
from auvsmc.io import WRITER_LOCK, OutputExistsError, apply_umask
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.sim.labels import signal_attrs
from auvsmc.sim.result import SimulationResult

__all__ = [
    "STUDY_ATTR",
    "TRAJECTORY_SIGNALS",
    "TrajectoryStore",
    "read_trajectories",
    "trajectory_dataset",
    "trajectory_signals",
]

#: Attribute of the store's root group: the id of the study whose trajectories it holds.
STUDY_ATTR = "auvsmc_study_id"
#: Files of the writer lock (:func:`auvsmc.io.exclusive_writer`) kept in the store.
_LOCK_FILES = (WRITER_LOCK, "_writer.json")


def trajectory_signals(spec: ModelSpec = PAPER_SPEC) -> tuple[str, ...]:
    """Signals stored for a trajectory of a family (SPEC §5), besides the controllers' own
    states and ``t``: the spec's signals without the actuator positions and flags."""
    skip = {"t", *spec.positions, *(spec.saturated(name) for name in spec.inputs)}
    return tuple(name for name in spec.signal_names() if name not in skip)


#: The paper family's trajectory signals.
TRAJECTORY_SIGNALS = trajectory_signals()


def _holds_nothing(path: Path) -> bool:
    """A directory with nothing but a (stale) writer lock: what a refused start leaves."""
    return path.is_dir() and all(p.name in _LOCK_FILES for p in path.iterdir())


def _owner(path: Path) -> str | None:
    """The study id recorded by a store's root group, or ``None``."""
    try:
        attrs = json.loads((path / ".zattrs").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    owner = attrs.get(STUDY_ATTR) if isinstance(attrs, dict) else None
    return owner if isinstance(owner, str) else None


def check_store_path(path: Path, resume: bool, force: bool, study_id: str | None = None) -> None:
    """Check a trajectory store path before anything is written.

    Raises
    ------
    ValueError
        Not a ``.zarr`` path, ``force`` on something that is not a Zarr store, or ``resume``
        on the store of another study (``study_id`` is this study's).
    OutputExistsError
        It exists and neither ``resume`` nor ``force`` is given.
    """
    if path.suffix != ".zarr":
        raise InputError(f"trajectories: the store must be a .zarr path, got {str(path)!r}")
    if not path.exists() or _holds_nothing(path):
        return
    is_store = not path.is_symlink() and path.is_dir() and (path / ".zgroup").exists()
    if resume:
        owner = _owner(path) if is_store else None
        if study_id is not None and owner != study_id:
            whose = f"of another study (id {owner})" if owner else "of no study that auvsmc knows"
            raise InputError(
                f"trajectories: {path} holds the trajectories {whose}, not of this one "
                f"({study_id}); give this study's store, or --force to replace it"
            )
        return
    if not force:
        raise OutputExistsError(f"{path} exists; use --resume or --force")
    if not is_store:
        raise InputError(f"trajectories: {path} is not a Zarr store; --force replaces only one")


class TrajectoryStore:
    """Full signals of selected runs, one Zarr store (format 2) with a group per chunk.

    Variables have dimensions ``(run, step)``; ``t`` is one of them, so that grid points of
    different ``ts`` or duration share the store. Steps after a failure, or after the end of a
    shorter run, are NaN.
    """

    def __init__(self, path: str | Path, variables: Sequence[str], steps: int) -> None:
        self.path = Path(path)
        self.variables = tuple(variables)
        self.steps = steps

    def open(self, replace: bool = False, study_id: str | None = None) -> TrajectoryStore:
        """Create (or, with ``replace``, empty) the store, recording ``study_id`` as its
        owner; the writer lock's files are kept."""
        import zarr

        if replace and self.path.is_dir():
            for entry in self.path.iterdir():
                if entry.name in _LOCK_FILES:
                    continue
                if entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry)
                else:
                    entry.unlink()
        group = zarr.open_group(str(self.path), mode="a", zarr_format=2)
        if study_id is not None:
            group.attrs[STUDY_ATTR] = study_id
        return self

    def runs(self) -> set[int]:
        """Ids of the runs stored."""
        import xarray as xr

        out: set[int] = set()
        for group in sorted(self.path.glob("part-*")):
            ds = xr.open_zarr(group, consolidated=False)
            out.update(int(r) for r in ds["run"].values)
        return out

    def consolidate(self) -> None:
        """Write the trajectories of every chunk group as the store's root dataset
        (:func:`trajectory_dataset`), replacing the previous one: what ``xr.open_zarr`` of
        the store reads. A crash here leaves the groups, from which it is made again."""
        ds = trajectory_dataset(_parts(self.path), _owner(self.path))
        for entry in self.path.iterdir():
            if entry.is_dir() and (entry / ".zarray").exists():  # a root array, not a part
                shutil.rmtree(entry)
        with warnings.catch_warnings():
            # zarr names the writer lock's files, which are not Zarr objects, while it lists
            # the store to consolidate its metadata.
            warnings.simplefilter("ignore", UserWarning)
            # Consolidated metadata: xr.open_zarr(store) reads the root without listing it.
            ds.to_zarr(self.path, mode="a", consolidated=True, zarr_format=2)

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
        apply_umask(tmp, directory=True)
        try:
            ds.to_zarr(tmp / "group", mode="w", consolidated=False, zarr_format=2)
            if target.exists():  # a chunk rerun after a crash between the two writes
                shutil.rmtree(target)
            os.replace(tmp / "group", target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def _parts(path: Path) -> Any:
    """Every chunk group of a store as one dataset of dimensions ``(run, step)``, by run."""
    import xarray as xr

    groups = sorted(path.glob("part-*"))
    if not groups:
        raise FileNotFoundError(f"{path}: no stored trajectories")
    parts = [xr.open_zarr(g, consolidated=False).load() for g in groups]
    combined = xr.concat(parts, dim="run") if len(parts) > 1 else parts[0]
    return combined.sortby("run")


def _time_axis(t: np.ndarray) -> np.ndarray | None:
    """The one time axis of rows ``t`` (NaN after each row's end), or ``None`` if two rows
    disagree where both have samples (grid points of different ``ts``)."""
    lengths = np.isfinite(t).sum(axis=1)
    axis = t[int(np.argmax(lengths))]
    for row, m in zip(t, lengths, strict=True):
        if not np.array_equal(row[:m], axis[:m]):
            return None
    return axis[: int(lengths.max())]


def trajectory_dataset(parts: Any, study_id: str | None = None) -> Any:
    """The user's layout (module docstring) of the ``(run, step)`` dataset of the parts."""
    import pandas as pd
    import xarray as xr

    runs = parts["run"].values.astype(np.int64)
    controllers = list(pd.unique(parts["controller"].values.astype(str)))
    samples = np.unique(parts["sample"].values.astype(np.int64))
    points = np.unique(parts["point"].values.astype(np.int64))
    index = (
        np.searchsorted(points, parts["point"].values),
        np.array([controllers.index(c) for c in parts["controller"].values.astype(str)]),
        np.searchsorted(samples, parts["sample"].values),
    )
    t_all = parts["t"].values
    axis = _time_axis(t_all)
    steps = t_all.shape[1] if axis is None else axis.size
    shape = (points.size, len(controllers), samples.size)
    time_dim = "step" if axis is None else "t"
    dims = ("point", "controller", "sample")
    data: dict[str, Any] = {}
    signals = [n for n in parts.data_vars if parts[n].dims == ("run", "step") and n != "t"]
    order = {name: i for i, name in enumerate(TRAJECTORY_SIGNALS)}
    for name in sorted(signals, key=lambda n: (order.get(n, len(order)), n)):
        values = np.full((*shape, steps), np.nan)
        values[index] = parts[name].values[:, :steps]
        data[name] = xr.Variable((*dims, time_dim), values, attrs=signal_attrs(name))
    per_run = {"run": -1, "noise_seed": -1, "status": ""}
    for name, missing in per_run.items():
        source = parts[name].values if name != "run" else runs
        values = np.full(shape, missing, dtype=object if name == "status" else np.int64)
        values[index] = source
        data[name] = xr.Variable(dims, values.astype(str) if name == "status" else values)
    coords: dict[str, Any] = {"point": points, "controller": controllers, "sample": samples}
    if axis is None:
        t_point = np.full((points.size, steps), np.nan)
        t_point[index[0]] = t_all
        coords["t"] = xr.Variable(("point", "step"), t_point, attrs=signal_attrs("t"))
    else:
        coords["t"] = xr.Variable(("t",), axis, attrs=signal_attrs("t"))
    ds = xr.Dataset(data, coords=coords)
    ds["sample"].attrs["long_name"] = "sample of the study (its drawn values)"
    ds["point"].attrs["long_name"] = "grid point of the study"
    if study_id is not None:
        ds.attrs[STUDY_ATTR] = study_id
    return ds.squeeze("point") if points.size == 1 and axis is not None else ds


def read_trajectories(path: str | Path) -> Any:
    """The trajectories of a study as one :class:`xarray.Dataset` in the layout of the module
    docstring, built from the store's chunk groups (a store written by an earlier auvsmc,
    or by an interrupted study, reads the same way)."""
    return trajectory_dataset(_parts(Path(path)), _owner(Path(path)))
