"""Full signals of selected runs of a study: one Zarr store (format 2), a group per chunk.

Each group is written to a temporary directory and renamed (whole or not at all);
:func:`read_trajectories` returns every group as one :class:`xarray.Dataset` with dimensions
``(run, step)`` and the time ``t`` as a (run, step) coordinate.

A store belongs to one study, as its results directory does: its root group records the
study's id (:data:`STUDY_ATTR`), a study continues (``--resume``) only its own store, and
one process writes it at a time (:func:`auvsmc.io.exclusive_writer`, held by the runner).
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

from auvsmc.errors import InputError
from auvsmc.io import WRITER_LOCK, OutputExistsError, apply_umask
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.sim.result import SimulationResult

__all__ = [
    "STUDY_ATTR",
    "TRAJECTORY_SIGNALS",
    "TrajectoryStore",
    "read_trajectories",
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


def read_trajectories(path: str | Path) -> Any:
    """The trajectories of a study as one :class:`xarray.Dataset` with dimensions
    ``(run, step)``, ordered by run, with ``t`` (time, s) as a coordinate."""
    import xarray as xr

    groups = sorted(Path(path).glob("part-*"))
    if not groups:
        raise FileNotFoundError(f"{path}: no stored trajectories")
    parts = [xr.open_zarr(g, consolidated=False).load() for g in groups]
    combined = xr.concat(parts, dim="run") if len(parts) > 1 else parts[0]
    return combined.sortby("run").set_coords("t")
