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

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from math import nan
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from auvsmc.files.scenario_file import ScenarioFile, load
from auvsmc.io import check_output_dir, mark_output_dir, write_atomic
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.provenance import PROVENANCE_FILE, provenance, provenance_json
from auvsmc.sim.engine import simulate
from auvsmc.sim.families import spec_for
from auvsmc.sim.feasibility import actuators_modelled
from auvsmc.sim.labels import HEADLINE_METRICS, headline_metrics, latex_text
from auvsmc.sim.result import SimulationResult

if TYPE_CHECKING:
    from auvsmc.sim.metrics import MetricSettings

__all__ = [
    "HEADLINE",
    "METRICS_FILES",
    "ON_REFERENCE",
    "Comparison",
    "compare",
    "headline_latex",
    "headline_markdown",
    "on_reference",
    "planned_files",
    "run_stems",
    "single_run_metrics",
]

#: The tables :func:`compare` writes, by extension: every metric in ``csv`` and ``json``, the
#: headline metrics (:data:`HEADLINE`) in ``md`` and ``tex``.
METRICS_FILES = ("csv", "md", "json", "tex")
#: The headline metrics of ``metrics.md`` and ``metrics.tex`` (and of the terminal table)
#: with ideal rudders; where actuators are modelled, :data:`auvsmc.sim.labels.HEADLINE_ACTUATED`
#: (the applied rudder first, then the command).
HEADLINE = HEADLINE_METRICS
#: A convergence time of 0 of a finished run: its error is within the tolerance from t = 0
#: (e.g. the scenario starts on the reference), so the time measures nothing.
ON_REFERENCE = "— (on the reference from t = 0)"


def on_reference(row: Any, key: str) -> bool:
    """Whether ``key`` of the metrics ``row`` of one run is a convergence time of 0 of a
    finished run (shown as :data:`ON_REFERENCE`, not as 0)."""
    return (
        key.startswith("convergence_time_")
        and row.get("status") == "ok"
        and isinstance(row.get(key), float | int)
        and float(row[key]) == 0.0
    )


@dataclass
class Comparison:
    """What :func:`compare` made: the runs (by controller label), their metrics (one row per
    run, index ``controller``) and the files written."""

    results: dict[str, SimulationResult]
    metrics: pd.DataFrame
    files: list[Path] = field(default_factory=list)
    #: Actuators are modelled (:func:`~auvsmc.sim.feasibility.actuators_modelled`): the
    #: tables show the applied rudder first and the command second.
    actuated: bool = False

    @property
    def ok(self) -> bool:
        """``True`` if every run reached the end of the scenario."""
        return all(r.ok for r in self.results.values())

    @property
    def failures(self) -> list[str]:
        """The message of each run that stopped early."""
        return [r.message for r in self.results.values() if not r.ok]


def run_stems(names: Sequence[str]) -> dict[str, str]:
    """The file stem of each controller's run figure: ``run_<label>``, made safe for a file
    name (and unique).

    Examples
    --------
    >>> run_stems(["asmc", "a[/b]", "a_/b"])
    {'asmc': 'run_asmc', 'a[/b]': 'run_a_b', 'a_/b': 'run_a_b-2'}
    """
    stems: dict[str, str] = {}
    for name in names:
        stem = "run_" + re.sub(r"[^\w.-]+", "_", name).strip("_")
        stem = re.sub(r"_+", "_", stem)
        base, n = stem, 1
        while stem in stems.values():
            n += 1
            stem = f"{base}-{n}"
        stems[name] = stem
    return stems


def planned_files(
    out: Path, formats: Sequence[str] = ("png", "svg"), names: Sequence[str] = ()
) -> list[Path]:
    """Every file :func:`compare` may write in ``out``: the tables, the comparison figures,
    one run figure per controller (:meth:`SimulationResult.plot`) and ``provenance.json``."""
    from auvsmc.plots.figures import COMPARISON_FIGURES

    stems = [*COMPARISON_FIGURES, *run_stems(names).values()]
    tables = [out / f"metrics.{ext}" for ext in METRICS_FILES]
    figures = [out / f"{stem}.{ext}" for stem in stems for ext in formats]
    return [*tables, *figures, out / PROVENANCE_FILE]


def single_run_metrics(
    settings: MetricSettings, results: dict[str, SimulationResult]
) -> pd.DataFrame:
    """Every metric of each run (one row per controller label, index ``controller``): the
    keys of :func:`auvsmc.sim.metrics.summary` and ``max_abs_s_act``, ``max_abs_b_act``, the
    largest rudder positions (SPEC §9; NaN for a result without them), before the other
    metrics of the applied rudder."""
    rows = []
    for res in results.values():
        row = settings.summary(res)
        applied = {}
        keys = res.spec.input_keys
        for name, short in zip(res.spec.inputs, keys, strict=True):
            position = res.signals.get(res.spec.position(name))
            finite = position[np.isfinite(position)] if position is not None else np.empty(0)
            applied[f"max_abs_{short}_act"] = float(np.abs(finite).max()) if finite.size else nan
        first = f"chattering_{keys[0]}_act"
        at = list(row).index(first) if first in row else len(row)
        items = list(row.items())
        rows.append(dict(items[:at] + list(applied.items()) + items[at:]))
    frame = pd.DataFrame(rows, index=list(results))
    frame.index.name = "controller"
    return frame


def _headline(
    frame: pd.DataFrame,
    unit: Callable[[str], str],
    actuated: bool = False,
    spec: ModelSpec = PAPER_SPEC,
) -> pd.DataFrame:
    from auvsmc.sim.labels import metric_label

    keys = [key for key in headline_metrics(actuated) if key in frame.columns]
    table = frame[keys].copy()
    table.columns = [unit(metric_label(key, actuated=actuated, spec=spec)) for key in keys]
    return table


