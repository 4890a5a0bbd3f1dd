"""Command-line interface, a thin layer over the API.

``reproduce`` (the paper), ``simulate`` (one paper run), for scenario files ``init``,
``validate``, ``run`` and ``compare``, and for studies ``montecarlo``, ``sweep`` and ``report``
(an interrupted study exits with code 130 and continues with ``--resume``). Bad arguments
exit with code 2 and a one-line message; an invalid scenario file exits with code 2 and every
error, one per line; output files are never overwritten without ``--force``; a run that ends
``singular`` or ``diverged`` still writes its samples and exits with code 1.
"""

from __future__ import annotations

import signal
import sys
import time
import warnings
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape
from rich.progress import ProgressColumn, Task
from rich.table import Table
from rich.text import Text

from auvsmc.control.controllers import CONTROLLERS
from auvsmc.files.scenario_file import ConfigError
from auvsmc.io import OutputExistsError
from auvsmc.sim.batch import CHUNK_SIZE

__all__ = ["app", "main"]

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
    force: Annotated[bool, typer.Option(help="Overwrite an earlier reproduction.")] = False,
) -> None:
    """Reproduce the paper: figures 2-10, metrics.csv and claims.md in OUT."""
    from auvsmc.paper.reproduce import reproduce as run

    start = time.perf_counter()
    with console.status("starting (the first run compiles the simulation kernel)") as status:
        result = run(out, seed=seed, progress=lambda msg: status.update(msg), force=force)
    for claim in result.claims:
        console.print(f"  {claim.id} ({claim.figure}): [bold]{claim.verdict}[/bold]")
    say(f"wrote {len(result.files)} files to {out} in {time.perf_counter() - start:.1f} s")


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
    coefficients: Annotated[
        CoefficientChoice, typer.Option(help="Plant coefficient source.")
    ] = CoefficientChoice.printed,
    force: Annotated[bool, typer.Option(help="Overwrite an existing output file.")] = False,
) -> None:
    """Run one controller on the paper scenario and write every signal (SPEC §5 names)."""
    from auvsmc.control.controllers import controller as make_controller
    from auvsmc.io import check_new
    from auvsmc.model.scenario import paper_scenario

    if out.suffix.lower() not in (".csv", ".parquet"):
        raise UserError(f"--out: must end in .csv or .parquet, got {str(out)!r}")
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
        raise UserError(_one_line(exc)) from None
    result = _simulate_reporting(scenario, make_controller(controller.value), seed)
    result.save(out)
    say(f"{result.message}; wrote {len(result)} samples to {out}")
    if not result.ok:
        raise typer.Exit(1)


def _simulate_reporting(scenario: Any, ctrl: Any, seed: int) -> Any:
    """Run one simulation; print its sampling warnings as warnings, not tracebacks."""
    from auvsmc.control.controllers import SamplingWarning
    from auvsmc.sim.engine import simulate as run

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SamplingWarning)
        result = run(scenario, ctrl, seed=seed)
    for warning in caught:
        say(f"warning: {warning.message}", style="yellow")
    return result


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


def _metrics_table(frame: Any, title: str) -> Table:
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


@app.command(name="controllers")
def list_controllers() -> None:
    """List every registered controller with its parameters and defaults."""
    table = Table(title="auvsmc controllers (defaults are the paper's where it gives them)")
    table.add_column("name", no_wrap=True)
    table.add_column("law")
    table.add_column("parameters (default)")
    for name, (cls, defaults) in CONTROLLERS.items():
        ctrl = cls(**defaults)
        params = ", ".join(
            f"{key}={value}"
            for key, value in ctrl.model_dump(mode="json").items()
            if key != "label"
        )
        law = (cls.__doc__ or "").strip().splitlines()[0]
        table.add_row(name, law, params)
    Console(width=None if sys.stdout.isatty() else 160).print(table)


