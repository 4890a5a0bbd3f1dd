"""The study sections of a scenario file: ``[study]``, ``[uncertainty]`` and ``[sweep]``.

``[uncertainty]`` maps field paths (:mod:`auvsmc.files.fieldpaths`) to distributions
(:mod:`auvsmc.files.distributions`); nested tables are paths too, so both spellings work::

    [uncertainty]
    "initial_state.psi" = { dist = "uniform", low = -0.8, high = -0.2 }

    [uncertainty.controllers.blc]
    phi = { dist = "choice", values = [0.05, 0.1, 0.2] }

``[sweep]`` maps paths to lists of values; the study runs every combination (a full grid). A
key that names several comma-separated paths sets them all to the same value (a zipped axis,
e.g. the SNR of both noisy outputs)::

    [sweep]
    "noise.y.snr_db,noise.psi.snr_db" = [60, 50, 40, 30, 20]

``[study]`` sets ``runs`` (Monte Carlo samples per grid point) and ``seed`` (the study seed;
default: the file's ``seed``). The command line (``--runs``, ``--seed``, ``--set``) overrides
them.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import InputError
from auvsmc.files.distributions import Choice, Normal, TruncatedNormal, Uniform
from auvsmc.files.fieldpaths import PathError, assign, controller_label, is_number, lookup, split
from auvsmc.files.validation import format_error, shown, user_errors
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import family_named

__all__ = ["StudySettings", "SweepAxis", "parse_set", "parse_sweep", "parse_uncertainty"]

#: Fields that shape the time grid: they can be swept (every run of a grid point has the same
#: length) but not drawn.
STRUCTURAL = ("duration", "ts", "n_sub")

_DISTRIBUTIONS: dict[str, type[BaseModel]] = {
    "uniform": Uniform,
    "normal": Normal,
    "truncnormal": TruncatedNormal,
    "choice": Choice,
}


class StudySettings(BaseModel):
    """The ``[study]`` section."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    runs: int | None = Field(
        None, ge=1, le=100_000_000, description="Monte Carlo samples per grid point (1..1e8)"
    )
    seed: int | None = Field(None, ge=0, description="study seed (default: the file's seed)")


@dataclass(frozen=True)
class SweepAxis:
    """One axis of a sweep grid: every path in ``paths`` takes each of ``values`` in turn."""

    paths: tuple[str, ...]
    values: tuple[Any, ...]

    @property
    def key(self) -> str:
        return ",".join(self.paths)


def _flatten(section: Mapping[str, Any], leaf: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """``(path, value)`` pairs of nested tables, stopping at tables for which ``leaf`` holds."""
    out: list[tuple[str, Any]] = []
    for key, value in section.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping) and not leaf(value):
            out += _flatten(value, leaf, path)
        else:
            out.append((path, value))
    return out


def check_values(
    doc: Mapping[str, Any],
    controllers: Mapping[str, SlidingModeController],
    values: Mapping[str, Any],
    where: str,
) -> list[str]:
    """Errors of the scenario or controller that ``values`` (path -> value) would give.

    Every message starts with ``where``.
    """
    updated = assign(doc, values)
    errors = []
    labels = {controller_label(path) for path in values}
    for label in sorted(label for label in labels if label is not None):
        cls = type(controllers[label])
        try:
            cls.model_validate(updated["controllers"][label])
        except ValidationError as exc:
            errors += [
                f"{where}: " + format_error(loc, e, ("controllers", label), cls)
                for loc, e in user_errors(cls, exc.errors())
            ]
    if None in labels:
        # The document's family decides the scenario type (a paper document has no "family").
        family = updated.get("family")
        kind = Scenario if family is None else family_named(str(family)).scenario_type
        body = {k: v for k, v in updated.items() if k not in ("controllers", "family")}
        try:
            kind.model_validate(body)
        except ValidationError as exc:
            errors += [
                f"{where}: " + format_error(loc, e, (), kind)
                for loc, e in user_errors(kind, exc.errors())
            ]
    return errors


