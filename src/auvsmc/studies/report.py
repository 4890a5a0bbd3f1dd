"""Reports of a study: statistics per controller and grid point, distributions, noise curve.

:func:`write_report` reads a study's results (:func:`auvsmc.studies.storage.read_results`) and
writes

- ``statistics.csv``: for every grid point, controller and metric, the number of finite values,
  the number of infinite ones (a convergence time of a run that never converges), and the
  mean, standard deviation, minimum, 5/25/50/75/95th percentiles and maximum of the finite
  ones, over the runs that finished (status ``ok``);
- ``failures.csv``: runs per status and the failure rate (share of runs not ``ok``);
- ``pairwise.csv``: per controller pair and headline metric, the share of samples in which A
  beats B, with its 95 % Wilson interval (:mod:`auvsmc.studies.pairwise`);
- ``distributions.png/.svg``: box (or violin) plots of the headline metrics;
- ``noise_sensitivity.png/.svg`` and ``noise_sensitivity.csv``, when the study sweeps an SNR:
  chattering index and RMS tracking error against the SNR, one line per controller (median,
  with the 25-75 % band) — the quantitative version of the paper's Fig. 10;
- ``summary.md``: the study, its completeness, the failures, the headline statistics, the
  paired comparison and the provenance of the study and of the report.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from auvsmc.io import check_output_dir, mark_output_dir, write_atomic
from auvsmc.plots.style import controller_colors, save_figure
from auvsmc.provenance import provenance, provenance_lines
from auvsmc.sim.metrics import summary_columns
from auvsmc.studies.definition import StudyDefinition
from auvsmc.studies.latex import metrics_latex
from auvsmc.studies.pairwise import pairwise, pairwise_markdown
from auvsmc.studies.storage import ResultStore, StudyMismatchError, read_results
from auvsmc.studies.sweep_plot import write_sweep_figures

__all__ = ["HEADLINE", "failures", "noise_curve", "statistics", "write_report"]

#: Metrics of the plots and the Markdown summary (every metric is in statistics.csv).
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
_PERCENTILES = (5, 25, 50, 75, 95)
_STATUSES = ("ok", "singular", "diverged", "invalid", "error")
#: Box plots are drawn for at most this many grid points (the statistics cover all).
MAX_BOX_POINTS = 12


def _metric_names(frame: pd.DataFrame) -> list[str]:
    return [m for m in summary_columns() if m != "status" and m in frame]


def statistics(frame: pd.DataFrame) -> pd.DataFrame:
    """Per ``point``, ``controller`` and metric: counts and the statistics of finite values,
    over the runs with status ``ok``."""
    ok = frame[frame["status"] == "ok"]
    records = []
    for (point, ctrl), group in ok.groupby(["point", "controller"], sort=True):
        for metric in _metric_names(frame):
            values = group[metric].to_numpy(dtype=float)
            finite = values[np.isfinite(values)]
            record: dict[str, Any] = {
                "point": point,
                "controller": ctrl,
                "metric": metric,
                "n": finite.size,
                "n_inf": int(np.isinf(values).sum()),
            }
            if finite.size:
                record.update(
                    mean=finite.mean(),
                    std=finite.std(ddof=1) if finite.size > 1 else math.nan,
                    min=finite.min(),
                    max=finite.max(),
                )
                for q, value in zip(_PERCENTILES, np.percentile(finite, _PERCENTILES), strict=True):
                    record[f"p{q}"] = value
            records.append(record)
    columns = [
        "point",
        "controller",
        "metric",
        "n",
        "n_inf",
        "mean",
        "std",
        "min",
        *(f"p{q}" for q in _PERCENTILES),
        "max",
    ]
    return pd.DataFrame.from_records(records, columns=columns)


def failures(frame: pd.DataFrame) -> pd.DataFrame:
    """Per ``point`` and ``controller``: runs, runs per status, and the failure rate."""
    counts = frame.groupby(["point", "controller"])["status"].value_counts().unstack(fill_value=0)
    for status in _STATUSES:
        if status not in counts:
            counts[status] = 0
    counts = counts[[*_STATUSES, *(c for c in counts if c not in _STATUSES)]]
    counts.insert(0, "runs", counts.sum(axis=1))
    counts["failure_rate"] = 1.0 - counts["ok"] / counts["runs"]
    counts.columns.name = None
    return counts.reset_index()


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


def _log_scale(ax: Any, values: Sequence[np.ndarray]) -> None:
    joined = np.concatenate([v for v in values if v.size]) if values else np.array([])
    if joined.size and joined.min() > 0 and joined.max() / joined.min() > 100:
        ax.set_yscale("log")


def _distributions_figure(
    frame: pd.DataFrame, point_labels: Sequence[str], grid_title: str, violin: bool
) -> Figure:
    ok = frame[frame["status"] == "ok"]
    controllers = list(dict.fromkeys(frame["controller"]))
    points = sorted(frame["point"].unique())
    colors = controller_colors(controllers)
    metrics = [m for m in HEADLINE if m in frame]
    cols = 2
    rows = math.ceil(len(metrics) / cols)
    fig = Figure(figsize=(11.0, 2.9 * rows + 0.8), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    width = 0.8 / len(controllers)
    for ax, metric in zip(axes, metrics, strict=False):
        drawn = []
        for j, ctrl in enumerate(controllers):
            data, positions = [], []
            for i, point in enumerate(points):
                values = ok[(ok["point"] == point) & (ok["controller"] == ctrl)][metric]
                values = values.to_numpy(dtype=float)
                position = i + (j - (len(controllers) - 1) / 2) * width
                n_inf = int(np.isinf(values).sum())
                if n_inf:  # never converged: not drawn, but counted on the plot
                    ax.annotate(
                        f"∞ {n_inf}",
                        (position, 1.0),
                        xycoords=("data", "axes fraction"),
                        ha="center",
                        va="top",
                        fontsize=7,
                        color=colors[ctrl],
                    )
                values = values[np.isfinite(values)]
                if values.size:
                    data.append(values)
                    positions.append(position)
            if not data:
                continue
            drawn += data
            if violin:
                parts = ax.violinplot(
                    data, positions=positions, widths=width * 0.9, showmedians=True
                )
                for body in parts["bodies"]:
                    body.set_facecolor(colors[ctrl])
                    body.set_alpha(0.6)
            else:
                ax.boxplot(
                    data,
                    positions=positions,
                    widths=width * 0.8,
                    patch_artist=True,
                    manage_ticks=False,
                    showfliers=True,
                    flierprops={"markersize": 2},
                    boxprops={"facecolor": colors[ctrl], "alpha": 0.7},
                    medianprops={"color": "black"},
                )
        if not drawn:
            ax.text(0.5, 0.5, "no finite values", transform=ax.transAxes, ha="center", color="0.4")
        _log_scale(ax, drawn)
        ax.set_title(HEADLINE[metric], fontsize=9)
        ax.set_xticks(range(len(points)))
        ax.set_xticklabels(
            [point_labels[p] for p in points] if len(points) > 1 else [""],
            fontsize=8,
            rotation=20 if len(points) > 4 else 0,
        )
        ax.set_xlim(-0.6, len(points) - 0.4)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in axes[len(metrics) :]:
        ax.set_visible(False)
    handles = [Patch(color=colors[c], label=c) for c in controllers]
    fig.legend(handles=handles, loc="outside upper center", ncols=min(len(controllers), 5))
    if len(points) > 1:
        fig.supxlabel(f"grid point: {grid_title}", fontsize=9)
    return fig


def _noise_figure(curve: pd.DataFrame) -> Figure:
    controllers = list(dict.fromkeys(curve["controller"]))
    colors = controller_colors(controllers)
    fig = Figure(figsize=(10.0, 7.0), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    titles = {
        "chattering_s": "chattering index δ_s",
        "chattering_b": "chattering index δ_b",
        "rms_y": "RMS e_y (steady window)",
        "rms_psi": "RMS e_ψ (steady window)",
    }
    for ax, metric in zip(axes, NOISE_METRICS, strict=True):
        drawn = []
        for ctrl in controllers:
            part = curve[curve["controller"] == ctrl].sort_values("snr_db")
            x = part["snr_db"].to_numpy(dtype=float)
            mid = part[f"{metric}_median"].to_numpy(dtype=float)
            ax.plot(x, mid, "o-", color=colors[ctrl], label=ctrl, linewidth=1.4, markersize=4)
            ax.fill_between(
                x,
                part[f"{metric}_p25"],
                part[f"{metric}_p75"],
                color=colors[ctrl],
                alpha=0.2,
                linewidth=0,
            )
            drawn.append(mid[np.isfinite(mid)])
        _log_scale(ax, drawn)
        ax.set_title(titles[metric], fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[0].invert_xaxis()  # more noise to the right (the axes share x: invert once)
    for ax in axes[2:]:
        ax.set_xlabel("SNR (dB); noise grows to the right")
    fig.suptitle("Noise sensitivity: median over Monte Carlo samples, 25-75 % band")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 5))
    return fig


def _fmt(value: float) -> str:
    if not np.isfinite(value):
        return "∞" if value > 0 else ("-∞" if value < 0 else "–")
    return f"{value:.3g}"


def _headline_cell(r: pd.Series) -> str:
    # mean ± std [p5, p95] of one metric, with the count of runs that never converged.
    inf = f", ∞ {int(r['n_inf'])}" if r["n_inf"] else ""
    if r["n"] == 0:
        return f"∞ in all {int(r['n_inf'])}" if r["n_inf"] else "–"
    return f"{_fmt(r['mean'])} ± {_fmt(r['std'])} [{_fmt(r['p5'])}, {_fmt(r['p95'])}]{inf}"


def _headline_section(stats: pd.DataFrame, point_labels: Sequence[str]) -> list[str]:
    """The report's headline metrics: one table per grid point, a row per controller."""
    lines = [
        "## Headline metrics",
        "",
        "mean ± std [5th, 95th percentile] over the finished "
        "runs; n = finite values; ∞ = runs that never converged.",
        "",
    ]
    for point in sorted(stats["point"].unique()) if not stats.empty else []:
        part = stats[(stats["point"] == point) & stats["metric"].isin(list(HEADLINE))]
        if len(point_labels) > 1:
            lines += [f"### {point_labels[point]}", ""]
        rows = []
        for ctrl, group in part.groupby("controller", sort=False):
            cells = {"controller": ctrl}
            for metric in HEADLINE:
                row = group[group["metric"] == metric]
                if not row.empty:
                    cells[metric] = _headline_cell(row.iloc[0])
            rows.append(cells)
        lines += [pd.DataFrame(rows).to_markdown(index=False), ""]
    return lines


