"""Commands on scenario files and single runs: ``controllers``, ``init``, ``validate``, ``run``,
``compare`` and ``plot``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from auvsmc.cli.common import (
    UserError,
    app,
    code_sources,
    console,
    figure_options,
    load_file,
    metrics_table,
    reporting_warnings,
    say,
    show,
    window_warnings,
)
from auvsmc.cli.options import ALLOW_IMPORT, FORMATS, OUT_DIR, OVERWRITE, STYLE

__all__ = [
    "compare",
    "feasibility_warnings",
    "init",
    "list_controllers",
    "plot",
    "run_file",
    "validate",
]


@app.command(name="controllers")
def list_controllers() -> None:
    """List every registered controller with its parameters and defaults."""
    from auvsmc.control.controllers import CONTROLLERS
    from auvsmc.control.plugins import PLUGIN_ERRORS, plugin_sources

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
        law = (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else cls.__name__
        if name in plugin_sources():
            law += f" (plug-in: {plugin_sources()[name]})"
        table.add_row(escape(name), escape(law), escape(params))
    show(table)
    for name, reason in PLUGIN_ERRORS.items():
        say(f"warning: plug-in law {name!r} not loaded: {reason}", style="yellow")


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
    allow_import: ALLOW_IMPORT = False,
) -> None:
    """Check a scenario file: exit 0 and a summary, or exit 2 and every error. Says which
    code (plug-in laws, module:Class paths) running the file would import."""
    for line in code_sources(file, allow_import):
        say(f"code: {line}")
    from auvsmc.model.scenario import Scenario

    spec = load_file(file, allow_import)
    sc = spec.scenario
    say(f"{file}: valid")
    if isinstance(sc, Scenario):
        _paper_lines(sc, spec.seed)
    else:  # another family says what it is itself
        for line in sc.summary_lines():
            say(f"  {line}")
    say("  controllers: " + (", ".join(spec.controllers) or "none"))
    for ctrl in spec.controllers.values() if getattr(sc, "runs_law", True) else ():
        for reason in ctrl.sampling_warnings(sc.ts):
            say(f"warning: {reason}", style="yellow")
    for reason in window_warnings(spec.metrics, sc.duration):
        say(f"warning: {reason}", style="yellow")
    feasibility_warnings(sc)


def _paper_lines(sc: Any, seed: int) -> None:
    # What `validate` says of a paper-family scenario: sampling, parts, drag, vehicle.
    parts = [
        ("variation", sc.variation is not None),
        ("disturbances", bool(sc.disturbances)),
        ("current", sc.current is not None),
        ("noise", sc.noise is not None),
    ]
    say(
        f"  T = {sc.duration:g}, Ts = {sc.ts:g}, n_sub = {sc.n_sub}, seed {seed}; "
        + ", ".join(f"{name} {'on' if on else 'off'}" for name, on in parts)
    )
    if sc.drag.scale > 0:  # the paper's model has none (Remark 1): said only when it is on
        say(f"  cross-flow drag x{sc.drag.scale:g}, {sc.drag.controller} by the controller")
    vehicle = sc.vehicle
    if vehicle.si or vehicle.thrusters:  # the paper's vehicle: said only when it is another
        size = f"L = {vehicle.length:g} m, U = {vehicle.speed:g} m/s, " if vehicle.si else ""
        say(f"  vehicle in {vehicle.units}: {size}inputs {', '.join(vehicle.inputs)}")
        for line in sc.vehicle_check.lines():
            say(f"  {line}")
    for reason in sc.vehicle_check.warnings():
        say(f"warning: {reason}", style="yellow")


def feasibility_warnings(scenario: Any) -> None:
    """Warn (yellow, one line each) where the reference needs more rudder angle or rate than
    ``[rudders]`` allows (:func:`auvsmc.sim.feasibility.reference_feasibility`)."""
    from auvsmc.sim.feasibility import reference_feasibility

    for demand in reference_feasibility(scenario):
        say(f"warning: {demand.message()}", style="yellow")


@app.command(name="run")
def run_file(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
    out: Annotated[Path, typer.Option(help="Output file: .csv, .parquet, .nc or .mat.")],
    controller: Annotated[
        str | None, typer.Option(help="Controller section of the file (default: the first).")
    ] = None,
    force: Annotated[bool, typer.Option(help="Overwrite an existing output file.")] = False,
    allow_import: ALLOW_IMPORT = False,
) -> None:
    """Run one controller of a scenario file and write every signal (SPEC §5 names)."""

    from auvsmc.io import check_new
    from auvsmc.sim.engine import simulate
    from auvsmc.sim.export import SAVE_FORMATS
    from auvsmc.sim.feasibility import actuators_modelled
    from auvsmc.studies.compare import single_run_metrics

    if out.suffix.lower() not in SAVE_FORMATS:
        raise UserError(f"--out: must end in {', '.join(SAVE_FORMATS)}, got {str(out)!r}")
    if out.resolve() == file.resolve() or (out.exists() and file.exists() and out.samefile(file)):
        raise UserError(f"--out: {str(out)!r} is the scenario file itself; give another file")
    check_new(out, force)
    spec = load_file(file, allow_import)
    ctrl = spec.controller(controller)
    for reason in window_warnings(spec.metrics, spec.scenario.duration):
        say(f"warning: {reason}", style="yellow")
    feasibility_warnings(spec.scenario)
    with reporting_warnings():
        result = simulate(spec.scenario, ctrl, seed=spec.seed)
    try:
        result.save(out)
    except ImportError as exc:  # .nc without netCDF4: the message says what to install
        raise UserError(f"--out: {exc}") from None
    frame = single_run_metrics(spec.metrics, {ctrl.display_name: result})
    where = "the output file holds the signals; `auvsmc compare` tabulates every metric"
    actuated = actuators_modelled(spec.scenario)
    show(metrics_table(frame, f"{file}: {ctrl.display_name}", where, actuated, result.spec))
    say(f"{result.message}; wrote {len(result)} samples to {out}")
    if not result.ok:
        raise typer.Exit(1)


@app.command()
def compare(
    file: Annotated[Path, typer.Argument(help="Scenario file (.toml).")],
    out: OUT_DIR,
    controllers: Annotated[
        str | None,
        typer.Option(help="Comma-separated controller sections (default: all of the file)."),
    ] = None,
    force: OVERWRITE = False,
    formats: FORMATS = "png,svg",
    style: STYLE = "screen",
    allow_import: ALLOW_IMPORT = False,
) -> None:
    """Run several controllers on a scenario file: metrics (terminal; every metric in
    metrics.csv/.json, the headline ones in metrics.md/.tex) and plots (outputs, rudders,
    sliding variables, adaptive gains, path)."""
    from auvsmc.sim.families import spec_for
    from auvsmc.studies.compare import compare as run

    names = [n.strip() for n in controllers.split(",") if n.strip()] if controllers else None
    if controllers is not None and not names:
        raise UserError(f"--controllers: no label in {controllers!r}; give e.g. asmc,blc")
    chosen = figure_options(formats, style)
    spec = load_file(file, allow_import)
    for reason in window_warnings(spec.metrics, spec.scenario.duration):
        say(f"warning: {reason}", style="yellow")
    feasibility_warnings(spec.scenario)
    with console.status("simulating") as status, reporting_warnings():
        comparison = run(
            spec,
            out,
            names,
            force=force,
            formats=chosen,
            style=style,
            progress=lambda msg: status.update(escape(msg)),
        )
    show(
        metrics_table(
            comparison.metrics,
            f"{file}",
            f"every metric: {escape(str(out / 'metrics.csv'))}",
            comparison.actuated,
            spec_for(spec.scenario),
        )
    )
    say(f"wrote {len(comparison.files)} files to {out}")
    for message in comparison.failures:
        say(message)
    if not comparison.ok:
        raise typer.Exit(1)


def _read_frame(path: Path) -> tuple[Any, dict[str, Any]]:
    """The signals table of a result file and its ``auvsmc`` metadata (``{}`` if none).

    Raises
    ------
    UserError
        Naming the file, for anything that is not a table of numbers (empty, not text, not
        Parquet, a column that is not numeric) or metadata that is not a JSON table.
    """
    import json

    import pandas as pd
    import pyarrow as pa

    def refuse(reason: str) -> UserError:
        return UserError(f"RESULT_FILE: {path} is not a result of auvsmc ({reason})")

    meta: Any = {}
    try:
        if path.suffix.lower() == ".parquet":
            import pyarrow.parquet as pq

            raw = (pq.read_schema(path).metadata or {}).get(b"auvsmc")
            frame = pd.read_parquet(path)
            meta = json.loads(raw) if raw else {}
        else:
            frame = pd.read_csv(path)
    except (OSError, ValueError, pa.ArrowException, pd.errors.ParserError) as exc:
        # EmptyDataError, UnicodeDecodeError, JSONDecodeError and ArrowInvalid among them.
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise refuse(f"{type(exc).__name__}: {text}") from None
    if not isinstance(meta, dict):
        raise refuse(f"its 'auvsmc' metadata is a {type(meta).__name__}, not a table")
    if "t" not in frame.columns:
        raise UserError(f"RESULT_FILE: {path} has no column 't'; not a result of auvsmc")
    bad = [str(c) for c in frame.columns if not pd.api.types.is_numeric_dtype(frame[c])]
    if bad:
        raise refuse(f"column {bad[0]!r} is not numeric")
    return frame, meta


def _read_result(path: Path) -> Any:
    """A result file of ``run``/``simulate`` as a :class:`SimulationResult` (its scenario, if
    the Parquet metadata holds it, for the disturbance windows)."""
    from auvsmc.control.controllers import law_class
    from auvsmc.model.scenario import Scenario
    from auvsmc.sim.families import family_named, spec_for
    from auvsmc.sim.result import SimulationResult

    suffix = path.suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise UserError(f"RESULT_FILE: must end in .csv or .parquet, got {str(path)!r}")
    if not path.is_file():
        raise UserError(f"RESULT_FILE: no such file {str(path)!r}")
    frame, meta = _read_frame(path)
    scenario: Any = None
    # The family: the metadata's (a torpedo run's settings name it), else the columns'.
    family = "torpedo" if {"y_e", "cross_track"} <= set(frame.columns) else "paper"
    try:
        settings = dict(meta["settings"]["scenario"])
        family = str(settings.pop("family", "paper"))
        kind = Scenario if family == "paper" else family_named(family).scenario_type
        scenario = kind.model_validate(settings)
    except (KeyError, TypeError, ValueError):
        pass  # a CSV, or settings this version cannot read: the signals still plot
    ctrl = None
    try:
        params = dict(meta["settings"]["controller"])
        ctrl = law_class(params.pop("controller")).model_validate(params)
    except (KeyError, TypeError, ValueError):
        pass  # the title then says "run"
    signals = {str(c): frame[c].to_numpy(dtype=float) for c in frame.columns}
    status, message = meta.get("status", "ok"), meta.get("message", "")
    spec = spec_for(scenario) if scenario is not None else family_named(family).spec
    return SimulationResult(
        signals, str(status), str(message), scenario=scenario, controller=ctrl, spec=spec
    )


@app.command()
def plot(
    result_file: Annotated[Path, typer.Argument(help="Result of run or simulate (.csv/.parquet).")],
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default: the result's).")
    ] = None,
    formats: FORMATS = "png",
    style: STYLE = "screen",
    force: Annotated[bool, typer.Option(help="Overwrite existing figures.")] = False,
) -> None:
    """Plot one run: outputs with references, errors, rudders, sliding variables and the
    controller state, the disturbance window shaded (SimulationResult.plot)."""
    from auvsmc.io import check_new
    from auvsmc.plots.style import figure_style, save_figure

    chosen = figure_options(formats, style)
    directory = out if out is not None else result_file.parent
    for ext in chosen:
        check_new(directory / f"{result_file.stem}.{ext}", force)
    res = _read_result(result_file)
    with figure_style(style):
        written = save_figure(res.plot(), directory, result_file.stem, chosen)
    say("wrote " + ", ".join(map(str, written)))
