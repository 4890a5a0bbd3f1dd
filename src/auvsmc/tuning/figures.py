"""Figures of a tuning study (matplotlib, no pyplot): the history of the trials, optuna's
parameter importances, the Pareto front, and several laws' fronts overlaid."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import optuna
import pandas as pd
from matplotlib.figure import Figure
from optuna.trial import FrozenTrial

from auvsmc.plots.style import ONE_PANEL, controller_colors

__all__ = ["fronts_figure", "history_figure", "importance_figure", "pareto_figure"]


def history_figure(frame: pd.DataFrame, columns: Sequence[str], names: Sequence[str]) -> Figure:
    """Each objective per trial (feasible: dots; infeasible: crosses) and, for one objective,
    the best so far."""
    fig = Figure(figsize=(8.0, 2.8 * len(columns) + 0.6), layout="constrained")
    axes = fig.subplots(len(columns), 1, squeeze=False)[:, 0]
    feasible = frame["feasible"].astype(bool).to_numpy() if len(frame) else np.array([], bool)
    for ax, column, name in zip(axes, columns, names, strict=True):
        ax.plot(frame["number"][feasible], frame[column][feasible], "o", ms=3, label="feasible")
        ax.plot(frame["number"][~feasible], frame[column][~feasible], "x", ms=4, label="infeasible")
        if len(columns) == 1 and feasible.any():
            best = frame[column].where(feasible).cummin()
            ax.step(frame["number"], best, where="post", color="black", lw=1.2, label="best so far")
        ax.set_ylabel(name)
        ax.set_yscale("log" if (frame[column] > 0).all() else "linear")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("trial")
    return fig


def _objective(index: int) -> Callable[[FrozenTrial], float]:
    def target(trial: FrozenTrial) -> float:
        return float(trial.values[index])

    return target


def importance_figure(study: optuna.Study, names: Sequence[str]) -> Figure:
    """optuna's PED-ANOVA parameter importances of each objective, as horizontal bars."""
    fig = Figure(figsize=ONE_PANEL, layout="constrained")
    ax = fig.subplots()
    params = sorted({p for t in study.get_trials(deepcopy=False) for p in t.params})
    height = 0.8 / max(1, len(names))
    for i, name in enumerate(names):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                importances = optuna.importance.get_param_importances(
                    study,
                    evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                    target=_objective(i),
                )
        except (ValueError, RuntimeError) as exc:  # too few trials to tell
            ax.text(0.5, 0.5 - 0.1 * i, f"{name}: {exc}", ha="center", transform=ax.transAxes)
            continue
        ax.barh(
            np.arange(len(params)) + i * height,
            [importances.get(p, 0.0) for p in params],
            height=height,
            label=name,
        )
    ax.set_yticks(np.arange(len(params)) + 0.4 - height / 2, params)
    ax.set_xlabel("importance (PED-ANOVA, optuna)")
    ax.legend(fontsize=8)
    return fig


def pareto_figure(
    frame: pd.DataFrame,
    front: pd.DataFrame,
    columns: Sequence[str],
    names: Sequence[str],
    knee_row: int | None,
) -> Figure:
    """Every feasible trial in the plane of the first two objectives, the front and its knee."""
    fig = Figure(figsize=ONE_PANEL, layout="constrained")
    ax = fig.subplots()
    x, y = columns[0], columns[1]
    feasible = frame[frame["feasible"].astype(bool)]
    ax.plot(feasible[x], feasible[y], "o", color="0.7", ms=3, label="feasible trials")
    ax.plot(front[x], front[y], "o-", color="tab:blue", ms=4, label="Pareto front")
    if knee_row is not None:
        ax.plot(
            front[x].iloc[knee_row],
            front[y].iloc[knee_row],
            "*",
            color="tab:red",
            ms=14,
            label="knee (best.toml)",
        )
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    # Log axes only for positive data: with no feasible trial, matplotlib refuses them.
    if _loggable(feasible[x]):
        ax.set_xscale("log")
    if _loggable(feasible[y]):
        ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _loggable(values: pd.Series) -> bool:
    """Whether ``values`` can be drawn on a log axis: some finite values, all positive."""
    finite = values.to_numpy(dtype=float)
    finite = finite[np.isfinite(finite)]
    return bool(finite.size) and bool((finite > 0).all())


def fronts_figure(
    fronts: Mapping[str, pd.DataFrame],
    baselines: Mapping[str, tuple[float, float]],
    xlabel: str,
    ylabel: str,
    title: str,
) -> Figure:
    """Several laws' fronts (columns ``x``, ``y``) on one figure, with each law's own gains."""
    fig = Figure(figsize=ONE_PANEL, layout="constrained")
    ax = fig.subplots()
    colors = controller_colors(list(fronts))
    for label, front in fronts.items():
        ax.plot(
            front["x"], front["y"], "o-", ms=3.5, color=colors[label], label=f"{label}: tuned front"
        )
        if label in baselines:
            bx, by = baselines[label]
            ax.plot(
                bx,
                by,
                "s",
                ms=8,
                mfc="none",
                mew=1.6,
                color=colors[label],
                label=f"{label}: file's gains",
            )
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncols=2)
    return fig
