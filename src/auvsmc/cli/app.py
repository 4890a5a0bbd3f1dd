"""The ``auvsmc`` application: its entry point, and the command modules that register on it.

``reproduce`` and ``simulate`` (:mod:`auvsmc.cli.paper`), for scenario files ``init``,
``validate``, ``run`` and ``compare`` (:mod:`auvsmc.cli.run`), for studies ``montecarlo``,
``sweep`` and ``report`` (:mod:`auvsmc.cli.study`). Bad arguments exit with code 2 and a
one-line message; an invalid scenario file exits with code 2 and every error, one per line;
output files are never overwritten without ``--force``; a run that ends ``singular`` or
``diverged`` still writes its samples and exits with code 1.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from auvsmc.cli.common import app
from auvsmc.errors import AuvsmcError

__all__ = ["app", "main"]

# Each command module registers its commands on ``app`` (``@app.command()``, with ``app`` from
# auvsmc.cli.common or from here) when imported: a new command module is one more name on
# this line. It comes after ``app`` is bound, so that a module may import it from either.
from auvsmc.cli import export, paper, run, study  # noqa: F401
from auvsmc.cli.tune import register_tune  # tune, tune-compare

register_tune(app)


def _print_version(value: bool) -> None:
    if value:
        from auvsmc import __version__

        typer.echo(f"auvsmc {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_print_version, is_eager=True, help="Print the version."
        ),
    ] = False,
) -> None:
    """Sliding-mode trajectory tracking of an AUV in the horizontal plane."""


def _is_address(text: str) -> bool:
    return text == "local" or "://" in text or (":" in text and not text.startswith("-"))


def _dask_flag(argv: list[str]) -> list[str]:
    """``--dask`` alone means a local cluster: give it the value ``local`` (click options take
    a value or none, not an optional one)."""
    out = []
    for i, arg in enumerate(argv):
        out.append(arg)
        if arg == "--dask" and (i + 1 == len(argv) or not _is_address(argv[i + 1])):
            out.append("local")
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``auvsmc`` console script; returns the exit code.

    Usage errors and every :class:`~auvsmc.errors.AuvsmcError` are reported on one line (exit
    code 2; an invalid scenario file, one line per error) instead of click's usage block or a
    traceback.
    """
    argv = _dask_flag(list(sys.argv[1:] if argv is None else argv))
    try:
        code = app(args=argv, standalone_mode=False)
    except (AuvsmcError, OSError) as exc:
        # Every error of the package (a bad argument or file, an output that exists), and an
        # output path that cannot be written (a directory, no access): its message alone.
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
