"""Part files of a study's results: one Parquet file per finished chunk, self-describing and
checked.

Each part records, in its Parquet metadata, the id of the study it belongs to (the hash of the
definition, :attr:`auvsmc.studies.definition.StudyDefinition.study_id`), the ids of its runs,
a checksum of its values and the provenance of the command that wrote it. :func:`check_parts`
reads every part of a results directory and sorts them into good ones and corrupt ones
(unreadable, truncated, checksum wrong, run record unreadable), and refuses a part of another
study, a part with no record or no checksum, an entry named like a part that is not a regular
file, or two parts holding the same run, naming the files.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from auvsmc.errors import PartError
from auvsmc.io import atomic_path

__all__ = [
    "PartError",
    "PartsCheck",
    "check_parts",
    "checksum",
    "part_files",
    "part_study_id",
    "recorded_run_count",
    "write_part",
]

_STUDY_ID = b"auvsmc.study_id"
_RUNS = b"auvsmc.runs"
_CHECKSUM = b"auvsmc.checksum"
_PROVENANCE = b"auvsmc.provenance"
#: Suffix of a corrupt part moved aside (kept for inspection, never read).
CORRUPT_SUFFIX = ".corrupt"


def part_files(directory: Path) -> list[Path]:
    """The part files of a results directory, by name."""
    return sorted(directory.glob("part-*.parquet"))


def checksum(table: pa.Table) -> str:
    """SHA-256 of a table's column names, null masks and values (independent of how the
    table is chunked or which file holds it)."""
    digest = hashlib.sha256()
    for name, column in zip(table.column_names, table.columns, strict=True):
        digest.update(name.encode() + b"\0")
        digest.update(np.asarray(column.is_null().to_numpy(zero_copy_only=False)).tobytes())
        if pa.types.is_string(column.type) or pa.types.is_large_string(column.type):
            text = "\x1f".join("" if v is None else v for v in column.to_pylist())
            digest.update(text.encode())
        else:
            values = column.fill_null(0).to_numpy(zero_copy_only=False)
            digest.update(np.ascontiguousarray(values).tobytes())
    return digest.hexdigest()


def write_part(
    directory: Path,
    rows: Sequence[Mapping[str, Any]],
    schema: pa.Schema,
    study_id: str,
    provenance: Mapping[str, Any] | None = None,
) -> Path:
    """Write one finished chunk (atomically: whole or not at all) with its record."""
    table = pa.Table.from_pylist(list(rows), schema=schema)
    runs = table.column("run").to_pylist()
    metadata = {
        _STUDY_ID: study_id.encode(),
        _RUNS: json.dumps(runs).encode(),
        _CHECKSUM: checksum(table).encode(),
    }
    if provenance is not None:
        metadata[_PROVENANCE] = json.dumps(provenance).encode()
    table = table.replace_schema_metadata(metadata)
    target = directory / f"part-{min(runs):012d}-{max(runs):012d}.parquet"
    with atomic_path(target) as tmp:
        pq.write_table(table, tmp)
    return target


@dataclass
class PartsCheck:
    """What :func:`check_parts` found: the good parts' tables and runs, and corrupt files."""

    tables: list[pa.Table] = field(default_factory=list)
    runs: set[int] = field(default_factory=set)
    corrupt: dict[Path, str] = field(default_factory=dict)


def part_study_id(path: Path) -> str | None:
    """The study id a part file records (read from its footer only), or ``None`` for a file
    that is not a readable part."""
    try:
        meta = pq.read_schema(path).metadata or {}
        return meta[_STUDY_ID].decode() if _STUDY_ID in meta else None
    except (OSError, pa.ArrowException, ValueError):
        return None


