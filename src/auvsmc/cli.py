"""Command-line interface: ``auvsmc reproduce`` and ``auvsmc simulate`` (a thin layer over the API).

Bad arguments exit with code 2 and a one-line message; a run that ends ``singular`` or
``diverged`` still writes its samples and exits with code 1.
"""

from __future__ import annotations

import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError
from rich.console import Console

__all__ = ["app", "main"]

app = typer.Typer(
    name="auvsmc",
    help="Sliding-mode trajectory tracking of an AUV in the horizontal plane.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
console = Console(stderr=True)


class ControllerName(StrEnum):
    asmc = "asmc"
    blc = "blc"
    bartoszewicz_1 = "bartoszewicz-1"
    bartoszewicz_2 = "bartoszewicz-2"


class CoefficientChoice(StrEnum):
    printed = "printed"
    table1 = "table1"


class UserError(Exception):
    """An error in the user's input: reported on one line, exit code 2."""


def _one_line(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        parts.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(parts)


@app.command()
def reproduce(
    out: Annotated[Path, typer.Option(help="Output directory.")] = Path("results"),
    seed: Annotated[int, typer.Option(min=0, help="Noise seed.")] = 0,
) -> None:
    """Reproduce the paper: figures 2-10, metrics.csv and claims.md in OUT."""
    from auvsmc.reproduce import reproduce as run

    start = time.perf_counter()
    with console.status("starting (the first run compiles the simulation kernel)") as status:
        result = run(out, seed=seed, progress=lambda msg: status.update(msg))
    for claim in result.claims:
        console.print(f"  {claim.id} ({claim.figure}): [bold]{claim.verdict}[/bold]")
    console.print(f"wrote {len(result.files)} files to {out} in "
                  f"{time.perf_counter() - start:.1f} s")


@app.command()
def simulate(
    controller: Annotated[ControllerName, typer.Option(help="Controller to run.")],
    out: Annotated[Path, typer.Option(help="Output file, .csv or .parquet.")],
    noise: Annotated[bool, typer.Option(help="40 dB output noise.")] = True,
    disturbance: Annotated[bool, typer.Option(help="Step disturbance on 5 <= t < 10.")] = True,
    variation: Annotated[bool, typer.Option(help="50 % parameter variation.")] = True,
    seed: Annotated[int, typer.Option(min=0, help="Noise seed.")] = 0,
    duration: Annotated[float, typer.Option(help="Duration T (normalized time).")] = 20.0,
    dt: Annotated[float, typer.Option(help="Controller sample time Ts.")] = 1e-3,
    coefficients: Annotated[CoefficientChoice, typer.Option(
        help="Plant coefficient source.")] = CoefficientChoice.printed,
) -> None:
    """Run one controller on the paper scenario and write every signal (SPEC §5 names)."""
    from auvsmc.controllers import controller as make_controller
    from auvsmc.engine import simulate as run
    from auvsmc.scenario import paper_scenario

    if out.suffix.lower() not in (".csv", ".parquet"):
        raise UserError(f"--out: must end in .csv or .parquet, got {str(out)!r}")
    if duration <= 0 or dt <= 0:
        raise UserError(f"--duration and --dt: must be > 0, got {duration:g} and {dt:g}")
    try:
        scenario = paper_scenario(noise=noise, disturbance=disturbance, variation=variation,
                                  coefficients=coefficients.value, duration=duration, ts=dt)
    except ValidationError as exc:
        raise UserError(_one_line(exc)) from None
    result = run(scenario, make_controller(controller.value), seed=seed)
    out.parent.mkdir(parents=True, exist_ok=True)
    result.save(out)
    console.print(f"{result.message}; wrote {len(result)} samples to {out}", highlight=False,
                  soft_wrap=True)
    if not result.ok:
        raise typer.Exit(1)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``auvsmc`` console script; returns the exit code.

    Usage errors are reported on one line (exit code 2) instead of click's usage block.
    """
    try:
        code = app(args=argv, standalone_mode=False)
    except UserError as exc:
        typer.echo(f"auvsmc: error: {exc}", err=True)
        return 2
    except typer.Abort:
        typer.echo("auvsmc: aborted", err=True)
        return 130
    except Exception as exc:
        # click's exceptions (vendored by recent typer, so matched by their interface).
        if type(exc).__name__ == "NoArgsIsHelpError":
            exc.show()  # type: ignore[attr-defined]
            return 0
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            message = " ".join(exc.format_message().replace("Value error, ", "").split())
            typer.echo(f"auvsmc: error: {message}", err=True)
            return int(exc.exit_code)
        raise
    return code if isinstance(code, int) else 0


if __name__ == "__main__":
    sys.exit(main())
