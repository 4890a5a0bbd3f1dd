"""Sphinx directive ``.. scenario-file-reference::``: the scenario-file reference, rendered at
build time from the pydantic models (:mod:`scenario_schema`), so it cannot drift from the code."""

from __future__ import annotations

import re
from typing import Any

import scenario_schema
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

_SPECIAL = re.compile(r"([\\*|`_<>\[\]])")


def _escape(text: str) -> str:
    """Plain text as reStructuredText (no markup, no substitutions, no references)."""
    return _SPECIAL.sub(r"\\\1", " ".join(text.split()))


_LITERAL = re.compile(r"(``.*?``|`[^`]*`)")


def _docstring_text(text: str) -> str:
    """A docstring's reStructuredText with ``|s|`` read as an absolute value."""
    parts = _LITERAL.split(" ".join(text.split()))
    return "".join(p if i % 2 else p.replace("|", "\\|") for i, p in enumerate(parts))


def _literal(text: str) -> str:
    return f"``{text}``" if text else ""


def _shown_default(default: str) -> str:
    # A part whose default is its model's own defaults: they are in that part's section.
    return "the defaults of its section" if default == "its defaults" else _literal(default)


def section_lines(section: scenario_schema.Section) -> list[str]:
    """One section as a heading, its model's summary and a table of its fields."""
    title = section.title
    lines = [title, "-" * len(title), ""]
    cls = section.model
    lines.append(f"Validated by :class:`{cls.__module__}.{cls.__name__}`.")
    if section.note:
        lines += ["", _docstring_text(section.note)]
    lines += [
        "",
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 18 22 18 42",
        "",
        "   * - key",
        "     - type",
        "     - default",
        "     - description, unit and range",
    ]
    for row in section.rows:
        about = [_escape(row.description or "")]
        if row.unit:
            about.append(f"*Unit:* {_escape(row.unit)}.")
        if row.range:
            about.append(f"*Range:* {_escape(row.range)}.")
        lines += [
            f"   * - {_literal(row.name)}",
            f"     - {_escape(row.type)}",
            f"     - {_shown_default(row.default)}",
            f"     - {' '.join(a for a in about if a)}",
        ]
    return [*lines, ""]


class ScenarioFileReference(SphinxDirective):
    """Every section of a scenario file, each with a table of its fields."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        lines: list[str] = []
        for section in scenario_schema.sections():
            lines += section_lines(section)
        container = nodes.section()
        container.document = self.state.document
        self.state.nested_parse(
            StringList(lines, source="scenario_schema"), 0, container, match_titles=True
        )
        return container.children


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_directive("scenario-file-reference", ScenarioFileReference)
    return {"parallel_read_safe": True, "version": "1"}
