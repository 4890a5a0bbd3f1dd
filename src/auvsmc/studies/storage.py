"""Where a study's results live, so that nothing finished is ever lost or mixed up.

Results are a Parquet *dataset*: a directory (``RESULTS.parquet/``) with one file per finished
chunk of runs (:mod:`auvsmc.studies.parts`: each written atomically and recording its study,
runs and checksum) and ``_study.json``, the manifest: the study's definition
(:class:`~auvsmc.studies.definition.StudyDefinition`), its id, total runs, whether it is
complete, and the provenance of the command. ``pandas.read_parquet`` reads the directory as
one table; :func:`read_results` also checks it (the study's own parts only, no run twice, none
missing from a complete study) and orders it by run.

One process writes a results directory at a time (:func:`auvsmc.io.exclusive_writer`, held by
:func:`auvsmc.studies.runner.run_study` for the whole run); ``--force`` replaces only a
directory that holds a study and nothing else, and keeps the lock file while it clears it.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from auvsmc.errors import StudyMismatchError
from auvsmc.io import WRITER_LOCK, OutputExistsError, write_atomic
from auvsmc.studies.definition import StudyDefinition, differences
from auvsmc.studies.manifest import FORMAT, Manifest, ManifestError, checked_manifest
from auvsmc.studies.parts import (
    CORRUPT_SUFFIX,
    PartError,
    check_parts,
    move_aside,
    part_study_id,
    recorded_run_count,
)

__all__ = [
    "MANIFEST",
    "ResultStore",
    "StudyMismatchError",
    "count_stored",
    "read_results",
    "stored_runs",
]

MANIFEST = "_study.json"
#: Formats that --force may replace (their manifest says they are a study's results).
_KNOWN_FORMATS = ("auvsmc-study/1", FORMAT)


#: Names of the files a study writes: parts (``part-<first run>-<last run>.parquet``), parts
#: moved aside as corrupt, and the temporaries of atomic writes (:func:`auvsmc.io.atomic_path`).
_PART_NAME = re.compile(r"part-\d{12}-\d{12}\.parquet")
_MOVED_NAME = re.compile(r"part-\d{12}-\d{12}\.parquet" + re.escape(CORRUPT_SUFFIX) + r"(\.\d+)?")
_TEMP_NAME = re.compile(r"\.(part-\d{12}-\d{12}\.parquet|_study\.json|_writer\.json)\.\w+\.tmp")
_LOCK_FILES = (WRITER_LOCK, "_writer.json")


def _is_own_file(entry: Path, study_id: object) -> bool:
    """Whether ``entry`` is a file the study ``study_id`` wrote in its results directory: a
    regular file (never a directory or a link) with the name of one, and, for a part, its
    footer recording that study. Anything else is the user's and is never removed."""
    if entry.is_symlink() or not entry.is_file():
        return False
    name = entry.name
    if (
        name in (MANIFEST, *_LOCK_FILES)
        or _MOVED_NAME.fullmatch(name)
        or _TEMP_NAME.fullmatch(name)
    ):
        return True
    return bool(_PART_NAME.fullmatch(name)) and part_study_id(entry) == study_id


