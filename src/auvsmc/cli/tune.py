"""``auvsmc tune`` (robust tuning with optuna, :mod:`auvsmc.tuning`) and ``auvsmc tune-compare``
(several laws' Pareto fronts on one figure). Registered on the app by :func:`register_tune`.

Bad input exits with code 2 naming the field, before anything runs; Ctrl-C stops after the
trial being told (a second one at once), exits with code 130, and ``--resume`` continues the
same study. A tune whose every trial failed writes its tables (no figures), says why on one
line (``all N trials failed: REASON``) and exits with code 1, as a failed ``run`` does.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from auvsmc.cli.common import Throughput
from auvsmc.cli.options import out_path

__all__ = ["register_tune"]

_console = Console(
    stderr=True, width=None if sys.stderr.isatty() else 100
)  # = cli.common.PIPE_WIDTH


def _say(text: str, style: str | None = None) -> None:
    _console.print(text, markup=False, highlight=False, soft_wrap=True, style=style)


def _fail(message: str) -> typer.Exit:
    typer.echo(f"auvsmc: error: {message}", err=True)
    return typer.Exit(2)


def _optuna() -> None:
    try:
        import optuna
    except ImportError:
        raise _fail("auvsmc tune needs optuna: pip install 'auvsmc[tune]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)


class _TrialsBar:
    """The progress bar of ``tune``: trials, best so far, runs/s, elapsed and time left."""

    def __init__(self) -> None:
        columns = (
            TextColumn("trials"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("best {task.fields[best]}"),
            TextColumn("{task.fields[rate]} runs/s"),
            TimeElapsedColumn(),
            TextColumn("left"),
            TimeRemainingColumn(),
        )
        self.bar = Progress(*columns, console=_console, transient=False)
        self.task = self.bar.add_task("trials", total=None, best="-", rate="…")
        self.done = 0
        self.throughput = Throughput()

    def ready(self, settings: Any) -> None:
        # Shown only once every check passed: bad input gets its error alone.
        self.bar.update(self.task, total=settings.trials)
        self.bar.start()
        self.throughput.restart()

    def progress(self, done: int, total: int, best: float, runs: int) -> None:
        self.done = done
        self.throughput.update(runs)
        self.bar.update(
            self.task,
            completed=done,
            total=total,
            best=f"{best:.4g}",
            rate=self.throughput.text(),
        )

    def stop(self) -> None:
        if self.bar.live.is_started:  # stopping a bar never shown prints an empty line
            self.bar.stop()


def _window_warnings(file: Path) -> None:
    """Warn, before any trial, where a metric window starts past the end of the run: an
    objective on it is NaN in every trial (``all N trials failed`` would come only after)."""
    from auvsmc.cli.common import load_file, window_warnings
    from auvsmc.errors import AuvsmcError

    try:
        source = load_file(file, allow_import=False)
    except AuvsmcError:
        return  # tune() reports the file's problem in its own words
    for reason in window_warnings(source.metrics, source.scenario.duration):
        _say(f"warning: {reason}", style="yellow")


#: The output directory of ``tune``.
TUNE_OUT = Annotated[
    Path,
    typer.Option(
        help="Output directory (study.db, trials.csv, best.toml, ...).",
        parser=out_path,
        metavar="<path>",
    ),
]


def tune_command(
    file: Annotated[
        Path, typer.Argument(help="Scenario file (.toml) with [uncertainty] and [tune].")
    ],
    out: TUNE_OUT,
    controller: Annotated[
        str | None, typer.Option(help="Tuned controller label ([tune] controller).")
    ] = None,
    trials: Annotated[int | None, typer.Option(min=1, help="Trials ([tune] trials).")] = None,
    samples: Annotated[
        int | None, typer.Option(min=1, help="Samples per trial ([tune] samples).")
    ] = None,
    holdout: Annotated[
        int | None, typer.Option(min=0, help="Holdout samples ([tune] holdout).")
    ] = None,
    seed: Annotated[int | None, typer.Option(min=0, help="Seed ([tune] seed).")] = None,
    storage: Annotated[
        str | None, typer.Option(help="optuna RDB URL (default sqlite:///OUT/study.db).")
    ] = None,
    workers: Annotated[int, typer.Option(min=1, help="Processes running a trial's samples.")] = 1,
    resume: Annotated[bool, typer.Option(help="Continue the study in OUT up to --trials.")] = False,
    force: Annotated[bool, typer.Option(help="Replace the study and outputs in OUT.")] = False,
) -> None:
    """Tune a controller's gains under Monte Carlo with optuna ([tune] section of FILE)."""
    _optuna()
    from auvsmc.cli.common import deferred_interrupt
    from auvsmc.errors import AuvsmcError
    from auvsmc.tuning import tune

    _window_warnings(file)
    bar = _TrialsBar()
    options = {k: v for k, v in {"holdout": holdout, "seed": seed}.items() if v is not None}

    def progress(done: int, total: int, best: float, runs: int) -> None:
        bar.progress(done, total, best, runs)
        if interrupted:  # Ctrl-C came: stop here, with the trial told and stored
            raise KeyboardInterrupt

    try:
        with deferred_interrupt() as interrupted:
            _, frame = tune(
                file,
                controller,
                trials=trials,
                samples=samples,
                storage=storage,
                out=out,
                workers=workers,
                resume=resume,
                force=force,
                progress=progress,
                on_ready=bar.ready,
                **options,
            )
    except AuvsmcError as exc:
        raise _fail(str(exc)) from None
    except KeyboardInterrupt:
        bar.stop()
        _say(
            f"interrupted: {bar.done} trials are stored in {out}; run the same command "
            "with --resume to finish (the trials that were running run again)"
        )
        raise typer.Exit(130) from None
    finally:
        bar.stop()
    from auvsmc.tuning.results import all_failed

    if failed := all_failed(frame):  # the tables are written (no figures): like `run`, exit 1
        typer.echo(f"auvsmc: {failed}; the tables are in {out} (no figures)", err=True)
        raise typer.Exit(1)
    _say(
        f"{len(frame)} trials in {out}; best gains in {out / 'best.toml'}, "
        f"report in {out / 'report.md'}"
    )


def tune_compare_command(
    dirs: Annotated[list[Path], typer.Argument(help="Tuning directories (multi-objective runs).")],
    out: Annotated[
        Path, typer.Option(help="Figure of the fronts (.png, .pdf, .svg ...); a .md table beside.")
    ],
    levels: Annotated[int, typer.Option(min=1, help="Tracking levels of the table.")] = 5,
    force: Annotated[bool, typer.Option(help="Overwrite the figure and its table.")] = False,
) -> None:
    """Overlay several laws' tracking-vs-chattering fronts (on their holdout samples)."""
    _optuna()
    from auvsmc.tuning.compare import compare_fronts

    try:
        written = compare_fronts(dirs, out, levels, force)
    except (OSError, ValueError, KeyError) as exc:
        raise _fail(str(exc)) from None
    _say(f"wrote {', '.join(map(str, written))}")


def register_tune(app: typer.Typer) -> None:
    """Add ``tune`` and ``tune-compare`` to the ``auvsmc`` app."""
    app.command(name="tune")(tune_command)
    app.command(name="tune-compare")(tune_compare_command)
