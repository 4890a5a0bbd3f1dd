"""Comparison of a scenario file's controllers: run each once, tabulate the metrics, draw the
figures and write them (``auvsmc compare`` is a thin caller of :func:`compare`).

Examples
--------
>>> from auvsmc.files.scenario_file import loads
>>> spec = loads('duration = 1\\n[metrics]\\nsteady_start = 0.5\\nchattering_start = 0.5\\n'
...              '[controllers.asmc]\\n[controllers.blc]\\n')
>>> import tempfile
>>> with tempfile.TemporaryDirectory() as out:
...     comparison = compare(spec, out, figures=False)
>>> list(comparison.metrics.index), comparison.ok
(['asmc', 'blc'], True)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from auvsmc.files.scenario_file import ScenarioFile, load
from auvsmc.io import check_new, write_atomic
from auvsmc.sim.engine import simulate
from auvsmc.sim.result import SimulationResult

__all__ = ["METRICS_FILES", "Comparison", "compare", "planned_files"]

#: The tables :func:`compare` writes, by extension.
METRICS_FILES = ("csv", "md", "json")


@dataclass
class Comparison:
    """What :func:`compare` made: the runs (by controller label), their metrics (one row per
    run, index ``controller``) and the files written."""

    results: dict[str, SimulationResult]
    metrics: pd.DataFrame
    files: list[Path] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """``True`` if every run reached the end of the scenario."""
        return all(r.ok for r in self.results.values())

    @property
    def failures(self) -> list[str]:
        """The message of each run that stopped early."""
        return [r.message for r in self.results.values() if not r.ok]


def planned_files(out: Path, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Every file :func:`compare` may write in ``out`` (tables, then figures)."""
    from auvsmc.sim.figures import COMPARISON_FIGURES

    tables = [out / f"metrics.{ext}" for ext in METRICS_FILES]
    return tables + [out / f"{stem}.{ext}" for stem in COMPARISON_FIGURES for ext in formats]


def _chosen(spec: ScenarioFile, controllers: Sequence[str] | None) -> list[str]:
    names = list(controllers) if controllers else list(spec.controllers)
    if not names:
        spec.controller()  # raises: the file names no controller
    return names


def compare(
    file: str | Path | ScenarioFile,
    out: str | Path,
    controllers: Sequence[str] | None = None,
    *,
    force: bool = False,
    figures: bool = True,
    formats: Sequence[str] = ("png", "svg"),
    progress: Callable[[str], None] | None = None,
) -> Comparison:
    """Run the controllers of a scenario file once each (the file's seed) and write
    ``metrics.csv``/``.md``/``.json`` and the comparison figures in ``out``.

    Parameters
    ----------
    file : path or ScenarioFile
        The scenario file (loaded and validated if a path).
    out : path
        Output directory (created).
    controllers : sequence of str, optional
        Controller sections to run (default: all of the file, in its order).
    force : bool
        Overwrite existing outputs; if false, any existing output is an error
        (:class:`~auvsmc.io.OutputExistsError`) raised before anything runs.
    figures : bool
        Draw the figures of :data:`auvsmc.sim.figures.COMPARISON_FIGURES`.
    formats : sequence of str
        Figure file formats (``png``, ``svg``, ``pdf``, ...).
    progress : callable, optional
        Called with a short description before each step.

    Returns
    -------
    Comparison
        A run that stops early (``singular``, ``diverged``) is kept with its samples; see
        :attr:`Comparison.failures`. Sampling warnings of the controllers are issued as
        :class:`~auvsmc.control.controllers.SamplingWarning`.
    """
    spec = file if isinstance(file, ScenarioFile) else load(file)
    out = Path(out)
    say = progress or (lambda _msg: None)
    chosen = {name: spec.controller(name) for name in _chosen(spec, controllers)}
    planned = planned_files(out, formats if figures else ())
    for path in planned:
        check_new(path, force)
    results: dict[str, SimulationResult] = {}
    for name, ctrl in chosen.items():
        say(f"simulating {name}")
        results[name] = simulate(spec.scenario, ctrl, seed=spec.seed)
    frame = pd.DataFrame([spec.metrics.summary(r) for r in results.values()], index=list(results))
    frame.index.name = "controller"
    tables = planned[: len(METRICS_FILES)]
    written = [
        write_atomic(tables[0], frame.to_csv()),
        write_atomic(tables[1], frame.to_markdown(floatfmt=".4g") + "\n"),
        write_atomic(tables[2], frame.reset_index().to_json(orient="records", indent=2)),
    ]
    if figures:
        from auvsmc.plotting import save_figure
        from auvsmc.sim.figures import comparison_figures

        say("drawing figures")
        for stem, fig in comparison_figures(results).items():
            written += save_figure(fig, out, stem, formats)
    return Comparison(results=results, metrics=frame, files=written)