def _marked_on_reference(frame: pd.DataFrame, mark: str) -> pd.DataFrame:
    """``frame`` with each convergence time of a run on the reference from t = 0 replaced by
    ``mark``; a column holding one becomes text, its numbers formatted as ``.4g``."""
    shown = frame.copy()
    for key in (k for k in frame.columns if k.startswith("convergence_time_")):
        flags = [on_reference(row, key) for _, row in frame.iterrows()]
        if any(flags):
            shown[key] = [
                mark if flag else f"{value:.4g}"
                for flag, value in zip(flags, frame[key], strict=True)
            ]
    return shown


def headline_markdown(
    frame: pd.DataFrame, actuated: bool = False, spec: ModelSpec = PAPER_SPEC
) -> str:
    """``metrics.md``: the headline metrics, names with units, one row per controller; with
    ``actuated`` the applied rudder first and the command second, labelled ``command``.

    Each value is that one run's (no statistic: the first column says so); ``inf`` for a
    convergence time means never within the tolerance, :data:`ON_REFERENCE` within it from
    t = 0; every metric is in ``metrics.csv``.
    """
    table = _headline(_marked_on_reference(frame, ON_REFERENCE), str, actuated, spec)
    table.index.name = "controller (one run each)"
    return table.to_markdown(floatfmt=".4g") + "\n"


def headline_latex(
    frame: pd.DataFrame, actuated: bool = False, spec: ModelSpec = PAPER_SPEC
) -> str:
    """``metrics.tex``: the headline metrics as a booktabs table, units in the headers (with
    ``actuated`` as :func:`headline_markdown`); a convergence time of a run on the reference
    from t = 0 is an em dash, which the caption explains."""
    marked = _marked_on_reference(frame, "---")
    table = _headline(marked, latex_text, actuated, spec)
    caption = "Headline metrics, one run per controller"
    if not marked.equals(frame):
        caption += "; ---: on the reference from t = 0 (no convergence to measure)"
    table.index = [latex_text(str(i)) for i in table.index]
    table.index.name = "controller"
    numeric = table.select_dtypes("number").columns
    return (
        table.style.format("{:.4g}", subset=list(numeric))
        .format_index(escape=None)
        .to_latex(hrules=True, caption=caption, position="htbp")
    )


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
    style: str = "screen",
    progress: Callable[[str], None] | None = None,
) -> Comparison:
    """Run the controllers of a scenario file once each (the file's seed) and write
    the tables ``metrics.csv``/``.json`` (every metric), ``metrics.md``/``.tex`` (the
    headline metrics), the comparison figures, one standard figure per run
    (``run_<label>``, :meth:`~auvsmc.sim.result.SimulationResult.plot`) and
    ``provenance.json`` in ``out``.

    Parameters
    ----------
    file : path or ScenarioFile
        The scenario file (loaded and validated if a path).
    out : path
        Output directory (created): new, empty or an earlier comparison's (its
        ``_auvsmc_output.json``); never a study's or another command's.
    controllers : sequence of str, optional
        Controller sections to run (default: all of the file, in its order).
    force : bool
        Overwrite existing outputs; if false, any existing output is an error
        (:class:`~auvsmc.io.OutputExistsError`) raised before anything runs.
    figures : bool
        Draw the figures of :data:`auvsmc.plots.figures.COMPARISON_FIGURES`.
    formats : sequence of str
        Figure file formats (``png``, ``svg``, ``pdf``, ...).
    style : str
        Figure style of :data:`auvsmc.plots.style.STYLES` (``screen`` or ``paper``).
    progress : callable, optional
        Called with a short description before each step.

    Returns
    -------
    Comparison
        A run that stops early (``singular``, ``diverged``) is kept with its samples; see
        :attr:`Comparison.failures`. Sampling warnings of the controllers are issued as
        :class:`~auvsmc.errors.SamplingWarning`.
    """
    spec = file if isinstance(file, ScenarioFile) else load(file)
    out = Path(out)
    say = progress or (lambda _msg: None)
    chosen = {name: spec.controller(name) for name in _chosen(spec, controllers)}
    planned = planned_files(out, formats if figures else (), list(chosen))
    check_output_dir(out, "compare", [p.name for p in planned], force)
    results: dict[str, SimulationResult] = {}
    for name, ctrl in chosen.items():
        say(f"simulating {name}")
        results[name] = simulate(spec.scenario, ctrl, seed=spec.seed)
    frame = single_run_metrics(spec.metrics, results)
    actuated = actuators_modelled(spec.scenario)
    model = spec_for(spec.scenario)  # names and units of the tables (SPEC §10b)
    record = provenance(seed=spec.seed)
    mark_output_dir(out, "compare")
    csv, md, json, tex = planned[: len(METRICS_FILES)]
    written = [
        write_atomic(csv, frame.to_csv()),
        write_atomic(md, headline_markdown(frame, actuated, model)),
        write_atomic(json, frame.reset_index().to_json(orient="records", indent=2)),
        write_atomic(tex, headline_latex(frame, actuated, model)),
    ]
    if figures:
        from auvsmc.plots.figures import comparison_figures
        from auvsmc.plots.style import figure_style, save_figure

        say("drawing figures")
        with figure_style(style):
            drawn = comparison_figures(results)
            for name, stem in run_stems(list(results)).items():
                drawn[stem] = results[name].plot()
            for stem, fig in drawn.items():
                written += save_figure(fig, out, stem, formats, provenance=record)
    written.append(write_atomic(out / PROVENANCE_FILE, provenance_json(record, written)))
    return Comparison(results=results, metrics=frame, files=written, actuated=actuated)
