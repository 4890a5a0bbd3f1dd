"""The scenario-file schema as a list of sections, read from the pydantic models.

One place knows which models make up a scenario file: :func:`sections` walks them (the
:class:`~auvsmc.model.scenario.Scenario` fields and every part they contain, ``[metrics]``,
``[study]``, the ``[uncertainty]`` distributions, ``[tune]`` and one ``[controllers.NAME]``
section per registered controller). The docs' scenario-file reference is rendered from it
(:mod:`scenario_reference`) and ``tests/test_docs.py`` checks that every field has a
description, so that the reference cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from dataclasses import dataclass
from typing import Any

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from auvsmc.control.controllers import CONTROLLERS
from auvsmc.files.distributions import Choice, Normal, TruncatedNormal, Uniform
from auvsmc.files.sections import StudySettings
from auvsmc.model.scenario import Scenario
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.metrics import MetricSettings
from auvsmc.tuning.settings import _Section as TuneSection

#: Descriptions of fields whose pydantic model has none yet, by model (taken from the model's
#: numpydoc Parameters section or its module docstring). ``Field(description=...)`` belongs in
#: the model; ``tests/test_docs.py`` fails once a field there has its own description, so that
#: an entry here cannot outlive it.
PENDING_DESCRIPTIONS: dict[type[BaseModel], dict[str, str]] = {}

_TUNE_NOTE = (
    "What ``auvsmc tune`` tunes, on which samples and for which objective(s). Each "
    "``[tune.space]`` entry is a field path of the file (``controllers.blc.phi``; "
    "``controllers.blc.k`` sets both channels of a pair, ``k.0`` / ``k.1`` one) with ``low`` < "
    "``high`` and ``log`` (default ``false``: a uniform range)."
    " Metric names are those of :func:`auvsmc.sim.metrics.summary`."
)


@dataclass(frozen=True)
class Row:
    """One field of a section."""

    name: str
    type: str
    default: str
    unit: str
    range: str
    description: str | None
    model: type[BaseModel]


@dataclass(frozen=True)
class Section:
    """One table of the file (``[noise.y]``) and the model that validates it."""

    key: str
    title: str
    model: type[BaseModel]
    rows: tuple[Row, ...]
    note: str = ""


_UNIT_WORDS = re.compile(
    r"\(([^()]*\b(?:rad|dB|normalized time|per unit time|normalized or s|per time unit)\b[^()]*)\)"
)


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """Every pydantic model inside a type annotation (unions, tuples, Annotated, dicts)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        out += _models_in(arg)
    return out


def type_name(annotation: Any) -> str:
    """A short, readable name of a field's type (``float``, ``(float, float)``, ``A | B``)."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return type_name(args[0])
    if origin in (typing.Union, types.UnionType):
        names = [type_name(a) for a in args if a is not type(None)]
        text = " | ".join(dict.fromkeys(names))
        return text + (" | false" if type(None) in args else "")
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {type_name(args[0])}"
        return "(" + ", ".join(type_name(a) for a in args) + ")"
    if origin is dict:
        return f"table of {type_name(args[1])}"
    if origin is typing.Literal:
        return " | ".join(repr(a).replace("'", '"') for a in args)
    if isinstance(annotation, type):
        if issubclass(annotation, BaseModel):
            return annotation.__name__
        return {"str": "string", "NoneType": "false"}.get(annotation.__name__, annotation.__name__)
    return str(annotation).replace("typing.", "")


def _bounds(metadata: list[Any]) -> list[str]:
    out = []
    for item in metadata:
        for attr, sign in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            value = getattr(item, attr, None)
            if value is not None and isinstance(item, at.BaseMetadata | FieldInfo):
                out.append(f"{sign} {value:g}" if isinstance(value, float) else f"{sign} {value}")
        if isinstance(item, at.MinLen):
            out.append(f"at least {item.min_length} value(s)")
        if isinstance(item, FieldInfo):
            out += _bounds(list(item.metadata))
    return out


def _inner_bounds(annotation: Any) -> list[str]:
    """Constraints inside a tuple's items (``each > 0``)."""
    found: list[str] = []
    for arg in typing.get_args(annotation):
        if typing.get_origin(arg) is typing.Annotated:
            found += _bounds(list(arg.__metadata__))
        found += _inner_bounds(arg)
    return list(dict.fromkeys(found))


def value_range(info: FieldInfo) -> str:
    """The allowed range of a field, from its constraints (empty: any value of its type)."""
    bounds = _bounds(list(info.metadata))
    inner = _inner_bounds(info.annotation)
    parts = [" and ".join(bounds)] if bounds else []
    if inner:
        parts.append("each " + " and ".join(inner))
    return "; ".join(parts)


def shown_default(info: FieldInfo) -> str:
    """The default as it would be written in TOML (``inf``, ``false`` for an absent part)."""
    if info.default is PydanticUndefined:
        return "required" if info.default_factory is None else shown(info.default_factory())
    return shown(info.default)


