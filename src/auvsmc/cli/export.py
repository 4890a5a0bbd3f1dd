"""``auvsmc export``: a study's results table or trajectory store as NetCDF, MAT or CSV (a
thin caller of :func:`auvsmc.studies.export.export`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from auvsmc.cli.common import UserError, app, say

__all__ = ["export_command"]


@app.command(name="export")
def export_command(
    results: Annotated[
        Path,
        typer.Argument(help="A study's results directory, or its trajectory store (.zarr)."),
    ],
    format: Annotated[str, typer.Option("--format", help="nc, mat or csv.")] = "nc",
    out: Annotated[
        Path | None, typer.Option(help="File to write (default: RESULTS with the format's suffix).")
    ] = None,
    force: Annotated[bool, typer.Option(help="Overwrite an existing output file.")] = False,
) -> None:
    """Convert a study's results table or trajectories to NetCDF (nc), MATLAB (mat) or CSV,
    with units and the study's id and provenance."""
    from auvsmc.studies.export import EXPORT_FORMATS, export

    if format not in EXPORT_FORMATS:
        raise UserError(f"--format: must be one of {', '.join(EXPORT_FORMATS)}, got {format!r}")
    try:
        written = export(results, format, out, force=force)
    except (FileNotFoundError, ImportError) as exc:
        text = f"RESULTS: {exc}" if isinstance(exc, FileNotFoundError) else str(exc)
        raise UserError(text) from None
    except ValueError as exc:  # not a study, the source itself as the output (one line each)
        raise UserError(str(exc).splitlines()[0]) from None
    say(f"wrote {written}")
