"""The paper's commands: ``reproduce`` (Figs. 2-10, metrics and claims) and ``simulate`` (one
paper run)."""

from __future__ import annotations

import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError
from rich.markup import escape
from rich.table import Table

from auvsmc.cli.common import (
    UserError,
    app,
    checked_controller,
    console,
    controller_names,
    figure_options,
    one_line,
    reporting_warnings,
    say,
    show,
)
from auvsmc.cli.options import FORMATS, OUT_DIR, STYLE

__all__ = ["reproduce", "simulate"]


class CoefficientChoice(StrEnum):
    printed = "printed"
    table1 = "table1"


@app.command()
def reproduce(
    out: OUT_DIR = Path("results"),
    seed: Annotated[int, typer.Option(min=0, help="Noise seed.")] = 0,
    force: Annotated[bool, typer.Option(help="Overwrite an earlier reproduction.")] = False,
    noise: Annotated[
        bool,
        typer.Option(
            help="Draw the figures from the runs with the paper's 40 dB noise, or (--no-noise) "
            "from the noise-free runs; the claims use both either way."
        ),
    ] = True,
    formats: FORMATS = "png,svg",
    style: STYLE = "screen",
) -> None:
    """Reproduce the paper: figures 2-10, metrics.csv, claims.md (and .tex, .json) in OUT."""
    from auvsmc.paper.reproduce import reproduce as run

    chosen = figure_options(formats, style)
    start = time.perf_counter()
    with console.status("starting (the first run compiles the simulation kernel)") as status:
        result = run(
            out,
            seed=seed,
            progress=lambda msg: status.update(msg),
            force=force,
            noise=noise,
            formats=chosen,
            style=style,
        )
    table = Table(title=f"The paper's claims, measured (details: {escape(str(out / 'claims.md'))})")
    for column in ("claim", "figure", "verdict"):
        table.add_column(column)
    for claim in result.claims:
        table.add_row(claim.id, claim.figure, f"[bold]{claim.verdict}[/bold]")
    show(table)
    say(f"wrote {len(result.files)} files to {out} in {time.perf_counter() - start:.1f} s")


@app.command()
def simulate(
    controller: Annotated[
        str,
        typer.Option(
            help="Controller to run (`auvsmc controllers` lists them).",
            autocompletion=controller_names,
        ),
    ],
    out: Annotated[Path, typer.Option(help="Output file: .csv, .parquet, .nc or .mat.")],
    noise: Annotated[bool, typer.Option(help="40 dB output noise.")] = True,
    disturbance: Annotated[bool, typer.Option(help="Step disturbance on 5 <= t < 10.")] = True,
    variation: Annotated[bool, typer.Option(help="50 % parameter variation.")] = True,
    seed: Annotated[int, typer.Option(min=0, help="Noise seed.")] = 0,
    duration: Annotated[float, typer.Option(help="Duration T (normalized time).")] = 20.0,
    dt: Annotated[float, typer.Option(help="Controller sample time Ts.")] = 1e-3,
    coefficients: Annotated[
        CoefficientChoice, typer.Option(help="Plant coefficient source.")
    ] = CoefficientChoice.printed,
    force: Annotated[bool, typer.Option(help="Overwrite an existing output file.")] = False,
) -> None:
    """Run one controller on the paper scenario and write every signal (SPEC §5 names)."""
    from auvsmc.control.controllers import controller as make_controller
    from auvsmc.io import check_new
    from auvsmc.model.scenario import paper_scenario
    from auvsmc.sim.engine import simulate as run
    from auvsmc.sim.export import SAVE_FORMATS

    if out.suffix.lower() not in SAVE_FORMATS:
        raise UserError(f"--out: must end in {', '.join(SAVE_FORMATS)}, got {str(out)!r}")
    check_new(out, force)
    if duration <= 0 or dt <= 0:
        raise UserError(f"--duration and --dt: must be > 0, got {duration:g} and {dt:g}")
    try:
        scenario = paper_scenario(
            noise=noise,
            disturbance=disturbance,
            variation=variation,
            coefficients=coefficients.value,
            duration=duration,
            ts=dt,
        )
    except ValidationError as exc:
        raise UserError(one_line(exc)) from None
    with reporting_warnings():
        result = run(scenario, make_controller(checked_controller(controller)), seed=seed)
    try:
        result.save(out)
    except ImportError as exc:  # .nc without netCDF4: the message says what to install
        raise UserError(f"--out: {exc}") from None
    say(f"{result.message}; wrote {len(result)} samples to {out}")
    if not result.ok:
        raise typer.Exit(1)
