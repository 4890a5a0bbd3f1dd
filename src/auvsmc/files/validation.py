"""Validation errors in the user's terms: field paths of their document, one line each.

pydantic's error paths name the union branches it tried; these helpers keep the branch the user
meant and format each error as ``path: what is wrong (got value)``, with a "did you mean" hint
for unknown keys. Used by scenario files (:mod:`auvsmc.files.scenario_file`) and studies
(:mod:`auvsmc.files.sections`).
"""

from __future__ import annotations

import copy
import difflib
from collections.abc import Mapping
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from auvsmc.model.paths import PATH_KINDS

__all__ = [
    "errors_past_fields",
    "format_error",
    "keys_at",
    "one_line_errors",
    "shown",
    "user_errors",
]


def shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def keys_at(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """Field names allowed at ``loc`` inside ``model`` (every branch of unions), for hints."""
    schema = model.model_json_schema()
    defs = schema.get("$defs", {})

    def resolve(node: dict[str, Any]) -> list[dict[str, Any]]:
        if "$ref" in node:
            return resolve(defs[node["$ref"].split("/")[-1]])
        branches = node.get("anyOf") or node.get("oneOf")
        if branches:
            return [n for b in branches for n in resolve(b)]
        return [node]

    nodes = [schema]
    for part in loc:
        nxt: list[dict[str, Any]] = []
        for node in nodes:
            for n in resolve(node):
                if isinstance(part, int):
                    items = n.get("items")
                    prefix = n.get("prefixItems")
                    if prefix and part < len(prefix):
                        nxt.append(prefix[part])
                    elif isinstance(items, dict):
                        nxt.append(items)
                elif part in n.get("properties", {}):
                    nxt.append(n["properties"][part])
                elif isinstance(n.get("additionalProperties"), dict):
                    nxt.append(n["additionalProperties"])
        nodes = nxt
    names: list[str] = []
    for node in nodes:
        for n in resolve(node):
            names += [k for k in n.get("properties", {}) if k not in names]
    return names


def branch_names(model: type[BaseModel]) -> tuple[set[str], set[str]]:
    """Model class names and discriminator tags that pydantic puts in union error paths."""
    defs = model.model_json_schema().get("$defs", {})
    tags = set()
    for node in defs.values():
        kind = node.get("properties", {}).get("kind", {})
        tag = kind.get("const", kind.get("default"))
        if isinstance(tag, str):
            tags.add(tag)
    return set(defs), tags


def user_errors(model: type[BaseModel], raw: list[Any]) -> list[tuple[tuple[Any, ...], Any]]:
    """Errors with paths of the user's document, keeping one branch per union.

    pydantic's error paths name the union branch tried: a model class ("PlantCoefficients"),
    a discriminator tag ("step") or a validator wrapper ("function-after[...]"). For a field
    that accepts several shapes (a name or a table), it reports every branch it tried; the
    branch without unknown keys is the one the user meant.
    """
    classes, tags = branch_names(model)
    cleaned: list[tuple[tuple[Any, ...], str | None, tuple[Any, ...] | None, Any]] = []
    for err in raw:
        parts: list[Any] = []
        branch: str | None = None
        prefix: tuple[Any, ...] | None = None
        for part in err["loc"]:
            text = str(part)
            is_branch = not isinstance(part, int) and (
                text in classes
                or "[" in text
                or (text in tags and bool(parts) and isinstance(parts[-1], int))
            )
            if is_branch:
                if branch is None:
                    branch, prefix = text, tuple(parts)
                continue
            parts.append(part)
        cleaned.append((tuple(parts), branch, prefix, err))
    # For each union: which branches were tried, and whether each met an unknown key.
    tried: dict[tuple[Any, ...], dict[str, bool]] = {}
    for _, branch, prefix, err in cleaned:
        if branch is not None and prefix is not None:
            seen = tried.setdefault(prefix, {})
            seen[branch] = seen.get(branch, False) or err["type"] == "extra_forbidden"
    best = {
        prefix: min(b for b, extra in seen.items() if not extra)
        for prefix, seen in tried.items()
        if len(seen) > 1 and not all(seen.values())
    }
    out: list[tuple[tuple[Any, ...], Any]] = []
    for loc, branch, prefix, err in cleaned:
        if branch is None and loc in best and err["type"] == "literal_error":
            continue  # "should be 'printed' or 'table1'" when the user gave a table
        if branch is not None and prefix in best and best[prefix] != branch:
            continue
        out.append((loc, err))
    return out


def _without_tags(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    # pydantic puts a tagged union's tag in the location (`guidance.path.lawnmower.spacing`):
    # it is the value of the file's `kind`, not a key of the file.
    return tuple(
        p for i, p in enumerate(loc) if not (i > 0 and loc[i - 1] == "path" and p in PATH_KINDS)
    )


def format_error(
    loc: tuple[Any, ...], err: Mapping[str, Any], prefix: tuple[Any, ...], model: type[BaseModel]
) -> str:
    path = ".".join(str(p) for p in _without_tags((*prefix, *loc)))
    msg = str(err["msg"]).removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        allowed = keys_at(model, loc[:-1])
        hint = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.6)
        tail = f"; did you mean {hint[0]!r}?" if hint else ""
        return f"{path}: unknown key{tail} (allowed here: {', '.join(allowed) or 'none'})"
    if err["type"] == "missing":
        return f"{path}: required"
    if err["type"] == "value_error":
        # A check across fields names its own field ("coefficients: ..."): no "got" of the
        # whole table.
        head, sep, rest = msg.partition(": ")
        if sep and head.replace(".", "").replace("_", "").isalnum():
            return f"{path + '.' if path else ''}{head}: {rest}"
        return f"{path or '(file)'}: {msg}"
    return f"{path or '(file)'}: {msg} (got {shown(err['input'])})"


def one_line_errors(exc: ValidationError, model: type[BaseModel], prefix: tuple[Any, ...]) -> str:
    """Every error of ``exc`` (raised validating ``model`` at ``prefix`` of the document) in
    the user's terms, on one line: ``path: what is wrong; path: ...``."""
    return "; ".join(
        format_error(loc, e, prefix, model) for loc, e in user_errors(model, exc.errors())
    )


_Model = TypeVar("_Model", bound=BaseModel)

#: Passes of :func:`errors_past_fields`: each resets the fields that failed in the one before.
_PASSES = 4


def _drop(document: dict[str, Any], loc: tuple[Any, ...]) -> tuple[Any, ...] | None:
    """Remove the deepest table key on ``loc`` from ``document``; the path removed."""
    parent: Any = None
    key: Any = None
    path: tuple[Any, ...] = ()
    node: Any = document
    for i, part in enumerate(loc):
        if isinstance(node, dict) and part in node:
            parent, key, path = node, part, loc[: i + 1]
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]  # into an array; what is removed stays the key holding it
        else:
            break
    if parent is None:
        return None
    del parent[key]
    return path


