"""What every command module shares: the typer ``app`` the commands register on, the consoles
(results to stdout, progress and diagnostics to stderr), user errors and the metric tables.

A command module imports :data:`app` from here and decorates its commands with
``@app.command()``; :mod:`auvsmc.cli.app` imports each command module once, which registers
its commands.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from enum import StrEnum
from typing import Any

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from auvsmc.control.controllers import CONTROLLERS

__all__ = [
    "ControllerName",
    "UserError",
    "app",
    "console",
    "metrics_table",
    "one_line",
    "reporting_warnings",
    "say",
]

app = typer.Typer(
    name="auvsmc",
    help="Sliding-mode trajectory tracking of an AUV in the horizontal plane.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
# Wide enough for the metrics table when the output is not a terminal (a log, a pipe).
console = Console(stderr=True, width=None if sys.stderr.isatty() else 120)


def say(text: str, style: str | None = None) -> None:
    """Print a line that may hold user text (file names, labels): never read as markup."""
    console.print(text, markup=False, highlight=False, soft_wrap=True, style=style)


#: The registered controllers, as the choices of ``--controller``.
ControllerName = StrEnum(  # type: ignore[misc]
    "ControllerName", [(name.replace("-", "_"), name) for name in CONTROLLERS]
)


class UserError(Exception):
    """An error in the user's input: reported on one line, exit code 2."""


def one_line(exc: ValidationError) -> str:
    """A pydantic validation error as one line: ``field: message; field: message``."""
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        parts.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(parts)


@contextmanager
def reporting_warnings() -> Iterator[None]:
    """Print the controllers' sampling warnings of the block as warnings, not tracebacks."""
    from auvsmc.control.controllers import SamplingWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SamplingWarning)
        yield
    for warning in caught:
        say(f"warning: {warning.message}", style="yellow")


#: Metrics shown in the terminal table (every metric goes to the files).
_SHOWN = {
    "status": "status",
    "rms_y": "rms e_y",
    "rms_psi": "rms e_ψ",
    "convergence_time_y": "conv y",
    "convergence_time_psi": "conv ψ",
    "hf_amplitude_s": "chat δs",
    "hf_amplitude_b": "chat δb",
    "max_abs_b": "max|δb|",
}


def metrics_table(frame: Any, title: str) -> Table:
    """The terminal table of single runs: one row per controller, the headline metrics."""
    table = Table(
        title=escape(title),
        caption="conv: convergence time; chat: chattering "
        "amplitude (rad); all metrics in the output files",
    )
    table.add_column("controller", overflow="fold", min_width=14)
    for label in _SHOWN.values():
        table.add_column(label, justify="right", no_wrap=True)
    for label, row in frame.iterrows():
        cells = [row[key] if key == "status" else f"{row[key]:.3g}" for key in _SHOWN]
        table.add_row(escape(str(label)), *cells)
    return table
