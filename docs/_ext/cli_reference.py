"""Sphinx directive ``.. cli-reference::``: every command and option of ``auvsmc``, read from
the typer app (``from auvsmc.cli import app``) through its click command tree at build time.

Typer ships its own copy of click, which sphinx-click does not accept, so this walks the
command tree itself: each command's help text, usage line and a table of its parameters as
``--help`` shows them (names, metavar, help, default and range).
"""

from __future__ import annotations

import re
from typing import Any

import typer.main
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

_SPECIAL = re.compile(r"([\\*|`_<>\[\]])")


def _escape(text: str) -> str:
    """Plain text as reStructuredText (no markup, no substitutions, no references)."""
    return _SPECIAL.sub(r"\\\1", " ".join(text.split()))


def _paragraphs(text: str) -> list[str]:
    out: list[str] = []
    for para in (text or "").strip().split("\n\n"):
        out += [_escape(para), ""]
    return out


_CHOICES = re.compile(r"<([^<>]*\|[^<>]*)>")


def _short_choices(opts: str, text: str) -> tuple[str, str]:
    """A long list of choices moves from the option's metavar to its help text."""
    match = _CHOICES.search(opts)
    if match is None or len(match.group(1)) <= 24:
        return opts, text
    choices = ", ".join(match.group(1).split("|"))
    return opts.replace(match.group(0), "<choice>"), f"{text} Choices: {choices}."


def command_lines(group: Any, name: str, command: Any) -> list[str]:
    """One command as a section: help, usage and the parameter table."""
    ctx_class = command.context_class
    parent = group.context_class(group, info_name="auvsmc")
    ctx = ctx_class(command, info_name=name, parent=parent)
    args = " ".join(
        p.name.upper() if p.required else f"[{p.name.upper()}]"
        for p in command.params
        if p.param_type_name == "argument"
    )
    title = f"auvsmc {name}"
    lines = [f".. _cli-{name}:", "", title, "-" * len(title), ""]
    lines += _paragraphs(command.help or "")
    lines += ["Usage::", "", f"   auvsmc {name} [OPTIONS] {args}".rstrip(), ""]
    records = [p.get_help_record(ctx) for p in command.params if not p.hidden]
    records = [r for r in records if r is not None]
    if records:
        lines += [".. list-table::", "   :header-rows: 1", "   :widths: 35 65", ""]
        lines += ["   * - argument or option", "     - meaning"]
        for opts, text in records:
            opts, text = _short_choices(opts, text)
            lines += [f"   * - ``{opts}``", f"     - {_escape(text)}"]
        lines.append("")
    return lines


class CliReference(SphinxDirective):
    """The top-level help and one section per command, in the app's order."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        from auvsmc.cli import app

        group = typer.main.get_command(app)
        lines = _paragraphs(group.help or "")
        lines += ["Every command also takes ``--help``.", ""]
        for name, command in group.commands.items():
            if not command.hidden:
                lines += command_lines(group, name, command)
        container = nodes.section()
        container.document = self.state.document
        self.state.nested_parse(
            StringList(lines, source="auvsmc.cli"), 0, container, match_titles=True
        )
        return container.children


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_directive("cli-reference", CliReference)
    return {"parallel_read_safe": True, "version": "1"}