@app.command()
def init(
    file: Annotated[Path, typer.Argument(help="Scenario file to write (.toml).")],
    force: Annotated[bool, typer.Option(help="Overwrite an existing file.")] = False,
) -> None:
    """Write the paper scenario and its four controllers as a commented scenario file."""
    from auvsmc.files.scenario_file import paper_file
    from auvsmc.io import check_new, write_atomic

    write_atomic(check_new(file, force), paper_file())
    say(f"wrote {file}: the paper scenario; edit it, then `auvsmc validate {file}`")


@app.command()
def validate(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
) -> None:
    """Check a scenario file: exit 0 and a summary, or exit 2 and every error."""
    from auvsmc.files.scenario_file import load

    spec = load(file)
    sc = spec.scenario
    parts = [
        ("variation", sc.variation is not None),
        ("disturbances", bool(sc.disturbances)),
        ("current", sc.current is not None),
        ("noise", sc.noise is not None),
    ]
    say(f"{file}: valid")
    say(
        f"  T = {sc.duration:g}, Ts = {sc.ts:g}, n_sub = {sc.n_sub}, seed {spec.seed}; "
        + ", ".join(f"{name} {'on' if on else 'off'}" for name, on in parts)
    )
    say("  controllers: " + (", ".join(spec.controllers) or "none"))
    for ctrl in spec.controllers.values():
        for reason in ctrl.sampling_warnings(sc.ts):
            say(f"warning: {reason}", style="yellow")


@app.command(name="run")
def run_file(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
    out: Annotated[Path, typer.Option(help="Output file, .csv or .parquet.")],
    controller: Annotated[
        str | None, typer.Option(help="Controller section of the file (default: the first).")
    ] = None,
    force: Annotated[bool, typer.Option(help="Overwrite an existing output file.")] = False,
) -> None:
    """Run one controller of a scenario file and write every signal (SPEC §5 names)."""
    import pandas as pd

    from auvsmc.files.scenario_file import load
    from auvsmc.io import check_new

    if out.suffix.lower() not in (".csv", ".parquet"):
        raise UserError(f"--out: must end in .csv or .parquet, got {str(out)!r}")
    check_new(out, force)
    spec = load(file)
    ctrl = spec.controller(controller)
    result = _simulate_reporting(spec.scenario, ctrl, spec.seed)
    result.save(out)
    frame = pd.DataFrame([spec.metrics.summary(result)], index=[ctrl.display_name])
    console.print(_metrics_table(frame, f"{file}: {ctrl.display_name}"))
    say(f"{result.message}; wrote {len(result)} samples to {out}")
    if not result.ok:
        raise typer.Exit(1)


@app.command()
def compare(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
    out: Annotated[Path, typer.Option(help="Output directory.")],
    controllers: Annotated[
        str | None,
        typer.Option(help="Comma-separated controller sections (default: all of the file)."),
    ] = None,
    force: Annotated[bool, typer.Option(help="Overwrite existing outputs.")] = False,
) -> None:
    """Run several controllers on a scenario file: metrics (terminal, CSV, Markdown, JSON)
    and plots (outputs, rudders, sliding variables, adaptive gains, path)."""
    import pandas as pd

    from auvsmc.files.scenario_file import load
    from auvsmc.io import check_new, write_atomic
    from auvsmc.plotting import save_figure
    from auvsmc.sim.figures import COMPARISON_FIGURES, comparison_figures

    spec = load(file)
    names = (
        [n.strip() for n in controllers.split(",") if n.strip()]
        if controllers
        else list(spec.controllers)
    )
    if controllers is not None and not names:
        raise UserError(f"--controllers: no label in {controllers!r}; give e.g. asmc,blc")
    if not names:
        spec.controller()  # raises: the file names no controller
    chosen = {name: spec.controller(name) for name in names}
    outputs = [out / f"metrics.{ext}" for ext in ("csv", "md", "json")]
    figures = [out / f"{stem}.{ext}" for stem in COMPARISON_FIGURES for ext in ("png", "svg")]
    for path in (*outputs, *figures):
        check_new(path, force)
    results = {}
    for name, ctrl in chosen.items():
        with console.status(f"simulating {escape(name)}"):
            results[name] = _simulate_reporting(spec.scenario, ctrl, spec.seed)
    frame = pd.DataFrame([spec.metrics.summary(r) for r in results.values()], index=list(results))
    frame.index.name = "controller"
    console.print(_metrics_table(frame, f"{file}"))
    write_atomic(outputs[0], frame.to_csv())
    write_atomic(outputs[1], frame.to_markdown(floatfmt=".4g") + "\n")
    write_atomic(outputs[2], frame.reset_index().to_json(orient="records", indent=2))
    written = list(outputs)
    with console.status("drawing figures"):
        for stem, fig in comparison_figures(results).items():
            written += save_figure(fig, out, stem)
    say(f"wrote {len(written)} files to {out}")
    failed = [r.message for r in results.values() if not r.ok]
    for message in failed:
        say(message)
    if failed:
        raise typer.Exit(1)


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


