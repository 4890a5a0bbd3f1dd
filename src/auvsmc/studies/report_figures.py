"""The figures of a study report: distributions, the noise curve and the rank probabilities.

Each function returns a :class:`~matplotlib.figure.Figure` that
:func:`auvsmc.studies.report.write_report` saves; none reads or writes a file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from auvsmc.plots.style import controller_colors
from auvsmc.studies.statistics import apply_policy, policy_text

__all__ = ["distributions_figure", "noise_figure", "rank_figure"]


def _log_scale(ax: Any, values: Sequence[np.ndarray]) -> None:
    joined = np.concatenate([v for v in values if v.size]) if values else np.array([])
    if joined.size and joined.min() > 0 and joined.max() / joined.min() > 100:
        ax.set_yscale("log")


def _draw(
    ax: Any,
    data: list[np.ndarray],
    positions: list[float],
    width: float,
    color: Any,
    violin: bool,
) -> None:
    """One controller's boxes (or violins) at ``positions``."""
    if violin:
        parts = ax.violinplot(data, positions=positions, widths=width * 0.9, showmedians=True)
        for body in parts["bodies"]:
            body.set_facecolor(color)
            body.set_alpha(0.6)
        return
    ax.boxplot(
        data,
        positions=positions,
        widths=width * 0.8,
        patch_artist=True,
        manage_ticks=False,
        showfliers=True,
        flierprops={"markersize": 2},
        boxprops={"facecolor": color, "alpha": 0.7},
        medianprops={"color": "black"},
    )


def distributions_figure(
    frame: pd.DataFrame,
    point_labels: Sequence[str],
    grid_title: str,
    violin: bool,
    metrics: Mapping[str, str],
    policy: str = "last",
) -> Figure:
    """Box (or violin) plots of ``metrics`` (key -> title) per grid point and controller, of
    ``frame`` under the failure ``policy`` (:func:`~auvsmc.studies.statistics.apply_policy`):
    infinite values (never converged; failed, under ``last``) are counted above each box."""
    ok = apply_policy(frame, [m for m in metrics if m in frame], policy)
    controllers = list(dict.fromkeys(frame["controller"]))
    points = sorted(frame["point"].unique())
    colors = controller_colors(controllers)
    titles = dict(metrics)
    shown = [m for m in titles if m in frame]
    cols = 2
    rows = math.ceil(len(shown) / cols)
    fig = Figure(figsize=(11.0, 2.9 * rows + 0.8), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    width = 0.8 / len(controllers)
    for ax, metric in zip(axes, shown, strict=False):
        drawn = []
        for j, ctrl in enumerate(controllers):
            data, positions = [], []
            for i, point in enumerate(points):
                values = ok[(ok["point"] == point) & (ok["controller"] == ctrl)][metric]
                values = values.to_numpy(dtype=float)
                position = i + (j - (len(controllers) - 1) / 2) * width
                n_inf = int(np.isinf(values).sum())
                if n_inf:  # never converged or failed: not drawn, but counted on the plot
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
            if data:
                drawn += data
                _draw(ax, data, positions, width, colors[ctrl], violin)
        if not drawn:
            ax.text(0.5, 0.5, "no finite values", transform=ax.transAxes, ha="center", color="0.4")
        _log_scale(ax, drawn)
        ax.set_title(titles[metric], fontsize=9)
        ax.set_xticks(range(len(points)))
        ax.set_xticklabels(
            [point_labels[p] for p in points] if len(points) > 1 else [""],
            fontsize=8,
            rotation=20 if len(points) > 4 else 0,
        )
        ax.set_xlim(-0.6, len(points) - 0.4)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in axes[len(shown) :]:
        ax.set_visible(False)
    handles = [Patch(color=colors[c], label=c) for c in controllers]
    fig.legend(
        handles=handles,
        loc="outside upper center",
        ncols=min(len(controllers), 5),
        title=f"{policy_text(policy)}; ∞ n: runs at +∞",
        title_fontsize=9,
    )
    if len(points) > 1:
        fig.supxlabel(f"grid point: {grid_title}", fontsize=9)
    return fig


def noise_figure(curve: pd.DataFrame, metrics: Sequence[str]) -> Figure:
    """Each of the four noise ``metrics`` against the SNR, one line per controller (median,
    25-75 % band)."""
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
    for ax, metric in zip(axes, metrics, strict=True):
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
    fig.suptitle("Noise sensitivity: median over the finished runs, 25-75 % band")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 5))
    return fig


def rank_figure(
    ranks: pd.DataFrame, titles: Mapping[str, str], point_labels: Sequence[str]
) -> Figure:
    """One panel per grid point: each controller's probability of being best (bars) on each
    metric (groups), from :func:`~auvsmc.studies.statistics.rank_table`."""
    metrics = [m for m in titles if m in set(ranks["metric"])]
    controllers = list(dict.fromkeys(ranks["controller"]))
    points = sorted(ranks["point"].unique())
    colors = controller_colors(controllers)
    fig = Figure(figsize=(10.0, 2.4 * max(len(points), 1) + 1.4), layout="constrained")
    axes = fig.subplots(max(len(points), 1), 1, squeeze=False, sharex=True)[:, 0]
    width = 0.8 / max(len(controllers), 1)
    for ax, point in zip(axes, points, strict=False):
        part = ranks[ranks["point"] == point]
        for j, ctrl in enumerate(controllers):
            mine = part[part["controller"] == ctrl].set_index("metric").reindex(metrics)
            x = np.arange(len(metrics)) + (j - (len(controllers) - 1) / 2) * width
            ax.bar(x, 100 * mine["p_best"].to_numpy(dtype=float), width, color=colors[ctrl])
        ax.set_ylabel("P(best) (%)", fontsize=8)
        ax.set_ylim(0, 105)
        if len(points) > 1:
            ax.set_title(point_labels[int(point)], fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[-1].set_xticks(range(len(metrics)))
    axes[-1].set_xticklabels(metrics, fontsize=8, rotation=20, ha="right")
    policy = str(ranks["policy"].iloc[0]) if len(ranks) else "last"
    fig.suptitle(
        f"Probability of the lowest mean rank (paired bootstrap over the samples), "
        f"{policy_text(policy)}",
        fontsize=9,
    )
    handles = [Patch(color=colors[c], label=c) for c in controllers]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(controllers), 5))
    return fig
