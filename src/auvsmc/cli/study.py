"""Study commands: ``montecarlo`` and ``sweep`` (stored chunk by chunk, resumable) and
``report``. An interrupted study exits with code 130 and continues with ``--resume``."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.text import Text

from auvsmc.cli.common import (
    Throughput,
    UserError,
    app,
    console,
    deferred_interrupt,
    figure_options,
    load_file,
    say,
    show,
    window_warnings,
)
from auvsmc.cli.options import ALLOW_IMPORT, FORMATS, OUT_DIR, OVERWRITE, STYLE
from auvsmc.cli.study_plan import StudyOptions, plan_study
from auvsmc.cli.study_tables import failures_table, ranking_table, study_table
from auvsmc.errors import AuvsmcError
from auvsmc.sim.defaults import CHUNK_SIZE, DEFAULT_LANES

__all__ = ["StudyOptions", "montecarlo", "report", "sweep"]


class _RateColumn(ProgressColumn):
    """Runs per second of a progress task: its ``rate`` field, from :class:`Throughput`."""

    def render(self, task: Task) -> Text:
        return Text(f"{task.fields.get('rate', '…')} runs/s", style="progress.data.speed")


@contextmanager
def _progress_bar(total: int) -> Iterator[tuple[Progress, Any]]:
    columns = (
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        _RateColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=console, transient=False) as bar:
        yield bar, bar.add_task("runs", total=total, rate="…")


def _execute(
    study: Any,
    opts: StudyOptions,
    samples: list[int],
    progress: Callable[[int, int], None],
    started: Callable[[], None],
) -> Any:
    """Run the study (locally or on Dask, calling ``started`` once its cluster is up); the
    outcome of :func:`run_study`."""
    from auvsmc.studies.study import dask_executor, run_study

    options: dict[str, Any] = {
        "workers": opts.workers,
        "chunk_size": opts.chunk_size,
        "engine": opts.engine,
        "lanes": opts.lanes,
        "resume": opts.resume,
        "force": opts.force,
        "trajectories": opts.trajectory_store,
        "trajectory_samples": samples,
        "progress": progress,
        **opts.limits(),
    }
    if opts.dask is None:
        return run_study(study, opts.out, **options)
    address = None if opts.dask == "local" else opts.dask
    with dask_executor(address, opts.workers) as executor:
        started()
        return run_study(study, opts.out, executor=executor, **options)


def _say_stored(out: Path) -> None:
    """After a failure: how many runs are on disk (counted there, not what this command
    stored: it may have failed before its first chunk, on a complete study), and whether
    ``--resume`` has anything left to do."""
    from auvsmc.studies.storage import count_stored

    counts = count_stored(out)
    if counts is None:  # no study there: nothing to resume
        return
    stored, total = counts
    if stored >= total:
        say(f"all {total:,} runs are stored in {out}; the study is complete")
    else:
        say(
            f"{stored:,} of {total:,} runs are stored in {out}; run the same command with "
            "--resume to finish"
        )


def _study_command(opts: StudyOptions) -> None:
    """Shared body of ``montecarlo`` and ``sweep``."""
    from auvsmc.studies.storage import read_results

    study, samples = plan_study(opts)
    for reason in study.sampling_warnings():
        say(f"warning: {reason}", style="yellow")
    # A metric window past the end gives NaN in every run (the study would say so only after).
    base_duration = study.source.scenario.duration
    durations = sorted({float(point.get("duration", base_duration)) for point in study.points})
    for reason in dict.fromkeys(
        r for duration in durations for r in window_warnings(study.source.metrics, duration)
    ):
        say(f"warning: {reason}", style="yellow")
    say(
        f"{opts.file}: {study.n_runs:,} runs = {study.n_points} grid point(s) x "
        f"{study.runs:,} sample(s) x {len(study.labels)} controller(s); study seed {study.seed}"
    )
    state: dict[str, Any] = {"done": 0, "total": study.n_runs, "first": None}
    throughput = Throughput()
    with _progress_bar(study.n_runs) as (bar, task), deferred_interrupt() as interrupted:

        def progress(done: int, total: int) -> None:
            if interrupted:  # Ctrl-C stops here, after a stored chunk
                raise KeyboardInterrupt
            state.update(done=done, total=total)
            if state["first"] is None:  # the first call: the runs stored before this command
                state["first"] = done
            throughput.update(done - state["first"])
            bar.update(task, completed=done, total=total, rate=throughput.text())

        def started() -> None:
            bar.update(task, description="runs")

        try:
            if opts.dask is not None:
                bar.update(task, description="starting Dask")
            outcome = _execute(study, opts, samples, progress, started)
            # The bar's last rate is the summary's: both from this one update.
            throughput.update(outcome.computed)
            bar.update(task, rate=throughput.text())
        except (AuvsmcError, ImportError, ValueError) as exc:
            raise UserError(str(exc)) from None
        except KeyboardInterrupt:
            bar.stop()
            stored = f"{state['done']:,} of {state['total']:,} runs are stored in {opts.out}"
            say(f"interrupted: {stored}; run the same command with --resume to finish")
            raise typer.Exit(130) from None
        except Exception as exc:
            bar.stop()
            say(f"stopped: {type(exc).__name__}: {exc}", style="red")
            _say_stored(opts.out)
            raise typer.Exit(1) from None
    frame = read_results(opts.out)
    labels = study.definition.point_labels(short=True)
    show(study_table(frame, f"{opts.file}: {len(frame):,} runs", labels, study.definition.spec))
    say(
        f"computed {outcome.computed:,} runs in {throughput.elapsed:.1f} s "
        f"({throughput.text()} runs/s); "
        f"{outcome.done:,} of {outcome.total:,} are in {opts.out}"
    )


_FILE = Annotated[Path, typer.Argument(help="Scenario file (.toml) with its [uncertainty].")]
_OUT = Annotated[Path, typer.Option(help="Results: a Parquet dataset directory.")]
_SEED = Annotated[
    int | None,
    typer.Option(min=0, help="Study seed (default: [study] seed, else the file's seed)."),
]
_CONTROLLERS = Annotated[
    str | None, typer.Option(help="Comma-separated controller sections (default: all of the file).")
]
_WORKERS = Annotated[int | None, typer.Option(help="Worker processes (default: every core).")]
_DASK = Annotated[
    str | None,
    typer.Option(
        help="Run on Dask: alone, a local cluster; with tcp://HOST:PORT, that cluster "
        "(pip install 'auvsmc[dask]')."
    ),
]
_CHUNK = Annotated[int, typer.Option(help="Runs per task.")]


class EngineChoice(StrEnum):
    """``--engine``: the lane engine for metric-only runs, or every run on its own."""

    lanes = "lanes"
    scalar = "scalar"


_ENGINE = Annotated[
    EngineChoice,
    typer.Option(
        help="lanes: the runs a lane can hold (built-in laws; the paper's vehicle with ideal "
        "rudders, or a torpedo AUV), LANES at a time, their metrics in the loop; scalar: every "
        "run on its own (tables agree to 1e-10)."
    ),
]
_LANES = Annotated[int, typer.Option(help="Runs per lane batch (--engine lanes).")]
_RESUME = Annotated[bool, typer.Option(help="Continue the study in OUT: run only what is missing.")]
_FORCE = Annotated[bool, typer.Option(help="Replace existing results.")]
_TRAJ = Annotated[
    str | None,
    typer.Option("--trajectories", help="Samples whose full signals to keep, e.g. 0-9,42."),
]
_STORE = Annotated[Path | None, typer.Option(help="Zarr store of the trajectories (.zarr).")]
_MAX_MEMORY = Annotated[
    str | None,
    typer.Option(
        help="Most memory the results table may take, e.g. 8G (default: the memory "
        "available); a larger study is refused before it starts, with the estimate."
    ),
]
_MAX_DISK = Annotated[
    str | None,
    typer.Option(
        help="Most disk space the results and trajectories may take, e.g. 50G (default: the "
        "free space); a larger study is refused before it starts, with the estimate."
    ),
]


@app.command()
def montecarlo(
    file: _FILE,
    out: _OUT,
    runs: Annotated[
        int | None, typer.Option(min=1, help="Monte Carlo samples (default: [study] runs).")
    ] = None,
    seed: _SEED = None,
    controllers: _CONTROLLERS = None,
    workers: _WORKERS = None,
    dask: _DASK = None,
    chunk_size: _CHUNK = CHUNK_SIZE,
    engine: _ENGINE = EngineChoice.lanes,
    lanes: _LANES = DEFAULT_LANES,
    resume: _RESUME = False,
    force: _FORCE = False,
    trajectories: _TRAJ = None,
    trajectory_store: _STORE = None,
    max_memory: _MAX_MEMORY = None,
    max_disk: _MAX_DISK = None,
    allow_import: ALLOW_IMPORT = False,
) -> None:
    """Monte Carlo study: the file's controllers on RUNS samples of its [uncertainty] and
    noise; one row per run, stored chunk by chunk (Ctrl-C, then --resume, loses nothing)."""
    if runs is None and load_file(file, allow_import).study.runs is None:
        raise UserError("--runs: give the number of samples (or [study] runs in the file)")
    _study_command(
        StudyOptions(
            file,
            out,
            runs=runs,
            seed=seed,
            controllers=controllers,
            workers=workers,
            dask=dask,
            chunk_size=chunk_size,
            engine=engine.value,
            lanes=lanes,
            resume=resume,
            force=force,
            trajectories=trajectories,
            trajectory_store=trajectory_store,
            allow_import=allow_import,
            max_memory=max_memory,
            max_disk=max_disk,
        )
    )


@app.command()
def sweep(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
    out: _OUT,
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            help="PATH=V1,V2,... (repeatable; full grid). PATH1,PATH2=... sets several "
            "fields to the same value.",
        ),
    ] = None,
    runs: Annotated[
        int | None,
        typer.Option(
            min=1, help="Monte Carlo samples per grid point (default: [study] runs, else 1)."
        ),
    ] = None,
    seed: _SEED = None,
    controllers: _CONTROLLERS = None,
    workers: _WORKERS = None,
    dask: _DASK = None,
    chunk_size: _CHUNK = CHUNK_SIZE,
    engine: _ENGINE = EngineChoice.lanes,
    lanes: _LANES = DEFAULT_LANES,
    resume: _RESUME = False,
    force: _FORCE = False,
    trajectories: _TRAJ = None,
    trajectory_store: _STORE = None,
    max_memory: _MAX_MEMORY = None,
    max_disk: _MAX_DISK = None,
    allow_import: ALLOW_IMPORT = False,
) -> None:
    """Sweep: the file's controllers on a full grid of field values (times RUNS Monte Carlo
    samples); one row per run, stored chunk by chunk."""
    _study_command(
        StudyOptions(
            file,
            out,
            runs=runs,
            seed=seed,
            sets=list(set_ or []),
            controllers=controllers,
            workers=workers,
            dask=dask,
            chunk_size=chunk_size,
            engine=engine.value,
            lanes=lanes,
            resume=resume,
            force=force,
            trajectories=trajectories,
            trajectory_store=trajectory_store,
            need_axes=True,
            allow_import=allow_import,
            max_memory=max_memory,
            max_disk=max_disk,
        )
    )


_POLICY = Annotated[
    str,
    typer.Option(
        "--failures",
        help="Failure policy: last (a failed run counts as +inf and ranks last) or exclude "
        "(statistics over the finished runs; every table says over how many).",
    ),
]


@app.command()
def report(
    results: Annotated[Path, typer.Argument(help="Results of montecarlo or sweep.")],
    out: OUT_DIR,
    violin: Annotated[bool, typer.Option(help="Violin plots instead of box plots.")] = False,
    failures: _POLICY = "last",
    force: OVERWRITE = False,
    formats: FORMATS = "png,svg",
    style: STYLE = "screen",
) -> None:
    """Report of a study: failure rates with intervals per controller and grid point, what
    drives them, statistics under a stated failure policy, rank probabilities, paired
    comparisons, box plots, metrics against each swept value, the noise-sensitivity curve
    (when an SNR is swept), a LaTeX table of the headline medians and a Markdown summary."""
    from auvsmc.plots.style import figure_style
    from auvsmc.studies.report import analyse, write_report
    from auvsmc.studies.statistics import POLICIES

    if failures not in POLICIES:
        raise UserError(f"--failures: must be one of {', '.join(POLICIES)}, got {failures!r}")
    chosen = figure_options(formats, style)
    try:
        with console.status("writing the report"), figure_style(style):
            analysis = analyse(results, failures)
            written = write_report(
                results, out, force=force, violin=violin, formats=chosen, analysis=analysis
            )
    except (AuvsmcError, ValueError) as exc:
        raise UserError(str(exc)) from None
    show(failures_table(analysis))
    show(ranking_table(analysis))
    if analysis.driver is not None:
        say(analysis.driver.sentence().replace("`", ""))
    say(f"wrote {len(written)} files to {out} (start with {out / 'summary.md'})")