def parse_uncertainty(section: Any, doc: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The ``[uncertainty]`` section as ``{path: distribution}``, and its errors."""
    if not isinstance(section, Mapping):
        return {}, [
            f"uncertainty: must be a table of path = {{ dist = ... }} (got {shown(section)})"
        ]
    out: dict[str, Any] = {}
    errors: list[str] = []
    for path, table in _flatten(section, lambda v: "dist" in v):
        where = f"uncertainty.{path}"
        if not isinstance(table, Mapping):
            errors.append(
                f'{where}: must be a distribution table such as {{ dist = "uniform", '
                f"low = 0, high = 1 }} (got {shown(table)})"
            )
            continue
        kind = table.get("dist")
        cls = _DISTRIBUTIONS.get(kind) if isinstance(kind, str) else None
        if cls is None:
            errors.append(
                f"{where}.dist: must be one of {', '.join(_DISTRIBUTIONS)} (got {shown(kind)})"
            )
            continue
        try:
            dist = cls.model_validate(table)
        except ValidationError as exc:
            errors += [
                format_error(loc, e, ("uncertainty", path), cls)
                for loc, e in user_errors(cls, exc.errors())
            ]
            continue
        try:
            nominal = lookup(doc, path)
        except PathError as exc:
            errors.append(f"uncertainty.{exc}")
            continue
        if split(path)[0] in STRUCTURAL:
            errors.append(
                f"{where}: {path} shapes the time grid; it can be swept ([sweep], "
                "--set) but not drawn"
            )
        elif not is_number(nominal):
            errors.append(f"{where}: only numbers can be drawn; {path} is {shown(nominal)}")
        else:
            out[path] = dist
    return out, errors


def _numbers_as_float(values: Sequence[Any]) -> tuple[Any, ...]:
    # One column type per axis: integers and floats mixed would change type between chunks.
    if all(is_number(v) for v in values):
        return tuple(float(v) for v in values)
    return tuple(values)


def _axis_errors(
    doc: Mapping[str, Any],
    controllers: Mapping[str, SlidingModeController],
    axis: SweepAxis,
    prefix: str,
) -> list[str]:
    errors = []
    where = f"{prefix}{axis.key}"
    for path in axis.paths:
        try:
            lookup(doc, path)
        except PathError as exc:
            errors.append(f"{prefix}{exc}")
    if errors:
        return errors
    for value in axis.values:
        if isinstance(value, float) and math.isnan(value):
            errors.append(f"{where}: NaN is not a value")
            continue
        errors += check_values(
            doc, controllers, axis_values(doc, axis, value), f"{where} = {shown(value)}"
        )
    return errors


def _as_int(doc: Mapping[str, Any], path: str, value: Any) -> Any:
    """``value`` as an int where the field holds an int and the value is integral."""
    nominal = lookup(doc, path)
    if (
        isinstance(nominal, int)
        and not isinstance(nominal, bool)
        and isinstance(value, float)
        and value.is_integer()
    ):
        return int(value)
    return value


def axis_values(doc: Mapping[str, Any], axis: SweepAxis, value: Any) -> dict[str, Any]:
    """``{path: value}`` of one axis value, integral values as ints for integer fields."""
    return {path: _as_int(doc, path, value) for path in axis.paths}


def parse_sweep(
    section: Any, doc: Mapping[str, Any], controllers: Mapping[str, SlidingModeController]
) -> tuple[list[SweepAxis], list[str]]:
    """The ``[sweep]`` section as grid axes, and its errors."""
    if not isinstance(section, Mapping):
        return [], [f"sweep: must be a table of path = [values] (got {shown(section)})"]
    axes: list[SweepAxis] = []
    errors: list[str] = []
    for key, values in _flatten(section, lambda v: False):
        where = f"sweep.{key}"
        if not isinstance(values, list) or not values:
            errors.append(f"{where}: must be a non-empty list of values (got {shown(values)})")
            continue
        axis = SweepAxis(tuple(p.strip() for p in key.split(",")), _numbers_as_float(values))
        axis_errors = _axis_errors(doc, controllers, axis, "sweep.")
        errors += axis_errors
        if not axis_errors:
            axes.append(axis)
    return axes, errors


def _literal(text: str) -> Any:
    """A command-line value as TOML reads it (``40``, ``0.1``, ``false``, ``"table1"``); other
    text as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_set(
    text: str, doc: Mapping[str, Any], controllers: Mapping[str, SlidingModeController]
) -> SweepAxis:
    """A ``--set PATH[,PATH...]=V1,V2,...`` option as a grid axis.

    Raises
    ------
    ValueError
        With every problem of the option, each naming the path or value.
    """
    key, sep, rest = text.partition("=")
    if not sep or not key.strip() or not rest.strip():
        raise InputError(f"--set {text!r}: expected PATH=V1,V2,... such as noise.y.snr_db=60,50,40")
    values = [_literal(v.strip()) for v in rest.split(",") if v.strip()]
    if not values:
        raise InputError(f"--set {text!r}: no value; give at least one, e.g. {key.strip()}=60,50")
    axis = SweepAxis(tuple(p.strip() for p in key.split(",")), _numbers_as_float(values))
    errors = _axis_errors(doc, controllers, axis, "--set ")
    if errors:
        raise InputError("\n".join(errors))
    return axis


def parse_settings(section: Any) -> tuple[StudySettings, list[str]]:
    """The ``[study]`` section, and its errors."""
    try:
        return StudySettings.model_validate(section), []
    except ValidationError as exc:
        return StudySettings(), [
            format_error(loc, e, ("study",), StudySettings)
            for loc, e in user_errors(StudySettings, exc.errors())
        ]
