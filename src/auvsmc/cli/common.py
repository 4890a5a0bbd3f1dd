"""What every command module shares: the typer ``app`` the commands register on, the consoles
(results to stdout, progress and diagnostics to stderr), user errors and the metric tables.

A command module imports :data:`app` from here and decorates its commands with
``@app.command()``; :mod:`auvsmc.cli.app` imports each command module once, which registers
its commands.
"""

from __future__ import annotations

import math
import signal
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from auvsmc.errors import UserError

if TYPE_CHECKING:
    from auvsmc.model.spec import ModelSpec

__all__ = [
    "PIPE_WIDTH",
    "Throughput",
    "UserError",
    "app",
    "checked_controller",
    "code_sources",
    "console",
    "controller_names",
    "deferred_interrupt",
    "figure_options",
    "load_file",
    "metrics_table",
    "one_line",
    "reporting_warnings",
    "say",
    "show",
    "time_note",
    "window_warnings",
]

app = typer.Typer(
    name="auvsmc",
    help="Sliding-mode trajectory tracking of an AUV in the horizontal plane.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    # Help texts are plain text: "[uncertainty]" and "auvsmc[dask]" are words, not Rich markup.
    rich_markup_mode=None,
)
#: Columns of a table or line when the output is not a terminal (a log, a pipe, a file): the
#: width of a review or a mail, where a wider table would wrap line by line.
PIPE_WIDTH = 100
console = Console(stderr=True, width=None if sys.stderr.isatty() else PIPE_WIDTH)


def show(renderable: Any) -> None:
    """Print a result (a table, a verdict) to stdout, so that ``> file`` captures it.

    On a terminal it fits the terminal; in a pipe or a file it fits :data:`PIPE_WIDTH`
    columns (long cells fold inside their column).
    """
    width = None if sys.stdout.isatty() else PIPE_WIDTH
    if width is not None and isinstance(renderable, Table):
        renderable.collapse_padding = True  # one space between cells, not two: 9 columns fit
    Console(highlight=False, width=width).print(renderable)


def say(text: str, style: str | None = None) -> None:
    """Print a line that may hold user text (file names, labels): never read as markup."""
    console.print(text, markup=False, highlight=False, soft_wrap=True, style=style)


def controller_names() -> list[str]:
    """The registered controllers, the choices of ``--controller`` (its shell completion and
    its check): read from the registry when a command runs, not when the command line is
    imported, because the registry imports numba (most of a second) and ``auvsmc --help``
    and most commands do not need it."""
    from auvsmc.control.controllers import CONTROLLERS

    return list(CONTROLLERS)


def checked_controller(name: str) -> str:
    """``name`` if it is a registered controller, else a :class:`UserError` naming the
    choices."""
    known = controller_names()
    if name not in known:
        raise UserError(f"--controller: must be one of {', '.join(known)}, got {name!r}")
    return name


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
    from auvsmc.errors import SamplingWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SamplingWarning)
        yield
    for warning in caught:
        say(f"warning: {warning.message}", style="yellow")


@contextmanager
def deferred_interrupt() -> Iterator[list[int]]:
    """Ctrl-C during the block only sets a flag (the list is non-empty once it came): the
    command then stops at its next safe point (a study after a stored chunk, ``tune`` after a
    told trial), never mid-write. Raising KeyboardInterrupt anywhere, e.g. inside the progress
    bar's lock, can deadlock the bar's refresh thread. A second Ctrl-C stops at once."""
    interrupted: list[int] = []

    def on_interrupt(signum: int, frame: Any) -> None:
        if interrupted:
            raise KeyboardInterrupt
        interrupted.append(signum)

    previous = signal.signal(signal.SIGINT, on_interrupt)
    try:
        yield interrupted
    finally:
        signal.signal(signal.SIGINT, previous)


def figure_options(formats: str, style: str) -> list[str]:
    """The ``--format`` list, after checking both options (a :class:`UserError` if bad)."""
    from auvsmc.plots.style import STYLES, parse_formats

    if style not in STYLES:
        raise UserError(f"--style: must be one of {', '.join(STYLES)}, got {style!r}")
    try:
        return parse_formats(formats)
    except ValueError as exc:
        raise UserError(str(exc)) from None


def load_file(file: Path, allow_import: bool) -> Any:
    """The validated scenario file, importing the code it names only if ``allow_import``."""
    from auvsmc.control.plugins import allowing_imports
    from auvsmc.files.scenario_file import load

    with allowing_imports(allow_import):
        return load(file)


def code_sources(file: Path, allow_import: bool) -> list[str]:
    """What code running ``file`` would import, one line per controller that is not built in:
    installed plug-ins, and ``module:Class`` paths (refused without ``--allow-import``)."""
    from auvsmc.control.plugins import is_import_path, plugin_sources
    from auvsmc.files.scenario_file import ConfigError, read_document

    try:
        sections = read_document(file).get("controllers", {})
    except ConfigError:
        return []  # load() reports the problem
    plugins = plugin_sources()
    lines = []
    for label, params in sections.items() if isinstance(sections, dict) else ():
        law = params.get("law", label) if isinstance(params, dict) else None
        if not isinstance(law, str):
            continue
        if law in plugins:
            lines.append(f"controllers.{label}: plug-in law {law!r} from {plugins[law]}")
        elif is_import_path(law):
            how = "imported (--allow-import)" if allow_import else "refused without --allow-import"
            lines.append(f"controllers.{label}: Python code {law!r}, {how}")
    return lines