# --- studies -----------------------------------------------------------------------------------


class _RateColumn(ProgressColumn):
    """Runs per second of a progress task."""

    def render(self, task: Task) -> Text:
        speed = task.speed
        return Text(f"{speed:,.0f} runs/s" if speed else "… runs/s", style="progress.data.speed")


_STUDY_SHOWN = {
    "rms_y": "rms e_y",
    "rms_psi": "rms e_ψ",
    "chattering_s": "chat. δs",
    "chattering_b": "chat. δb",
    "hf_amplitude_b": "hf amp δb",
}


def _study_table(frame: Any, title: str, point_labels: list[str] | None = None) -> Table:
    table = Table(
        title=escape(title),
        caption="median over finished runs; chat.: chattering "
        "index (total variation / time); report: `auvsmc report`",
    )
    per_point = point_labels is not None and len(point_labels) > 1
    if per_point:  # a sweep: one row per grid point and controller, never pooled
        table.add_column("grid point", overflow="fold")
    table.add_column("controller", overflow="fold", min_width=14)
    table.add_column("runs", justify="right")
    table.add_column("failed", justify="right")
    for label in _STUDY_SHOWN.values():
        table.add_column(label, justify="right", no_wrap=True)
    keys = ["point", "controller"] if per_point else ["controller"]
    for key, group in frame.groupby(keys, sort=per_point):
        ok = group[group["status"] == "ok"]
        cells = [f"{ok[name].median():.3g}" if len(ok) else "–" for name in _STUDY_SHOWN]
        failed = 1.0 - len(ok) / len(group)
        labels = point_labels or []
        head = [labels[int(key[0])], str(key[1])] if per_point else [str(key[0])]
        shown = [escape(h) for h in head]
        table.add_row(*shown, str(len(group)), f"{100 * failed:.1f} %", *cells)
    return table


def _samples(text: str | None, runs: int) -> list[int]:
    """``--trajectories 0-9,42`` as sample indices."""
    if not text:
        return []
    out: list[int] = []
    for part in text.split(","):
        first, sep, last = part.strip().partition("-")
        try:
            lo = int(first)
            hi = int(last) if sep else lo
        except ValueError:
            raise UserError(
                f"--trajectories: expected sample numbers such as 0-9,42, got {part!r}"
            ) from None
        if not 0 <= lo <= hi < runs:
            raise UserError(f"--trajectories: samples must be in 0..{runs - 1}, got {part!r}")
        out += range(lo, hi + 1)
    return sorted(set(out))


