"""LaTeX tables of a study, for a manuscript: booktabs, units in the headers."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from auvsmc.sim.labels import latex_text, metric_label
from auvsmc.studies.statistics import policy_text

__all__ = ["metrics_latex"]


def metrics_latex(stats: pd.DataFrame, point_labels: Sequence[str], metrics: Sequence[str]) -> str:
    """``metrics.tex``: the median of each of ``metrics`` per grid point and controller, as a
    booktabs table with the units in the headers.

    ``stats`` is the table of :func:`auvsmc.studies.statistics.statistics` (its ``p50`` column,
    under the failure policy of its ``policy`` column, which the caption states);
    ``point_labels`` name the grid points (a single point is left out of the row names).
    """
    medians = stats[stats["metric"].isin(list(metrics))].pivot_table(
        index=["point", "controller"], columns="metric", values="p50", sort=False
    )
    medians = medians[[m for m in metrics if m in medians.columns]]
    medians.columns = [latex_text(metric_label(m)) for m in medians.columns]
    if len(point_labels) > 1:
        medians.index = [
            f"{latex_text(point_labels[int(p)])}, {latex_text(str(c))}" for p, c in medians.index
        ]
    else:
        medians.index = [latex_text(str(c)) for _, c in medians.index]
    medians.index.name = "controller"
    shown = stats.loc[stats["metric"].isin(list(metrics)), "policy"]
    caption = (
        f"Headline metrics: medians {policy_text(str(shown.iloc[0]) if len(shown) else 'last')}"
    )
    return (
        medians.style.format("{:.4g}")
        .format_index(escape=None)
        .to_latex(hrules=True, caption=latex_text(caption).replace("+∞", r"$+\infty$"))
    )