def _noise_section(snr: str | None) -> list[str]:
    """The report's noise-sensitivity paragraph: the curve's figure, or how to get one."""
    if snr is None:
        text = (
            "This study sweeps no SNR. For the curve, sweep both noisy outputs, e.g. "
            "`--set noise.y.snr_db,noise.psi.snr_db=60,50,40,30,20`."
        )
    else:
        text = (
            f"Chattering index and RMS tracking error against `{snr}`: "
            "![noise sensitivity](noise_sensitivity.png) (data: `noise_sensitivity.csv`)"
        )
    return ["## Noise sensitivity", "", text, ""]


def _markdown(
    path: Path,
    manifest: dict[str, Any],
    definition: StudyDefinition,
    frame: pd.DataFrame,
    stats: pd.DataFrame,
    fails: pd.DataFrame,
    pairs: pd.DataFrame,
    point_labels: Sequence[str],
    snr: str | None,
    figures: Sequence[str],
) -> str:
    total = int(manifest.get("total_runs", len(frame)))
    done = len(frame)
    lines = [f"# Study report: {path.name}", ""]
    state = (
        "complete"
        if done >= total
        else (f"**incomplete**: {total - done} runs missing; continue it with `--resume`")
    )
    lines += [
        f"- runs: {done} of {total} ({state})",
        f"- study seed: {definition.seed}; controllers: {', '.join(definition.labels)}",
        f"- grid points: {len(point_labels)}",
        *definition.describe(),
        "",
        "Statistics cover the runs that finished (status `ok`); a run's failure is in "
        "the failure rate, and infinite values (never converged) are counted apart.",
        "",
    ]
    lines += ["## Failures", ""]
    table = fails.copy()
    table.insert(1, "grid point", [point_labels[p] for p in table["point"]])
    table["failure_rate"] = table["failure_rate"].map(lambda v: f"{100 * v:.1f} %")
    lines += [table.drop(columns=["point"]).to_markdown(index=False), ""]
    lines += _headline_section(stats, point_labels)
    lines += _noise_section(snr)
    lines += pairwise_markdown(pairs, point_labels)
    lines += ["## Files", ""] + [f"- `{name}`" for name in figures] + [""]
    lines += ["## Provenance", ""]
    lines += ["- study: " + ", ".join(provenance_lines(manifest.get("provenance", {})))]
    lines += ["- report: " + ", ".join(provenance_lines(provenance(seed=definition.seed))), ""]
    return "\n".join(lines)


