"""Reports of a study: failures with intervals, statistics under a failure policy, rankings.

:func:`analyse` reads a study's results (:func:`auvsmc.studies.storage.read_results`) into an
:class:`Analysis`, and :func:`write_report` writes it:

- ``failures.csv``: runs per stop reason and the failure rate with its 95 % Wilson interval
  (:func:`auvsmc.studies.statistics.failures`);
- ``statistics.csv``: for every grid point, controller and metric, counts and statistics under
  the failure policy (``last``: a failed run counts as +inf; ``exclude``: over the finished
  runs, the table saying how many) (:func:`auvsmc.studies.statistics.statistics`);
- ``pairwise.csv``: per controller pair and headline metric, the share of samples in which A
  beats B, a failure being a loss and a double failure a tie (:mod:`auvsmc.studies.pairwise`);
- ``rank_probabilities.csv/.png``: each law's probability of being best per headline metric,
  by a seeded paired bootstrap over the samples;
- ``failure_drivers.csv/.png`` (a study that draws numeric fields): the failure rate in
  quantile bins of each drawn field, per law (:mod:`auvsmc.studies.drivers`);
- ``distributions.png/.svg``: box (or violin) plots of the headline metrics;
- ``noise_sensitivity.png/.svg`` and ``noise_sensitivity.csv``, when the study sweeps an SNR:
  chattering index and RMS tracking error against the SNR, one line per controller (median,
  with the 25-75 % band) — the quantitative version of the paper's Fig. 10;
- ``summary.md``: the study, its completeness, the failures and their drivers, the headline
  statistics, the ranking, the paired comparison and the provenance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from auvsmc.errors import StudyMismatchError
from auvsmc.io import check_output_dir, mark_output_dir, write_atomic
from auvsmc.plots.style import save_figure
from auvsmc.provenance import provenance, provenance_lines
from auvsmc.studies.definition import StudyDefinition
from auvsmc.studies.drivers import Driver, drivers_figure, failure_drivers, strongest_driver
from auvsmc.studies.latex import metrics_latex
from auvsmc.studies.pairwise import pairwise, pairwise_markdown
from auvsmc.studies.report_figures import distributions_figure, noise_figure, rank_figure
from auvsmc.studies.report_text import (
    drivers_section,
    failures_section,
    headline_section,
    ranking_section,
)
from auvsmc.studies.statistics import (
    BOOTSTRAP_REPLICATES,
    failures,
    policy_text,
    rank_table,
    starts_on_reference,
    statistics,
)
from auvsmc.studies.storage import ResultStore, read_results
from auvsmc.studies.sweep_plot import write_sweep_figures

__all__ = ["HEADLINE", "Analysis", "analyse", "noise_curve", "write_report"]

#: Metrics of the plots, the ranking and the Markdown summary (every metric is in
#: statistics.csv).
HEADLINE: dict[str, str] = {
    "rms_y": "RMS e_y on the steady window",
    "rms_psi": "RMS e_ψ on the steady window",
    "convergence_time_y": "convergence time of y",
    "convergence_time_psi": "convergence time of ψ",
    "chattering_s": "chattering index δ_s (total variation / time)",
    "chattering_b": "chattering index δ_b (total variation / time)",
    "hf_amplitude_s": "high-frequency amplitude of δ_s (rad)",
    "hf_amplitude_b": "high-frequency amplitude of δ_b (rad)",
}
#: Metrics of the noise-sensitivity curve.
NOISE_METRICS = ("chattering_s", "chattering_b", "rms_y", "rms_psi")
#: Box plots are drawn for at most this many grid points (the statistics cover all).
MAX_BOX_POINTS = 12


@dataclass
class Analysis:
    """Every table of a study's report (the figures and ``summary.md`` are drawn from it).

    ``ranks`` is :func:`~auvsmc.studies.statistics.rank_table` of the headline metrics,
    ``drivers`` :func:`~auvsmc.studies.drivers.failure_drivers` of the drawn fields and
    ``driver`` the field that moves failure most (``None`` if none does); ``starts`` maps a
    (grid point, controller) to its channels on the reference from t = 0.
    """

    results: Path
    manifest: dict[str, Any]
    definition: StudyDefinition
    frame: pd.DataFrame
    policy: str
    stats: pd.DataFrame
    fails: pd.DataFrame
    pairs: pd.DataFrame
    ranks: pd.DataFrame
    drivers: pd.DataFrame
    driver: Driver | None
    starts: dict[tuple[int, str], list[str]]
    snr: str | None


def analyse(
    results: str | Path, policy: str = "last", replicates: int = BOOTSTRAP_REPLICATES
) -> Analysis:
    """The tables of the report of the study in ``results`` under the failure ``policy``
    (``last`` or ``exclude``); the rank bootstrap draws ``replicates`` from the study seed."""
    results = Path(results)
    store = ResultStore(results)
    definition = store.definition()
    frame = read_results(results)
    if frame.empty:
        raise StudyMismatchError(f"{results}: no finished runs yet")
    drivers = failure_drivers(frame, [path for path, _ in definition.uncertainty])
    starts = {
        (int(p), str(c)): starts_on_reference(
            frame[(frame["point"] == p) & (frame["controller"] == c)]
        )
        for p, c in frame[["point", "controller"]].drop_duplicates().itertuples(index=False)
    }
    return Analysis(
        results=results,
        manifest=store.manifest(),
        definition=definition,
        frame=frame,
        policy=policy,
        stats=statistics(frame, policy),
        fails=failures(frame),
        pairs=pairwise(frame, list(HEADLINE), policy),
        ranks=rank_table(frame, list(HEADLINE), policy, definition.seed, replicates),
        drivers=drivers,
        driver=strongest_driver(drivers),
        starts=starts,
        snr=_snr_column(frame, definition),
    )


def _snr_column(frame: pd.DataFrame, definition: StudyDefinition) -> str | None:
    for axis in definition.axes:
        for path in axis.paths:
            if (
                path.endswith("snr_db")
                and path in frame
                and pd.api.types.is_numeric_dtype(frame[path])
            ):
                return str(path)
    return None


def noise_curve(frame: pd.DataFrame, snr: str) -> pd.DataFrame:
    """Per controller and SNR value: median and 25/75th percentiles of the noise metrics
    (finished runs)."""
    ok = frame[frame["status"] == "ok"]
    records = []
    for (ctrl, level), group in ok.groupby(["controller", snr], sort=True):
        record: dict[str, Any] = {"controller": ctrl, "snr_db": level, "n": len(group)}
        for metric in NOISE_METRICS:
            values = group[metric].to_numpy(dtype=float)
            values = values[np.isfinite(values)]
            p25, p50, p75 = np.percentile(values, (25, 50, 75)) if values.size else (math.nan,) * 3
            record.update({f"{metric}_p25": p25, f"{metric}_median": p50, f"{metric}_p75": p75})
        records.append(record)
    return pd.DataFrame.from_records(records)


def _noise_section(snr: str | None) -> list[str]:
    """The report's noise-sensitivity paragraph: the curve's figure, or how to get one."""
    if snr is None:
        text = (
            "This study sweeps no SNR. For the curve, sweep both noisy outputs, e.g. "
            "`--set noise.y.snr_db,noise.psi.snr_db=60,50,40,30,20`."
        )
    else:
        text = (
            f"Chattering index and RMS tracking error against `{snr}` (medians over the "
            "finished runs; the failures are in the Failures section): "
            "![noise sensitivity](noise_sensitivity.png) (data: `noise_sensitivity.csv`)"
        )
    return ["## Noise sensitivity", "", text, ""]


def _markdown(analysis: Analysis, figures: Sequence[str]) -> str:
    a = analysis
    definition, frame, manifest = a.definition, a.frame, a.manifest
    point_labels = definition.point_labels()
    total = int(manifest.get("total_runs", len(frame)))
    done = len(frame)
    lines = [f"# Study report: {a.results.name}", ""]
    state = (
        "complete"
        if done >= total
        else (f"**incomplete**: {total - done} runs missing; continue it with `--resume`")
    )
    finished = int((frame["status"] == "ok").sum())
    lines += [
        f"- runs: {done} of {total} ({state})",
        f"- study seed: {definition.seed}; controllers: {', '.join(definition.labels)}",
        f"- grid points: {len(point_labels)}",
        *definition.describe(),
        f"- failure policy: {a.policy}: statistics, rankings and paired comparisons are "
        f"{policy_text(a.policy, finished, done)}",
        "",
    ]
    if a.driver is not None:
        lines += [f"{a.driver.sentence()} (see Failure drivers).", ""]
    lines += failures_section(a.fails, point_labels)
    if definition.uncertainty:
        lines += drivers_section(a.drivers, a.driver, len(point_labels))
    lines += headline_section(a.stats, list(HEADLINE), point_labels, a.policy, a.starts)
    lines += ranking_section(a.ranks, point_labels)
    lines += _noise_section(a.snr)
    lines += pairwise_markdown(a.pairs, point_labels)
    lines += ["## Files", ""] + [f"- `{name}`" for name in figures] + [""]
    lines += ["## Provenance", ""]
    lines += ["- study: " + ", ".join(provenance_lines(manifest.get("provenance", {})))]
    lines += ["- report: " + ", ".join(provenance_lines(provenance(seed=definition.seed))), ""]
    return "\n".join(lines)


def _planned(analysis: Analysis, formats: Sequence[str]) -> list[str]:
    names = ["statistics.csv", "failures.csv", "pairwise.csv", "metrics.tex", "summary.md"]
    stems = ["distributions", "rank_probabilities"]
    names.append("rank_probabilities.csv")
    if not analysis.drivers.empty:
        names.append("failure_drivers.csv")
        stems.append("failure_drivers")
    if analysis.snr is not None:
        names.append("noise_sensitivity.csv")
        stems.append("noise_sensitivity")
    return names + [f"{stem}.{ext}" for stem in stems for ext in formats]


def write_report(
    results: str | Path,
    out: str | Path,
    force: bool = False,
    violin: bool = False,
    formats: Sequence[str] = ("png", "svg"),
    policy: str = "last",
    analysis: Analysis | None = None,
) -> list[Path]:
    """Write the report of the study in ``results`` to the directory ``out``.

    ``formats`` are the figure formats (e.g. ``("png", "svg")``); ``policy`` is the failure
    policy (``last``: a failed run counts as +inf and ranks last; ``exclude``: statistics over
    the finished runs). ``analysis`` is :func:`analyse` of ``results`` if already made. ``out``
    is new, empty or an earlier report's, never a study's results
    (:func:`~auvsmc.io.check_output_dir`).

    Returns
    -------
    list of Path
        The files written.
    """
    a = analysis if analysis is not None else analyse(results, policy)
    out = Path(out)
    definition, frame = a.definition, a.frame
    short_labels = definition.point_labels(short=True)
    mark_output_dir(check_output_dir(out, "report", _planned(a, formats), force), "report")
    written = [
        write_atomic(out / "statistics.csv", a.stats.to_csv(index=False)),
        write_atomic(out / "failures.csv", a.fails.to_csv(index=False)),
        write_atomic(out / "metrics.tex", metrics_latex(a.stats, short_labels, list(HEADLINE))),
        write_atomic(out / "pairwise.csv", a.pairs.to_csv(index=False)),
        write_atomic(out / "rank_probabilities.csv", a.ranks.to_csv(index=False)),
    ]
    shown_points = sorted(frame["point"].unique())[:MAX_BOX_POINTS]
    box_frame = frame[frame["point"].isin(shown_points)]
    figure = distributions_figure(
        box_frame, short_labels, definition.grid_title, violin, HEADLINE, a.policy
    )
    written += save_figure(figure, out, "distributions", formats)
    ranks = a.ranks[a.ranks["point"].isin(shown_points)]
    written += save_figure(
        rank_figure(ranks, HEADLINE, short_labels), out, "rank_probabilities", formats
    )
    if not a.drivers.empty:
        written.append(write_atomic(out / "failure_drivers.csv", a.drivers.to_csv(index=False)))
        written += save_figure(drivers_figure(a.drivers, a.driver), out, "failure_drivers", formats)
    swept = [axis.paths[0] for axis in definition.axes]
    written += write_sweep_figures(frame, swept, out, force, formats=formats)
    if a.snr is not None:
        curve = noise_curve(frame, a.snr)
        written.append(write_atomic(out / "noise_sensitivity.csv", curve.to_csv(index=False)))
        written += save_figure(
            noise_figure(curve, NOISE_METRICS), out, "noise_sensitivity", formats
        )
    written.append(write_atomic(out / "summary.md", _markdown(a, [p.name for p in written])))
    return written