def window_warnings(metrics: Any, duration: float) -> list[str]:
    """Warnings for metric windows that start at or after the end of the run (their metrics
    would be NaN), each naming the fix in the ``[metrics]`` section.

    The suggested starts keep the paper's proportions (15 and 12 of T = 20).

    Examples
    --------
    >>> from auvsmc.sim.metrics import MetricSettings
    >>> window_warnings(MetricSettings(), 20.0)
    []
    >>> print(window_warnings(MetricSettings(), 10.0)[0])  # doctest: +ELLIPSIS
    [metrics] steady_start = 15 is not before the end T = 10: ... (any value below 10)
    """
    windows = (
        ("steady_start", "the RMS errors (rms_y, rms_psi)", 0.75),
        (
            "chattering_start",
            "the chattering metrics (chattering_*, hf_share_*, hf_amplitude_*)",
            0.6,
        ),
    )
    out = []
    for key, what, share in windows:
        start = float(getattr(metrics, key))
        if start >= duration:
            out.append(
                f"[metrics] {key} = {start:g} is not before the end T = {duration:g}: {what} "
                f"will be NaN; set [metrics] {key} = {share * duration:g} (any value below "
                f"{duration:g})"
            )
    return out


def header(key: str, actuated: bool = False, spec: ModelSpec | None = None) -> str:
    """A table header: the metric's name (``command`` for a command metric with ``actuated``),
    and its unit (in the units of ``spec``, default the paper family's) on a second line."""
    from auvsmc.model.plant import PAPER_SPEC
    from auvsmc.sim.labels import metric_label, metric_labels

    model = spec or PAPER_SPEC
    name, unit = (
        metric_label(key, unit=False, actuated=actuated, spec=model),
        metric_labels(model).get(key, ("", ""))[1],
    )
    return f"{name}\n({unit})" if unit else name


def cell(key: str, value: Any) -> str:
    """A table cell: 3 significant digits; a time that never came is ``never``, an undefined
    metric (an empty window, a law without adaptive gains) ``–``."""
    if isinstance(value, str):
        return value
    x = float(value)
    if math.isnan(x):
        return "–"
    if math.isinf(x) and "time" in key:
        return "never"
    return f"{x:.3g}"


def time_note(spec: ModelSpec | None = None) -> str:
    """What ``t`` in a table's units means: normalized time, or seconds for an SI vehicle."""
    return "t: s" if spec is not None and spec.unit_system == "SI" else "t: normalized time"


def metrics_table(
    frame: Any, title: str, where: str, actuated: bool = False, spec: ModelSpec | None = None
) -> Table:
    """The terminal table of single runs: one row per controller, the headline metrics (with
    ``actuated``, the applied rudder first and the command second); ``where`` says where the
    other metrics are."""
    from auvsmc.sim.labels import headline_metrics
    from auvsmc.studies.compare import ON_REFERENCE, on_reference

    keys = [key for key in headline_metrics(actuated) if key in frame.columns]

    table = Table(
        title=escape(title),
        caption=f"one run per controller; {time_note(spec)}; never: not within the tolerance; "
        f"{ON_REFERENCE[0]}: within it from t = 0 (e.g. the run starts on the reference); "
        f"–: not defined (e.g. an empty window); {where}",
    )
    table.add_column("controller", overflow="fold", min_width=10)
    for key in keys:
        table.add_column(escape(header(key, actuated, spec)), justify="right")
    for label, row in frame.iterrows():
        cells = [ON_REFERENCE[0] if on_reference(row, key) else cell(key, row[key]) for key in keys]
        table.add_row(escape(str(label)), *cells)
    return table


class Throughput:
    """Runs per second of a command: the one computation behind its progress bar and its
    summary line (the bar once showed rich's recent-window speed, 125 runs/s, while the summary
    said 42 runs/s over the whole command).

    The rate is the runs computed since :meth:`restart` (or creation) over the time since
    then, both taken at the last :meth:`update`. ``clock`` gives the time in seconds
    (``time.perf_counter``; a test passes its own, so that nothing waits).
    """

    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self.clock = clock
        self.start = clock()
        self.runs = 0
        self.elapsed = 0.0

    def restart(self) -> None:
        """Count from now (e.g. once the command's checks passed)."""
        self.start = self.clock()
        self.runs, self.elapsed = 0, 0.0

    def update(self, runs: int) -> None:
        """``runs`` runs computed so far (s)."""
        self.runs = runs
        self.elapsed = self.clock() - self.start

    @property
    def rate(self) -> float:
        """Runs per second at the last update (0 before the first run)."""
        return self.runs / self.elapsed if self.runs and self.elapsed > 0 else 0.0

    def text(self) -> str:
        """The rate as the bar and the summary print it (``…`` before the first run)."""
        return f"{self.rate:,.0f}" if self.runs else "…"