def _related(loc: tuple[Any, ...], removed: tuple[Any, ...]) -> bool:
    # Inside the removed field, or a table holding it (whose own check, e.g. "give exactly
    # one of snr_db and std", would be about the removed field); the whole model's checks
    # (loc ()) are kept.
    return loc[: len(removed)] == removed or (bool(loc) and removed[: len(loc)] == loc)


def errors_past_fields(
    model: type[_Model], document: Mapping[str, Any], failed: list[tuple[Any, ...]]
) -> tuple[_Model | None, list[str]]:
    """The errors that a first error hid: ``model``'s checks across fields (e.g. a singular B)
    run only once every field is valid, so a file with a bad field and a singular B would
    report the singular B only once the field is fixed.

    ``document`` is validated again with the fields at the paths ``failed`` (the first pass's
    errors) removed, i.e. at their defaults, and again (at most four passes) while removing
    a field fails in turn. The errors found past the removed fields are returned, formatted;
    they are about the user's other values (a check across a removed field and others sees
    the removed one at its default).

    Returns
    -------
    (model or None, errors)
        The validated model of the last pass (the removed fields at their defaults) if it
        validated, and the new errors.
    """
    trial = copy.deepcopy(dict(document))
    removed: list[tuple[Any, ...]] = []
    found: list[str] = []
    pending = [loc for loc in failed if loc]
    for _ in range(_PASSES):
        dropped = [_drop(trial, loc) for loc in pending]
        removed += [path for path in dropped if path is not None]
        if not any(dropped):
            return None, found
        try:
            return model.model_validate(trial), found
        except ValidationError as exc:
            errors = user_errors(model, exc.errors())
        pending = []
        for loc, err in errors:
            if any(_related(loc, path) for path in removed):
                continue  # about a field at its default or its table: an artifact
            found.append(format_error(loc, err, (), model))
            if loc:  # a field of its own (a required one without its table: the table)
                pending.append(loc[:-1] if err["type"] == "missing" else loc)
    return None, found
