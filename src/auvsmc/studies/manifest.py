"""The manifest of a study's results (``_study.json``), read back only once it is checked.

The manifest says which study a results directory holds: its definition
(:class:`~auvsmc.studies.definition.StudyDefinition`), id, number of runs, columns, whether it
is complete, and the provenance of the command. It is a file a user can edit, so every field
is validated (:class:`Manifest`, with the definition's own models) and the fields are checked
against each other before anything trusts it: the id is the definition's hash, the columns
are its schema's, and the number of runs is a whole number of samples of its grid, at most
:data:`MAX_SAMPLES` of them (a ``total_runs`` of 10**12 would otherwise be believed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, StrictStr, ValidationError

from auvsmc.errors import ManifestError
from auvsmc.studies.definition import DefinitionError, StudyDefinition

__all__ = ["FORMAT", "MAX_SAMPLES", "Manifest", "ManifestError", "checked_manifest"]

#: The results format this version writes and reads.
FORMAT = "auvsmc-study/2"
#: Most Monte Carlo samples per grid point (the bound of ``[study] runs``).
MAX_SAMPLES = 100_000_000


class Manifest(BaseModel):
    """The fields of ``_study.json`` (unknown extra fields are kept, not read)."""

    model_config = ConfigDict(extra="allow")

    format: Literal["auvsmc-study/2"]
    definition: dict[StrictStr, Any]
    study_id: StrictStr
    total_runs: StrictInt = Field(ge=1)
    columns: list[StrictStr]
    complete: StrictBool
    provenance: dict[StrictStr, Any] = Field(default_factory=dict)


def checked_manifest(path: Path, data: Any) -> tuple[Manifest, StudyDefinition]:
    """The validated manifest ``data`` read from ``path`` and its definition.

    Raises
    ------
    ManifestError
        Naming ``path`` and the first field that is wrong.
    """
    try:
        manifest = Manifest.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "manifest"
        message = "missing" if first["type"] == "missing" else first["msg"]
        raise ManifestError(f"{path}: {where}: {message}") from None
    try:
        definition = StudyDefinition.from_json(manifest.definition)
    except DefinitionError as exc:
        raise ManifestError(f"{path}: {exc}") from None
    if manifest.study_id != definition.study_id:
        raise ManifestError(
            f"{path}: study_id: {manifest.study_id!r} is not the id of its definition "
            f"({definition.study_id}); the manifest was edited"
        )
    if manifest.columns != definition.schema().names:
        raise ManifestError(f"{path}: columns: not the columns of its definition")
    # The grid's size from its axes: a manifest's grid is not built before it is checked.
    per_sample = math.prod(len(a.values) for a in definition.axes) * len(definition.labels)
    samples, rest = divmod(manifest.total_runs, per_sample)
    if rest or samples > MAX_SAMPLES:
        raise ManifestError(
            f"{path}: total_runs: must be a multiple of the {per_sample:,} runs of a sample "
            f"(grid points x controllers), at most {MAX_SAMPLES:,} samples; got "
            f"{manifest.total_runs:,}"
        )
    return manifest, definition