def _study_command(
    file: Path,
    out: Path,
    runs: int | None,
    seed: int | None,
    sets: list[str],
    controllers: str | None,
    workers: int | None,
    dask: str | None,
    chunk_size: int,
    resume: bool,
    force: bool,
    trajectories: str | None,
    trajectory_store: Path | None,
    need_axes: bool,
) -> None:
    """Shared body of ``montecarlo`` and ``sweep``."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from auvsmc.files.scenario_file import load
    from auvsmc.files.sections import parse_set
    from auvsmc.io import DirectoryLockedError
    from auvsmc.studies.storage import StudyMismatchError, read_results
    from auvsmc.studies.study import Study, check_study_run, dask_executor, run_study

    if resume and force:
        raise UserError("--resume and --force: give one (continue the study, or start again)")
    if workers is not None and workers < 1:
        raise UserError(f"--workers: must be >= 1, got {workers}")
    if chunk_size < 1:
        raise UserError(f"--chunk-size: must be >= 1, got {chunk_size}")
    spec = load(file)
    doc = spec.document()
    try:
        axes = [parse_set(text, doc, spec.controllers) for text in sets]
        labels = [n.strip() for n in controllers.split(",") if n.strip()] if controllers else None
        study = Study(spec, runs=runs, seed=seed, axes=axes, controllers=labels)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if need_axes and not study.axes:
        raise UserError("sweep: no axis; give --set PATH=V1,V2,... (or a [sweep] section)")
    samples = _samples(trajectories, study.runs)
    if samples and trajectory_store is None:
        raise UserError("--trajectories: give the store with --trajectory-store PATH.zarr")
    try:  # every refusal comes before the plan is printed
        check_study_run(
            study,
            out,
            workers=workers,
            chunk_size=chunk_size,
            resume=resume,
            force=force,
            trajectories=trajectory_store,
            trajectory_samples=samples,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    for reason in study.sampling_warnings():
        say(f"warning: {reason}", style="yellow")
    say(
        f"{file}: {study.n_runs:,} runs = {study.n_points} grid point(s) x {study.runs:,} "
        f"sample(s) x {len(study.labels)} controller(s); study seed {study.seed}"
    )
    state = {"done": 0, "total": study.n_runs}
    columns = (
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        _RateColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )
    start = time.perf_counter()
    with Progress(*columns, console=console, transient=False) as bar:
        task = bar.add_task("runs", total=study.n_runs)

        def progress(done: int, total: int) -> None:
            if interrupted:  # Ctrl-C stops here, after a stored chunk, never mid-write
                raise KeyboardInterrupt
            state.update(done=done, total=total)
            bar.update(task, completed=done, total=total)

        options: dict[str, Any] = {
            "workers": workers,
            "chunk_size": chunk_size,
            "resume": resume,
            "force": force,
            "trajectories": trajectory_store,
            "trajectory_samples": samples,
            "progress": progress,
        }
        interrupted: list[int] = []

        def on_interrupt(signum: int, frame: Any) -> None:
            # Raising KeyboardInterrupt anywhere (e.g. inside the progress bar's lock) can
            # deadlock the bar's refresh thread; the first Ctrl-C asks, the second forces.
            if interrupted:
                raise KeyboardInterrupt
            interrupted.append(signum)

        previous = signal.signal(signal.SIGINT, on_interrupt)
        try:
            if dask is not None:
                bar.update(task, description="starting Dask")
                with dask_executor(None if dask == "local" else dask, workers) as executor:
                    bar.update(task, description="runs")
                    outcome = run_study(study, out, executor=executor, **options)
            else:
                outcome = run_study(study, out, **options)
        except (StudyMismatchError, ImportError, ValueError, DirectoryLockedError) as exc:
            raise UserError(str(exc)) from None
        except OutputExistsError:
            raise
        except KeyboardInterrupt:
            bar.stop()
            say(
                f"interrupted: {state['done']:,} of {state['total']:,} runs are stored in {out}"
                "; run the same command with --resume to finish"
            )
            raise typer.Exit(130) from None
        except Exception as exc:
            bar.stop()
            say(f"stopped: {type(exc).__name__}: {exc}", style="red")
            if (out / "_study.json").is_file():  # only then is there something to resume
                say(
                    f"{state['done']:,} of {state['total']:,} runs are stored in {out}; run "
                    "the same command with --resume to finish"
                )
            raise typer.Exit(1) from None
        finally:
            signal.signal(signal.SIGINT, previous)
    elapsed = time.perf_counter() - start
    frame = read_results(out)
    labels = study.definition.point_labels(short=True)
    console.print(_study_table(frame, f"{file}: {len(frame):,} runs", labels))
    rate = outcome.computed / elapsed if elapsed > 0 else 0.0
    say(
        f"computed {outcome.computed:,} runs in {elapsed:.1f} s ({rate:,.0f} runs/s); "
        f"{outcome.done:,} of {outcome.total:,} are in {out}"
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
_RESUME = Annotated[bool, typer.Option(help="Continue the study in OUT: run only what is missing.")]
_FORCE = Annotated[bool, typer.Option(help="Replace existing results.")]
_TRAJ = Annotated[
    str | None,
    typer.Option("--trajectories", help="Samples whose full signals to keep, e.g. 0-9,42."),
]
_STORE = Annotated[Path | None, typer.Option(help="Zarr store of the trajectories (.zarr).")]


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
    resume: _RESUME = False,
    force: _FORCE = False,
    trajectories: _TRAJ = None,
    trajectory_store: _STORE = None,
) -> None:
    """Monte Carlo study: the file's controllers on RUNS samples of its [uncertainty] and
    noise; one row per run, stored chunk by chunk (Ctrl-C, then --resume, loses nothing)."""
    from auvsmc.files.scenario_file import load

    if runs is None and load(file).study.runs is None:
        raise UserError("--runs: give the number of samples (or [study] runs in the file)")
    _study_command(
        file,
        out,
        runs,
        seed,
        [],
        controllers,
        workers,
        dask,
        chunk_size,
        resume,
        force,
        trajectories,
        trajectory_store,
        need_axes=False,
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
    resume: _RESUME = False,
    force: _FORCE = False,
    trajectories: _TRAJ = None,
    trajectory_store: _STORE = None,
) -> None:
    """Sweep: the file's controllers on a full grid of field values (times RUNS Monte Carlo
    samples); one row per run, stored chunk by chunk."""
    _study_command(
        file,
        out,
        runs,
        seed,
        list(set_ or []),
        controllers,
        workers,
        dask,
        chunk_size,
        resume,
        force,
        trajectories,
        trajectory_store,
        need_axes=True,
    )


@app.command()
def report(
    results: Annotated[Path, typer.Argument(help="Results of montecarlo or sweep.")],
    out: Annotated[Path, typer.Option(help="Output directory.")],
    violin: Annotated[bool, typer.Option(help="Violin plots instead of box plots.")] = False,
    force: Annotated[bool, typer.Option(help="Overwrite existing outputs.")] = False,
) -> None:
    """Report of a study: statistics and failure rates per controller and grid point, box
    plots, the noise-sensitivity curve (when an SNR is swept) and a Markdown summary."""
    from auvsmc.studies.report import write_report
    from auvsmc.studies.storage import StudyMismatchError

    try:
        with console.status("writing the report"):
            written = write_report(results, out, force=force, violin=violin)
    except (StudyMismatchError, ValueError) as exc:
        raise UserError(str(exc)) from None
    say(f"wrote {len(written)} files to {out} (start with {out / 'summary.md'})")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``auvsmc`` console script; returns the exit code.

    Usage errors are reported on one line (exit code 2) instead of click's usage block.
    """
    argv = _dask_flag(list(sys.argv[1:] if argv is None else argv))
    try:
        code = app(args=argv, standalone_mode=False)
    except (UserError, ConfigError, OutputExistsError) as exc:
        typer.echo(f"auvsmc: error: {exc}", err=True)
        return 2
    except OSError as exc:  # an output path that cannot be written (a directory, no access)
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
