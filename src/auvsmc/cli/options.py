"""The options several commands share, as typer annotations (``out: OUT_DIR``): one help text
and one set of limits per option."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["ALLOW_IMPORT", "FORMATS", "OUT_DIR", "OVERWRITE", "STYLE", "out_path"]


def out_path(value: str) -> Path:
    """An ``--out`` path; an empty one is refused (as a path it would be ``.``, the current
    directory)."""
    if not value.strip():
        raise typer.BadParameter("an empty path; give the output directory", param_hint="--out")
    return Path(value)


#: ``--out`` of the commands that write a directory of outputs.
OUT_DIR = Annotated[Path, typer.Option(help="Output directory.", parser=out_path, metavar="<path>")]
#: ``--force`` of the commands that write a directory of outputs.
OVERWRITE = Annotated[bool, typer.Option(help="Overwrite existing outputs.")]
#: ``--format`` of the commands that draw figures.
FORMATS = Annotated[
    str, typer.Option("--format", help="Figure formats, comma-separated: png, svg, pdf, ...")
]
#: ``--style`` of the commands that draw figures.
STYLE = Annotated[
    str,
    typer.Option(help="Figure style: screen, or paper (single column, serif fonts)."),
]

#: ``--allow-import`` of the commands that read scenario files.
ALLOW_IMPORT = Annotated[
    bool,
    typer.Option(
        "--allow-import",
        help='Import the Python code the file names (law = "module:Class" outside the '
        "registry). A scenario file is data: without this flag it runs no code.",
    ),
]