def write_report(
    results: str | Path,
    out: str | Path,
    force: bool = False,
    violin: bool = False,
    formats: Sequence[str] = ("png", "svg"),
) -> list[Path]:
    """Write the report of the study in ``results`` to the directory ``out``.

    ``formats`` are the figure formats (e.g. ``("png", "svg")``). ``out`` is new, empty or an
    earlier report's, never a study's results (:func:`~auvsmc.io.check_output_dir`).

    Returns
    -------
    list of Path
        The files written.
    """
    results, out = Path(results), Path(out)
    store = ResultStore(results)
    manifest = store.manifest()
    definition = store.definition()
    frame = read_results(results)
    if frame.empty:
        raise StudyMismatchError(f"{results}: no finished runs yet")
    point_labels = definition.point_labels()
    short_labels = definition.point_labels(short=True)
    grid_title = definition.grid_title
    snr = _snr_column(frame, definition)
    names = [
        "statistics.csv",
        "failures.csv",
        "pairwise.csv",
        "metrics.tex",
        "summary.md",
        *(f"distributions.{ext}" for ext in formats),
    ]
    if snr is not None:
        names += ["noise_sensitivity.csv", *(f"noise_sensitivity.{ext}" for ext in formats)]
    mark_output_dir(check_output_dir(out, "report", names, force), "report")
    stats = statistics(frame)
    fails = failures(frame)
    written = [
        write_atomic(out / "statistics.csv", stats.to_csv(index=False)),
        write_atomic(out / "failures.csv", fails.to_csv(index=False)),
    ]
    written.append(
        write_atomic(out / "metrics.tex", metrics_latex(stats, short_labels, list(HEADLINE)))
    )
    pairs = pairwise(frame, list(HEADLINE))
    written.append(write_atomic(out / "pairwise.csv", pairs.to_csv(index=False)))
    shown_points = sorted(frame["point"].unique())[:MAX_BOX_POINTS]
    box_frame = frame[frame["point"].isin(shown_points)]
    written += save_figure(
        _distributions_figure(box_frame, short_labels, grid_title, violin),
        out,
        "distributions",
        formats,
    )
    swept = [axis.paths[0] for axis in definition.axes]
    written += write_sweep_figures(frame, swept, out, force, formats=formats)
    if snr is not None:
        curve = noise_curve(frame, snr)
        written.append(write_atomic(out / "noise_sensitivity.csv", curve.to_csv(index=False)))
        written += save_figure(_noise_figure(curve), out, "noise_sensitivity", formats)
    text = _markdown(
        results,
        manifest,
        definition,
        frame,
        stats,
        fails,
        pairs,
        point_labels,
        snr,
        [p.name for p in written],
    )
    written.append(write_atomic(out / "summary.md", text))
    return written
