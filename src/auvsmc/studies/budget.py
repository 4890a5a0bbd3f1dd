"""What a study will take, in memory and on disk, checked before anything is created.

A study streams its runs (lazy chunks, one part file per chunk), so running it takes little
memory whatever its size; but its results are one table that ``montecarlo``, ``report`` and
:func:`~auvsmc.studies.storage.read_results` hold in memory whole, and its parts and kept
trajectories fill a disk. :func:`check_budget` estimates both from the study's schema
(table rows x bytes per row; trajectories x samples x signals x 8 bytes) and refuses a study
that the memory or the disk cannot hold, with the estimate in the message, before a file is
written. The limits default to the memory available now and the free space of the output's
file system; ``--max-memory``/``--max-disk`` (:func:`parse_size`) set them.
"""

from __future__ import annotations

import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from auvsmc.errors import BudgetError, InputError
from auvsmc.studies.definition import StudyDefinition

__all__ = ["BudgetError", "Estimate", "available_memory", "check_budget", "parse_size"]

#: Bytes assumed per value of a text column (a run's message is usually shorter).
_TEXT_BYTES = 64
#: Bytes per number in the table and in a trajectory (float64, int64).
_NUMBER_BYTES = 8
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


def parse_size(text: str, option: str) -> int:
    """A size such as ``512M``, ``8G``, ``1.5GB`` or ``1000`` (bytes), in bytes.

    Examples
    --------
    >>> parse_size("8G", "--max-memory")
    8589934592
    >>> parse_size("1.5 kb", "--max-disk")
    1536
    """
    match = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*([KMGT]?)(?:I?B)?\s*", text, re.IGNORECASE)
    if match is None:
        raise InputError(f"{option}: a size such as 512M, 8G or 1000 (bytes), got {text!r}")
    value = float(match.group(1)) * _UNITS[match.group(2).upper()]
    if not 1 <= value < 2**63:
        raise InputError(f"{option}: must be in 1 byte .. 8 EB (2**63 bytes), got {text!r}")
    return int(value)


def _size(n: float) -> str:
    """``n`` bytes as a short text (``1.2 GB``)."""
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if n < 1024 or unit == "TB":
            return f"{n:,.0f} {unit}" if unit == "B" else f"{n:,.1f} {unit}"
        n /= 1024
    raise AssertionError  # pragma: no cover


@dataclass(frozen=True)
class Estimate:
    """The size of a study's outputs: its table and its kept trajectories."""

    rows: int
    row_bytes: int
    trajectories: int = 0
    steps: int = 0
    signals: int = 0
    #: Runs per chunk: a worker holds a chunk's kept trajectories in memory.
    chunk_size: int = 1

    @classmethod
    def of(cls, definition: StudyDefinition, rows: int, **trajectories: int) -> Estimate:
        """The estimate for ``rows`` rows of ``definition``'s schema (8 bytes a number,
        :data:`_TEXT_BYTES` a text value)."""
        schema = definition.schema()
        row = sum(_TEXT_BYTES if pa.types.is_string(f.type) else _NUMBER_BYTES for f in schema)
        return cls(rows, row, **trajectories)

    @property
    def table_bytes(self) -> int:
        return self.rows * self.row_bytes

    @property
    def trajectory_bytes(self) -> int:
        """Two copies: the chunk groups and the root dataset written when the study ends
        (:meth:`auvsmc.studies.trajectories.TrajectoryStore.consolidate`)."""
        return 2 * self.trajectories * self.steps * self.signals * _NUMBER_BYTES

    @property
    def memory_bytes(self) -> int:
        """The table in memory (Arrow and pandas: twice its size), and a chunk's kept
        trajectories."""
        chunk = min(self.trajectories, self.chunk_size) * self.steps * self.signals
        return 2 * self.table_bytes + 2 * chunk * _NUMBER_BYTES

    def table_text(self) -> str:
        return f"{self.rows:,} rows x {self.row_bytes} bytes per row = {_size(self.table_bytes)}"

    def trajectory_text(self) -> str:
        return (
            f"{self.trajectories:,} trajectories x {self.steps:,} samples x {self.signals} "
            f"signals x {_NUMBER_BYTES} bytes x 2 (chunk groups and root dataset) = "
            f"{_size(self.trajectory_bytes)}"
        )


def available_memory() -> int | None:
    """Bytes of memory available now (Linux ``MemAvailable``, else the physical memory), or
    ``None`` if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return None


def _free_disk(path: Path) -> int | None:
    """Free bytes on the file system that would hold ``path`` (its nearest existing parent)."""
    try:
        return shutil.disk_usage(_existing(path)).free
    except OSError:
        return None


def _stored_bytes(path: Path | None) -> int:
    """Bytes already in a directory (the parts or groups a resumed study keeps)."""
    if path is None or not path.is_dir() or path.is_symlink():
        return 0
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file() and not p.is_symlink())


def check_budget(
    estimate: Estimate,
    out: Path,
    store: Path | None = None,
    *,
    max_memory: int | None = None,
    max_disk: int | None = None,
) -> None:
    """Refuse a study whose outputs the memory or the disk cannot hold.

    Parameters
    ----------
    estimate : Estimate
        The study's table and trajectories.
    out, store : path
        Its results directory and trajectory store (what they hold already is not counted
        again: a resumed study only adds the rest).
    max_memory, max_disk : int, optional
        Limits in bytes; default the memory available now, and the free space of each
        output's file system.

    Raises
    ------
    BudgetError
        With the estimate and the limit it exceeds.
    """
    memory = max_memory if max_memory is not None else available_memory()
    how = "--max-memory" if max_memory is not None else "the memory available; --max-memory"
    if memory is not None and estimate.memory_bytes > memory:
        raise BudgetError(
            f"the study is too large for the memory: its table of {estimate.table_text()} is "
            f"held in memory whole (about {_size(estimate.memory_bytes)}), over "
            f"{_size(memory)} ({how} sets the limit); give fewer --runs or grid points"
        )
    needs = [(out, max(0, estimate.table_bytes - _stored_bytes(out)), estimate.table_text())]
    if store is not None and estimate.trajectories:
        need = max(0, estimate.trajectory_bytes - _stored_bytes(store))
        needs.append((store, need, estimate.trajectory_text()))
    if max_disk is not None:  # one limit for every output
        total = sum(need for _, need, _ in needs)
        if total > max_disk:
            raise BudgetError(
                f"the study is too large for the disk: {_what(needs)}; {_size(total)} in all, over "
                f"{_size(max_disk)} (--max-disk); give fewer --runs, grid points or "
                "--trajectories"
            )
        return
    by_disk: dict[int, list[tuple[Path, int, str]]] = {}
    for item in needs:
        by_disk.setdefault(_device(item[0]), []).append(item)
    for group in by_disk.values():
        total, free = sum(need for _, need, _ in group), _free_disk(group[0][0])
        if free is not None and total > free:
            raise BudgetError(
                f"the study is too large for the disk: {_what(group)}; {_size(total)} in all, over "
                f"the {_size(free)} free on the disk of {group[0][0]}; give fewer --runs, grid "
                "points or --trajectories"
            )


def _what(needs: list[tuple[Path, int, str]]) -> str:
    return " and ".join(f"{path} would take {text}" for path, _, text in needs)


def _existing(path: Path) -> Path:
    """``path``, or its nearest parent that exists."""
    path = path.absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _device(path: Path) -> int:
    try:
        return _existing(path).stat().st_dev
    except OSError:
        return -1
