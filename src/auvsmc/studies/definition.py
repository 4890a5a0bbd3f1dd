"""The typed definition of a study: everything that decides a drawn value or a run.

A :class:`StudyDefinition` is built once from a scenario file (by
:class:`auvsmc.studies.plan.Study`) and shared by the plan, the runner, the storage and the
report: the storage writes it to ``_study.json`` (:meth:`StudyDefinition.to_json`) and reads it back
(:meth:`StudyDefinition.from_json`, the one place that parses it); the report takes the grid,
its labels and the distributions from it, never from the raw JSON.

Its :attr:`~StudyDefinition.study_id` is a hash of that JSON: the document (every scenario and
controller field), the controllers in order, the ``[uncertainty]`` entries *in draw order*
with their distributions, the seed, the grid axes and the metric settings. Two studies with the
same id draw the same values for every run.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import pyarrow as pa
from pydantic import BaseModel, ConfigDict, Field, StrictInt, StrictStr, ValidationError

from auvsmc.errors import DefinitionError
from auvsmc.files.distributions import Distribution
from auvsmc.files.fieldpaths import controller_label
from auvsmc.files.sections import SweepAxis, axis_values
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec, spec_of
from auvsmc.model.units import Vehicle, spec_view
from auvsmc.sim.metrics import MetricSettings, summary_columns

__all__ = [
    "KEY_COLUMNS",
    "DefinitionError",
    "StoredDefinition",
    "StudyDefinition",
    "differences",
]

#: Columns that identify a run, first in every row, with their Arrow types.
KEY_COLUMNS: dict[str, pa.DataType] = {
    "run": pa.int64(),
    "point": pa.int64(),
    "sample": pa.int64(),
    "controller": pa.string(),
    "noise_seed": pa.int64(),
}


class _StoredAxis(BaseModel):
    model_config = ConfigDict(extra="forbid")

    paths: list[StrictStr] = Field(min_length=1)
    values: list[Any] = Field(min_length=1)


class StoredDefinition(BaseModel):
    """The JSON form of a :class:`StudyDefinition` (what ``_study.json`` holds), checked
    field by field with the models the study itself uses (distributions, metric settings)."""

    model_config = ConfigDict(extra="forbid")

    document: dict[StrictStr, Any]
    controllers: list[tuple[StrictStr, StrictStr]] = Field(min_length=1)
    uncertainty: list[tuple[StrictStr, Distribution]]
    axes: list[_StoredAxis]
    metrics: MetricSettings
    seed: StrictInt = Field(ge=0)


@dataclass(frozen=True)
class StudyDefinition:
    """What decides every run of a study (``runs`` is not in it: a study may grow).

    Attributes
    ----------
    document : mapping
        The full scenario-file document (every scenario field, ``controllers.<label>.*``).
    controllers : tuple of (label, class name)
        The controllers run, in order.
    uncertainty : tuple of (path, Distribution)
        The drawn fields in draw order (the order changes every drawn value).
    axes : tuple of SweepAxis
        The grid axes (the first outermost).
    metrics : MetricSettings
        Metric windows and tolerances.
    seed : int
        The study seed.
    """

    document: Mapping[str, Any]
    controllers: tuple[tuple[str, str], ...]
    uncertainty: tuple[tuple[str, Any], ...]
    axes: tuple[SweepAxis, ...]
    metrics: MetricSettings
    seed: int

    # --- JSON ---------------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """The definition as JSON data (lists keep every order; keys may be sorted)."""
        return {
            "document": self.document,
            "controllers": [list(pair) for pair in self.controllers],
            "uncertainty": [[path, dist.model_dump()] for path, dist in self.uncertainty],
            "axes": [{"paths": list(a.paths), "values": list(a.values)} for a in self.axes],
            "metrics": self.metrics.model_dump(),
            "seed": self.seed,
        }

    @classmethod
    def from_json(cls, data: Any) -> StudyDefinition:
        """The definition stored by :meth:`to_json`.

        Raises
        ------
        DefinitionError
            Naming the missing or malformed field.
        """
        if not isinstance(data, Mapping):
            raise DefinitionError("definition: missing or not a table")
        missing = [k for k in StoredDefinition.model_fields if k not in data]
        if missing:
            raise DefinitionError(f"definition: missing {', '.join(missing)}")
        try:
            stored = StoredDefinition.model_validate(data)
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in ("definition", *first["loc"]))
            raise DefinitionError(f"{where}: malformed ({first['msg']})") from None
        return cls(
            document=stored.document,
            controllers=tuple(stored.controllers),
            uncertainty=tuple(stored.uncertainty),
            axes=tuple(SweepAxis(tuple(a.paths), tuple(a.values)) for a in stored.axes),
            metrics=stored.metrics,
            seed=stored.seed,
        )

    @cached_property
    def study_id(self) -> str:
        """A hash of the definition: equal ids draw equal values for every run."""
        text = json.dumps(self.to_json(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    # --- the grid -----------------------------------------------------------------------------

    @property
    def labels(self) -> tuple[str, ...]:
        """The controllers' labels, in order."""
        return tuple(label for label, _ in self.controllers)

    @cached_property
    def combos(self) -> tuple[tuple[Any, ...], ...]:
        """The axis values of every grid point (the first axis outermost)."""
        return tuple(itertools.product(*(axis.values for axis in self.axes)))

    @cached_property
    def points(self) -> tuple[dict[str, Any], ...]:
        """``{path: value}`` of every grid point (integral values as ints for int fields)."""
        return tuple(
            {
                path: value
                for axis, v in zip(self.axes, combo, strict=True)
                for path, value in axis_values(self.document, axis, v).items()
            }
            for combo in self.combos
        )

    def point_labels(self, short: bool = False) -> list[str]:
        """A label per grid point: ``path=value, ...`` (``short``: the values only)."""
        if short:
            return [
                ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in c) or "nominal"
                for c in self.combos
            ]
        return [
            ", ".join(f"{a.key}={v}" for a, v in zip(self.axes, c, strict=True)) or "nominal"
            for c in self.combos
        ]

    @property
    def grid_title(self) -> str:
        return "; ".join(a.key for a in self.axes)

    # --- columns ------------------------------------------------------------------------------

    @property
    def varied(self) -> list[str]:
        """Paths of every varied field (drawn, then swept): one column each."""
        return [path for path, _ in self.uncertainty] + [p for a in self.axes for p in a.paths]

    @property
    def owners(self) -> dict[str, str | None]:
        """Each varied path (in column order) -> its controller's label, or ``None`` for a
        scenario field."""
        return {path: controller_label(path) for path in self.varied}

    @property
    def text_columns(self) -> frozenset[str]:
        """Swept paths with a value that is not a number: stored as text (TOML/JSON)."""
        return frozenset(
            p
            for axis in self.axes
            for p in axis.paths
            if not all(isinstance(v, float) for v in axis.values)
        )

    @property
    def spec(self) -> ModelSpec:
        """The model spec of the study's vehicle family (the document's ``family``), in the
        units of its ``[vehicle]`` (SPEC §10b)."""
        spec = spec_of(self.document.get("family", PAPER_SPEC.family))
        vehicle = self.document.get("vehicle")
        if not isinstance(vehicle, dict):
            return spec
        return spec_view(spec, Vehicle.model_validate(vehicle))

    def schema(self) -> pa.Schema:
        """The Parquet schema of the results: fixed types, whatever a chunk holds."""
        text = self.text_columns
        fields = [pa.field(name, kind) for name, kind in KEY_COLUMNS.items()]
        fields += [pa.field(p, pa.string() if p in text else pa.float64()) for p in self.varied]
        fields += [
            pa.field(name, pa.string() if name == "status" else pa.float64())
            for name in summary_columns(self.spec)
        ]
        fields += [pa.field("message", pa.string()), pa.field("failure_time", pa.float64())]
        return pa.schema(fields)

    def describe(self) -> list[str]:
        """Markdown lines saying what the study draws and sweeps."""
        lines = [f"- drawn: `{path}` ~ {dist.describe()}" for path, dist in self.uncertainty]
        for axis in self.axes:
            lines.append(f"- swept: `{axis.key}` = {', '.join(str(v) for v in axis.values)}")
        return lines