class ResultStore:
    """A study's results directory: its manifest and one Parquet file per finished chunk."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    @property
    def manifest_path(self) -> Path:
        return self.path / MANIFEST

    def manifest(self) -> dict[str, Any]:
        """The stored manifest (format, definition, study id, total runs, status), validated
        (:func:`~auvsmc.studies.manifest.checked_manifest`)."""
        return self._checked()[0].model_dump()

    def definition(self) -> StudyDefinition:
        """The stored study definition (typed)."""
        return self._checked()[1]

    def _checked(self) -> tuple[Manifest, StudyDefinition]:
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise StudyMismatchError(
                f"{self.path}: not the results of an auvsmc study ({exc})"
            ) from None
        if not isinstance(data, dict) or data.get("format") not in _KNOWN_FORMATS:
            found = data.get("format") if isinstance(data, dict) else None
            raise StudyMismatchError(f"{self.path}: unknown results format {found!r}")
        if data["format"] != FORMAT:
            raise StudyMismatchError(
                f"{self.path}: results of an older auvsmc ({data['format']}); run the study "
                "again with --force"
            )
        try:
            return checked_manifest(self.manifest_path, data)
        except ManifestError as exc:
            raise StudyMismatchError(f"{exc}; not readable as a study's results") from None

    def write_manifest(self, data: Mapping[str, Any]) -> None:
        write_atomic(self.manifest_path, json.dumps(data, indent=2, sort_keys=True))

    # --- checks before anything is written ----------------------------------------------------

    @staticmethod
    def check_target(
        path: str | Path,
        definition: StudyDefinition,
        total: int,
        *,
        resume: bool = False,
        force: bool = False,
    ) -> None:
        """Check that ``path`` may receive this study, writing nothing.

        Raises
        ------
        OutputExistsError
            ``path`` exists and neither ``resume`` nor ``force`` is given.
        StudyMismatchError
            ``force`` on something that is not a study's results (a file, a symlink, a
            directory with other files), or ``resume`` on other results.
        """
        if not str(path).strip():
            raise StudyMismatchError("out: an empty name; give the results directory")
        path = Path(path)
        if path.is_symlink():
            raise StudyMismatchError(f"{path} is a symbolic link; give the directory itself")
        if resume:
            ResultStore(path)._check_resumable(definition, total)
            return
        if not path.exists() or (path.is_dir() and _holds_no_results(path)):
            return
        if not force:
            raise OutputExistsError(
                f"{path} exists; use --resume to continue that study or --force to start again"
            )
        ResultStore(path)._check_replaceable()

    def _check_replaceable(self) -> None:
        if not self.path.is_dir():
            raise StudyMismatchError(
                f"{self.path} is a file, not a study's results; --force replaces only results"
            )
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            data = None
        if not isinstance(data, dict) or data.get("format") not in _KNOWN_FORMATS:
            raise StudyMismatchError(
                f"{self.path} holds no study (no valid {MANIFEST}); --force replaces only a "
                "study's results, so nothing was removed"
            )
        study_id = data.get("study_id")
        others = sorted(p.name for p in self.path.iterdir() if not _is_own_file(p, study_id))
        if others:
            named = any(_PART_NAME.fullmatch(name) for name in others)
            hint = "; a part among them is not readable as this study's (--resume says why)"
            hint = hint if named else ""
            raise StudyMismatchError(
                f"{self.path} holds files that are not the study's ({', '.join(others[:5])}); "
                f"nothing was removed{hint}"
            )

    def _check_resumable(self, definition: StudyDefinition, total: int) -> None:
        if not self.path.is_dir():
            raise StudyMismatchError(
                f"{self.path}: no results to resume (start the study without --resume)"
            )
        data = self.manifest()
        changed = differences(data["definition"], json.loads(json.dumps(definition.to_json())))
        if changed:
            raise StudyMismatchError(
                f"{self.path} holds a different study; --resume continues only the same one:\n"
                + "\n".join(f"  {line}" for line in changed)
            )
        stored_total = int(data["total_runs"])
        if total < stored_total:
            raise StudyMismatchError(
                f"{self.path} holds a study of {stored_total:,} runs; --resume can keep or "
                f"grow it, not shrink it to {total:,} (give at least the same --runs)"
            )

    # --- writing (under the writer lock) ------------------------------------------------------

    def start(
        self,
        definition: StudyDefinition,
        total: int,
        provenance: Mapping[str, Any],
        *,
        resume: bool,
    ) -> None:
        """Write the manifest of a new (or replaced, or resumed) study; marks it incomplete."""
        if not resume:  # --force, checked under the lock: only the old study's own files
            old_id = self._stored_id()
            for entry in list(self.path.iterdir()):
                if entry.name not in _LOCK_FILES and _is_own_file(entry, old_id):
                    entry.unlink()
        data = {
            "format": FORMAT,
            "definition": definition.to_json(),
            "study_id": definition.study_id,
            "total_runs": total,
            "columns": definition.schema().names,
            "complete": False,
            "provenance": dict(provenance),
        }
        self.write_manifest(data)

    def _stored_id(self) -> object:
        """The study id the manifest records (not checked: --force replaces a damaged one)."""
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return data.get("study_id") if isinstance(data, dict) else None

    def finish(self) -> None:
        """Mark the study complete (every run stored)."""
        self.write_manifest({**self.manifest(), "complete": True})


def _holds_no_results(path: Path) -> bool:
    """A directory with nothing but a (stale) lock: what a refused first start leaves."""
    return all(p.name in (WRITER_LOCK, "_writer.json") for p in path.iterdir())


def read_results(path: str | Path) -> pd.DataFrame:
    """A study's results as one table, one row per finished run, ordered by ``run``.

    Works on a finished, interrupted or running study (it reads the chunks on disk).

    Raises
    ------
    StudyMismatchError
        For a part of another study, a duplicated or corrupt part (naming the file), or runs
        missing from a study marked complete.
    """
    store = ResultStore(path)
    manifest = store.manifest()
    definition = store.definition()
    total = int(manifest["total_runs"])
    try:
        found = check_parts(store.path, definition.study_id, total)
    except PartError as exc:
        raise StudyMismatchError(str(exc)) from None
    if found.corrupt:
        name, reason = next(iter(found.corrupt.items()))
        raise StudyMismatchError(
            f"{name}: corrupt part ({reason}); run the study again with --resume to recompute "
            "its runs"
        )
    if manifest.get("complete") and len(found.runs) != total:
        # Every stored run is in 0..total-1 (check_parts): the first missing one is found
        # without building the set of all runs.
        first = next(run for run in range(total) if run not in found.runs)
        raise StudyMismatchError(
            f"{store.path}: {total - len(found.runs):,} runs missing from a complete study "
            f"(run {first} first); a part was removed? rerun with --resume"
        )
    columns = manifest["columns"]
    if not found.tables:
        return pd.DataFrame(columns=columns)
    table = pa.concat_tables(found.tables)
    frame = table.to_pandas()
    return frame.sort_values("run", kind="stable").reset_index(drop=True)


def count_stored(path: str | Path) -> tuple[int, int] | None:
    """``(runs stored, runs of the study)`` in a results directory, from its manifest and its
    parts' footers (read only, nothing checked or moved), or ``None`` without a readable
    manifest. For messages after a failure: what is there, whatever failed."""
    store = ResultStore(path)
    try:
        manifest = store.manifest()
        return recorded_run_count(store.path, manifest["study_id"]), manifest["total_runs"]
    except (StudyMismatchError, OSError):
        return None


def stored_runs(
    store: ResultStore, definition: StudyDefinition, total: int
) -> tuple[set[int], list[str]]:
    """Ids of the runs on disk, after moving corrupt parts aside (their runs are recomputed),
    and a message per part moved.

    Raises
    ------
    StudyMismatchError
        For a foreign or duplicated part.
    """
    try:
        found = check_parts(store.path, definition.study_id, total)
    except PartError as exc:
        raise StudyMismatchError(str(exc)) from None
    messages = []
    for part, reason in found.corrupt.items():
        moved = move_aside(part)
        messages.append(
            f"{part}: corrupt part ({reason}); moved aside to {moved.name}, its runs are recomputed"
        )
    return found.runs, messages