def recorded_run_count(directory: Path, study_id: str) -> int:
    """How many runs the parts of ``study_id`` in ``directory`` record, from their footers
    only (quick, for a message: the parts' values are not checked)."""
    count = 0
    for path in part_files(directory):
        if not path.is_file():  # a directory or a named pipe called like a part: not read
            continue
        try:
            meta = pq.read_schema(path).metadata or {}
        except (OSError, pa.ArrowException, ValueError):
            continue
        runs = _recorded_runs(meta) if meta.get(_STUDY_ID) == study_id.encode() else None
        count += len(runs or ())
    return count


def _first_line(exc: BaseException) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _read(path: Path) -> tuple[pa.Table | None, str]:
    """A part's table, or ``None`` and why it is corrupt.

    Raises
    ------
    PartError
        For a part with no checksum: without one its values cannot be trusted (a part whose
        checksum was removed and whose values were edited), and recomputing it would hide that.
    """
    if path.is_symlink() or not path.is_file():
        raise PartError(f"{path}: named like a part but not a regular file; remove it")
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException, ValueError) as exc:
        return None, f"unreadable ({_first_line(exc)})"
    meta = table.schema.metadata or {}
    if _CHECKSUM not in meta:
        raise PartError(
            f"{path}: a part without a checksum ({_CHECKSUM.decode()}); its values cannot be "
            "checked, so it is not read; remove it (--resume then recomputes its runs)"
        )
    if checksum(table.replace_schema_metadata()).encode() != meta[_CHECKSUM]:
        return None, "its values do not match its checksum"
    return table, ""


def _recorded_runs(meta: Mapping[bytes, bytes]) -> list[Any] | None:
    """The run ids a part records, or ``None`` if the record is not a JSON list."""
    try:
        runs = json.loads(meta[_RUNS])
    except ValueError:  # not JSON, or not UTF-8
        return None
    return runs if isinstance(runs, list) else None


def check_parts(directory: Path, study_id: str, total: int | None = None) -> PartsCheck:
    """Read and check every part of ``directory``.

    Raises
    ------
    PartError
        For a part of another study (or with no record), a part whose runs are not the ones
        it records or lie outside ``0 .. total-1``, or two parts with the same run; the
        message names the files.
    """
    found = PartsCheck()
    owner: dict[int, Path] = {}
    for path in part_files(directory):
        table, reason = _read(path)
        if table is None:
            found.corrupt[path] = reason
            continue
        meta = table.schema.metadata or {}
        if _STUDY_ID not in meta or _RUNS not in meta:
            raise PartError(f"{path}: not a part of an auvsmc study (no study record); remove it")
        if meta[_STUDY_ID] != study_id.encode():
            found_id = meta[_STUDY_ID].decode(errors="replace")
            raise PartError(
                f"{path}: a part of another study (id {found_id}, this study is {study_id}); "
                "remove it"
            )
        recorded = _recorded_runs(meta)
        if recorded is None:
            found.corrupt[path] = f"its run record ({_RUNS.decode()}) is not a list of runs"
            continue
        runs = table.column("run").to_pylist() if "run" in table.column_names else None
        if runs != recorded:
            found.corrupt[path] = "its runs are not the ones it records"
            continue
        outside = [r for r in runs if total is not None and not 0 <= r < total]
        if outside:
            raise PartError(
                f"{path}: holds run {outside[0]}, outside this study's 0..{(total or 0) - 1}"
            )
        for run in runs:
            if run in owner:
                raise PartError(
                    f"{path} and {owner[run]} both hold run {run} (a duplicated part?); "
                    "remove the copy"
                )
            owner[run] = path
        found.runs.update(runs)
        found.tables.append(table.replace_schema_metadata())
    return found


def move_aside(path: Path) -> Path:
    """Rename a corrupt part so that it is never read again (kept for inspection)."""
    target = path.with_name(path.name + CORRUPT_SUFFIX)
    n = 1
    while target.exists():
        target = path.with_name(f"{path.name}{CORRUPT_SUFFIX}.{n}")
        n += 1
    path.rename(target)
    return target