def differences(stored: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """What differs between two definitions' JSON, one line per field, named as a user names
    it (``controllers.asmc.omega``, ``[uncertainty] order``, ``seed``)."""
    out: list[str] = []
    for key in sorted(set(stored) | set(current)):
        a, b = stored.get(key), current.get(key)
        if a == b:
            continue
        if key == "document" and isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _field_differences(a, b, "")
        elif key == "uncertainty" and isinstance(a, Sequence) and isinstance(b, Sequence):
            out += _uncertainty_differences(a, b)
        elif key == "metrics" and isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _field_differences(a, b, "metrics.")
        else:
            out.append(f"{key}: {json.dumps(a)} in the results, {json.dumps(b)} now")
    return out


def _field_differences(old: Mapping[str, Any], new: Mapping[str, Any], prefix: str) -> list[str]:
    out = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _field_differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key}: {json.dumps(a)} in the results, {json.dumps(b)} now")
    return out


def _uncertainty_differences(old: Sequence[Any], new: Sequence[Any]) -> list[str]:
    old_map = {path: dist for path, dist in old}
    new_map = {path: dist for path, dist in new}
    out: list[str] = []
    for path in sorted(set(old_map) | set(new_map)):
        a, b = old_map.get(path), new_map.get(path)
        if a == b:
            continue
        if isinstance(a, Mapping) and isinstance(b, Mapping) and a.get("dist") == b.get("dist"):
            out += _field_differences(a, b, f"uncertainty.{path}.")
        else:
            out.append(f"uncertainty.{path}: {json.dumps(a)} in the results, {json.dumps(b)} now")
    if not out:
        out.append(
            f"[uncertainty] order (the draw order): {', '.join(p for p, _ in old)} in the "
            f"results, {', '.join(p for p, _ in new)} now"
        )
    return out
