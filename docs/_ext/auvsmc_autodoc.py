"""Sphinx helpers for the API reference, offline and with every reference resolved.

- Short references in docstrings (``:func:`simulate```, ``:class:`Scenario```) written
  relative to another module of the package resolve to the one documented auvsmc object of
  that name (the nearest to the referring module when several share it).
- Exported type aliases (``tuple[float, ...]``) and constants are documented as data.
- ``|x|`` in a docstring is an absolute value, never a substitution reference.
- A pydantic field shows its description, type, default, unit and range.
- The typer application gets its own docstring instead of typer's class docstring.
- A class documented under a re-exported name declares no canonical name (no duplicates).
"""

from __future__ import annotations

import importlib
import re
import types
from typing import Any

import scenario_schema
from docutils import nodes
from sphinx.addnodes import pending_xref
from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment
from sphinx.ext.autodoc import (
    ClassDocumenter,
    DataDocumenter,
    ExceptionDocumenter,
    ModuleDocumenter,
)

_KINDS = {
    "func": ("function", "method"),
    "meth": ("method", "function"),
    "class": ("class", "exception"),
    "exc": ("exception", "class"),
    "data": ("data", "attribute"),
    "attr": ("attribute", "property", "data"),
    "mod": ("module",),
    "obj": None,
}


def _candidates(env: BuildEnvironment, target: str, reftype: str) -> list[str]:
    objects = env.get_domain("py").objects  # type: ignore[attr-defined]
    kinds = _KINDS.get(reftype)
    found = []
    for name, entry in objects.items():
        if not name.startswith("auvsmc") or not (name == target or name.endswith("." + target)):
            continue
        if kinds is None or entry.objtype in kinds:
            found.append(name)
    return found


def _shared_parts(name: str, module: str) -> int:
    """How many leading dotted parts ``name`` shares with ``module``."""
    count = 0
    for a, b in zip(name.split("."), module.split("."), strict=False):
        if a != b:
            break
        count += 1
    return count


def resolve_short_name(
    app: Sphinx, env: BuildEnvironment, node: pending_xref, contnode: nodes.TextElement
) -> nodes.reference | None:
    """The reference to the documented auvsmc object that ``node`` names by a short name."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    found = _candidates(env, target, node["reftype"])
    if not found:
        return None
    here = node.get("py:module") or ""
    best = max(found, key=lambda name: (_shared_parts(name, here), -len(name)))
    py = env.get_domain("py")
    return py.resolve_xref(  # type: ignore[no-any-return]
        env, node["refdoc"], app.builder, "obj", best, node, contnode
    )


class ExportedDataDocumenter(DataDocumenter):
    """Module-level data that a module exports: a type alias (``X = tuple[float, float]``) or a
    constant without a ``#:`` comment, shown as data with its value."""

    objtype = "exporteddata"
    directivetype = "data"
    priority = ClassDocumenter.priority + 10

    @classmethod
    def can_document_member(cls, member: Any, membername: str, isattr: bool, parent: Any) -> bool:
        if not isinstance(parent, ModuleDocumenter):
            return False
        if isinstance(member, types.GenericAlias):
            return True
        return not (callable(member) or isinstance(member, type | types.ModuleType))


class ReexportedClassDocumenter(ClassDocumenter):
    """A class documented under each name that exports it (``auvsmc.Scenario``, its module's
    page) declares no canonical name: two pages declaring the same canonical name are a
    "duplicate object description", reported or not depending on the order in which parallel
    readers merge (``-j auto``). The defining module's page documents the canonical name."""

    def get_canonical_fullname(self) -> str | None:
        return None


class ReexportedExceptionDocumenter(ExceptionDocumenter):
    """:class:`ReexportedClassDocumenter` for exceptions and warnings."""

    def get_canonical_fullname(self) -> str | None:
        return None


def register_class_documenters(app: Sphinx, config: Any) -> None:
    """Replace autodoc's class and exception documenters by the two above."""
    app.add_autodocumenter(ReexportedClassDocumenter, override=True)
    app.add_autodocumenter(ReexportedExceptionDocumenter, override=True)


def typer_app_docstring(
    app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    import typer

    if isinstance(obj, typer.Typer):
        lines[:] = [
            "The typer application of the ``auvsmc`` command (see the command-line reference).",
            "",
            "``typer.main.get_command(app)`` gives its click command tree.",
        ]


def rich_console_docstring(
    app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """A module-level rich ``Console`` instance: one line instead of rich's class docstring
    (whose rich-specific roles and layout do not resolve here)."""
    from rich.console import Console

    if isinstance(obj, Console):
        stream = "standard error" if obj.stderr else "standard output"
        lines[:] = [f"A :class:`rich.console.Console` writing to {stream}."]


def validator_docstring(
    app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """A module-level pydantic validator (``auvsmc.model.bounds.Off``, re-exported by the
    model modules): one line instead of pydantic's class docstring (whose layout is not
    numpydoc)."""
    from pydantic.functional_validators import BeforeValidator

    if isinstance(obj, BeforeValidator):
        lines[:] = [
            "Marks an optional part that ``false`` in a scenario file switches off (a "
            "pydantic ``BeforeValidator`` that turns ``false`` into ``None``)."
        ]


_LITERAL = re.compile(r"(``.*?``|`[^`]*`)")


def absolute_values(
    app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """Escape ``|`` outside literals and roles: the docstrings write ``|s|`` for ``abs(s)``."""
    for i, line in enumerate(lines):
        if "|" not in line or line.lstrip().startswith(("|", "+")):
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if j % 2 else p.replace("|", "\\|") for j, p in enumerate(parts))


def _field_of(name: str) -> tuple[Any, str] | None:
    """The pydantic ``FieldInfo`` and its model name for ``package.module.Model.field``."""
    from pydantic import BaseModel

    owner, _, field = name.rpartition(".")
    module, _, cls_name = owner.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), cls_name)
    except (ImportError, AttributeError, ValueError):
        return None
    if isinstance(cls, type) and issubclass(cls, BaseModel) and field in cls.model_fields:
        return cls.model_fields[field], cls.__name__
    return None


def model_field_docstring(
    app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """A pydantic field's description, type, default, unit and range (as in the scenario-file
    reference), instead of an empty entry."""
    if what not in ("attribute", "property", "data"):
        return
    found = _field_of(name)
    if found is None:
        return
    info, _ = found
    facts = [f"*Type:* {scenario_schema.type_name(info.annotation)}"]
    facts.append(f"*default:* ``{scenario_schema.shown_default(info)}``")
    if scenario_schema.unit(info):
        facts.append(f"*unit:* {scenario_schema.unit(info)}")
    if scenario_schema.value_range(info):
        facts.append(f"*range:* {scenario_schema.value_range(info)}")
    text = [info.description, ""] if info.description else []
    lines[:] = [*text, "; ".join(facts) + ".", "", *lines]


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("missing-reference", resolve_short_name)
    app.connect("autodoc-process-docstring", typer_app_docstring)
    app.connect("autodoc-process-docstring", rich_console_docstring)
    app.connect("autodoc-process-docstring", validator_docstring)
    app.connect("autodoc-process-docstring", model_field_docstring)
    app.connect("autodoc-process-docstring", absolute_values)
    app.add_autodocumenter(ExportedDataDocumenter)
    # After autodoc's own documenters, which it registers when the configuration is read.
    app.connect("config-inited", register_class_documenters, priority=900)
    return {"parallel_read_safe": True, "version": "1"}