def shown(value: Any) -> str:
    if value is None:
        return "false"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "inf" if math.isinf(value) and value > 0 else f"{value:g}"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, BaseModel):
        fields = value.model_dump(exclude_defaults=True)
        for tag in ("kind", "dist"):
            if tag in type(value).model_fields:
                fields = {tag: getattr(value, tag), **fields}
        if not fields:
            return "its defaults"
        return "{ " + ", ".join(f"{k} = {shown(v)}" for k, v in fields.items()) + " }"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{}" if not value else str(value)
    return str(value)


def unit(info: FieldInfo) -> str:
    """The unit: ``json_schema_extra["unit"]`` if the field gives one, else the parenthesised
    unit of its description (``(rad)``); times are normalized throughout (SPEC §1)."""
    extra = info.json_schema_extra
    if isinstance(extra, dict) and "unit" in extra:
        return str(extra["unit"])
    match = _UNIT_WORDS.search(info.description or "")
    return match.group(1) if match else ""


def _unit_in(text: str) -> str:
    """The parenthesised unit of a description (``(rad)``), as :func:`unit` reads it."""
    match = _UNIT_WORDS.search(text)
    return match.group(1) if match else ""


def rows(
    model: type[BaseModel],
    preset: dict[str, Any] | None = None,
) -> tuple[Row, ...]:
    """Every field of ``model``, in declaration order (defaults replaced by ``preset``; a field
    without a description takes its entry of :data:`PENDING_DESCRIPTIONS`)."""
    preset = preset or {}
    pending = PENDING_DESCRIPTIONS.get(model, {})
    return tuple(
        Row(
            name=name,
            type=type_name(info.annotation),
            default=shown(preset[name]) if name in preset else shown_default(info),
            unit=unit(info) or _unit_in(pending.get(name, "")),
            range=value_range(info),
            description=info.description or pending.get(name),
            model=model,
        )
        for name, info in model.model_fields.items()
    )


def _walk(
    model: type[BaseModel], key: str, seen: set[type[BaseModel]], array: bool = False
) -> list[Section]:
    """``model``'s section, then a section for every model nested in its fields.

    ``array``: the section is an array of tables (``[[disturbances]]``), one per list item.
    """
    doc = (model.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
    title = (f"[[{key}]]" if array else f"[{key}]") if key else "Top-level keys"
    kind = model.model_fields.get("kind") or model.model_fields.get("dist")
    if kind is not None and kind.default is not PydanticUndefined:
        tag = "kind" if "kind" in model.model_fields else "dist"
        title += f" with {tag} = {shown(kind.default)}"
    out = [Section(key, title, model, rows(model), doc)]
    seen.add(model)
    holders: dict[type[BaseModel], list[str]] = {}
    lists: set[type[BaseModel]] = set()
    for name, info in model.model_fields.items():
        for inner in _models_in(info.annotation):
            holders.setdefault(inner, []).append(name)
            if type_name(info.annotation).startswith("list of"):
                lists.add(inner)
    for inner, names in holders.items():
        if inner in seen:
            continue
        field = names[0] if len(names) == 1 else "{" + ",".join(names) + "}"
        sub = f"{key}.{field}" if key else field
        out += _walk(inner, sub, seen, inner in lists)
    return out


def sections() -> list[Section]:
    """Every section of a scenario file, top level first, then controllers and studies."""
    out = _walk(Scenario, "", set())
    # The torpedo family's file (SPEC §11: a file whose vehicle names a preset): its own
    # top-level keys and sections, titled as its.
    out += [
        dataclasses.replace(s, title=f"Torpedo family ({s.title})")
        if not s.key
        else dataclasses.replace(s, title=f"{s.title} (torpedo family)")
        for s in _walk(TorpedoScenario, "", set())
    ]
    out += _walk(MetricSettings, "metrics", set())
    for name, (cls, preset) in CONTROLLERS.items():
        note = (cls.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
        if preset:
            values = ", ".join(f"{k} = {shown(v)}" for k, v in preset.items())
            note += f" Registry preset ``{name}``: {values}."
        out.append(
            Section(f"controllers.{name}", f"[controllers.{name}]", cls, rows(cls, preset), note)
        )
    out += _walk(StudySettings, "study", set())
    for dist in (Uniform, Normal, TruncatedNormal, Choice):
        out += _walk(dist, "uncertainty.PATH", set())
    out.append(Section("tune", "[tune]", TuneSection, rows(TuneSection), _TUNE_NOTE))
    return out


def undocumented() -> list[str]:
    """``Model.field`` (with its file section) of every field that has no description."""
    missing = []
    for section in sections():
        for row in section.rows:
            if not row.description and row.name not in ("kind", "dist"):
                missing.append(
                    f"{row.model.__module__}.{row.model.__name__}.{row.name} "
                    f"(file section {section.title})"
                )
    return list(dict.fromkeys(missing))
