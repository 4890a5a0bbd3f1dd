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


def _literal(text: str) -> str:
    return f"``{text}``" if text else ""


def section_lines(section: scenario_schema.Section) -> list[str]:
    """One section as a heading, its model's summary and a table of its fields."""
    title = section.title
    lines = [title, "-" * len(title), ""]
    cls = section.model
    lines.append(f"Validated by :class:`{cls.__module__}.{cls.__name__}`.")
    if section.note:
        lines += ["", _escape(section.note)]
    lines += [
        "",
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 14 18 14 10 12 32",
        "",
        "   * - key",
        "     - type",
        "     - default",
        "     - unit",
        "     - range",
        "     - description",
    ]
    for row in section.rows:
        lines += [
            f"   * - {_literal(row.name)}",
            f"     - {_escape(row.type)}",
            f"     - {_literal(row.default)}",
            f"     - {_escape(row.unit)}",
            f"     - {_escape(row.range)}",
            f"     - {_escape(row.description or '')}",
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
