"""Several laws at their best gains: their tracking-vs-chattering fronts on the holdout samples.

Each directory is a two-objective tuning run (``pareto.csv`` with the holdout objectives of its
front, ``scores.json`` with the file's own gains). A front's points are re-scored on the holdout
samples and the points that remain non-dominated there form the law's holdout front. At a
tracking level ``L`` the law's chattering is the least chattering of its holdout front among
points with tracking <= ``L``: "who chatters least at equal tracking error". The levels span
the tracking range that every front covers.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from auvsmc.errors import InputError
from auvsmc.io import check_new, write_atomic
from auvsmc.plots.style import save_figure
from auvsmc.tuning.figures import fronts_figure

__all__ = ["chattering_at", "compare_fronts", "holdout_front"]


def holdout_front(pareto: pd.DataFrame) -> pd.DataFrame:
    """The points of a tuning front that are non-dominated on the holdout samples (``x``:
    first objective, ``y``: second), sorted by ``x``; feasible on the holdout only."""
    x, y = "holdout_objective_0", "holdout_objective_1"
    if x not in pareto:
        raise InputError("pareto.csv has no holdout objectives (a run with holdout = 0?)")
    finite = np.isfinite(pareto[[x, y]].to_numpy(dtype=float)).all(axis=1)
    ok = pareto[(pareto["holdout_failure_rate"].to_numpy() == 0) & finite]
    points = ok[[x, y]].to_numpy(dtype=float)
    keep = [not np.any(np.all(points <= p, axis=1) & np.any(points < p, axis=1)) for p in points]
    front = ok[np.array(keep, dtype=bool)] if len(ok) else ok
    front = front.assign(x=front[x], y=front[y])
    return front.sort_values("x", kind="stable").reset_index(drop=True)


def _failed_points(pareto: pd.DataFrame) -> int:
    """The points of a tuning front that :func:`holdout_front` leaves out for a failure: a
    failed holdout run or an objective that is not finite."""
    values = pareto[["holdout_objective_0", "holdout_objective_1"]].to_numpy(dtype=float)
    failed = (pareto["holdout_failure_rate"].to_numpy() != 0) | ~np.isfinite(values).all(axis=1)
    return int(failed.sum())


def chattering_at(front: pd.DataFrame, level: float) -> float:
    """The least chattering (``y``) of the points with tracking (``x``) <= ``level``; NaN if
    the law never tracks that well.

    Examples
    --------
    >>> f = pd.DataFrame({"x": [0.1, 0.2, 0.4], "y": [3.0, 2.0, 1.0]})
    >>> chattering_at(f, 0.25), chattering_at(f, 0.05)
    (2.0, nan)
    """
    inside = front[front["x"] <= level]
    return float(inside["y"].min()) if len(inside) else math.nan


def _table(fronts: dict[str, pd.DataFrame], levels: np.ndarray) -> list[str]:
    labels = list(fronts)
    lines = [
        "| tracking <= | " + " | ".join(labels) + " | least chattering |",
        "|" + "---|" * (len(labels) + 2),
    ]
    for level in levels:
        values = {label: chattering_at(front, level) for label, front in fronts.items()}
        finite = {k: v for k, v in values.items() if math.isfinite(v)}
        least = min(finite, key=lambda k: finite[k]) if finite else "-"
        cells = " | ".join("-" if not math.isfinite(v) else f"{v:.4g}" for v in values.values())
        lines.append(f"| {level:.4g} | {cells} | {least} |")
    return lines


def _targets(out: Path, force: bool) -> tuple[Path, Path, str]:
    """The figure ``out``, its table (``.md`` beside it) and the figure's format (its
    suffix), after checking that neither exists (unless ``force``)."""
    from matplotlib.figure import Figure

    supported = Figure().canvas.get_supported_filetypes()
    ext = out.suffix.lower().lstrip(".")
    if ext not in supported or ext == "md":
        raise InputError(
            f"--out {str(out)!r}: not a figure file; give a name ending in one of "
            f"{', '.join(f'.{e}' for e in sorted(supported))}"
        )
    out, table = out.with_suffix(f".{ext}"), out.with_suffix(".md")  # as save_figure names it
    for path in (out, table):
        check_new(path, force)
    return out, table, ext


def compare_fronts(
    dirs: Sequence[Path], out: Path, levels: int = 5, force: bool = False
) -> list[Path]:
    """Overlay the holdout fronts of several tuning runs; write the figure ``out`` (in the
    format of its suffix: .png, .pdf, .svg ...) and a table (``out`` with ``.md``) of each
    law's chattering at common tracking levels. Existing files are replaced only if
    ``force``."""
    out, table, ext = _targets(Path(out), force)
    fronts: dict[str, pd.DataFrame] = {}
    excluded: dict[str, tuple[int, int]] = {}  # label -> (points left out, points)
    baselines: dict[str, tuple[float, float]] = {}
    names: list[str] = []
    for directory in dirs:
        record = json.loads((Path(directory) / "scores.json").read_text())
        if len(record["objectives"]) != 2:
            raise InputError(f"{directory}: a front needs a run with two objectives")
        label = record["controller"]
        names = record["objectives"]
        pareto = pd.read_csv(Path(directory) / "pareto.csv")
        fronts[label] = holdout_front(pareto)
        excluded[label] = (_failed_points(pareto), len(pareto))
        file_scores = record["scores"].get("file@holdout")
        if file_scores:
            baselines[label] = (file_scores["values"][0], file_scores["values"][1])
    reachable = [f["x"].min() for f in fronts.values() if len(f)]
    widest = [f["x"].max() for f in fronts.values() if len(f)]
    if not reachable:
        raise InputError("no front has a point without failures on the holdout samples")
    # Levels where every front has points on both sides (the range all laws explored), else
    # the union of the ranges.
    low, high = max(reachable), min(widest)
    if high <= low:
        high = max(widest)
    grid = np.geomspace(low, max(high, low * 1.0001), levels)
    fig = fronts_figure(
        fronts,
        baselines,
        f"tracking: {names[0]}",
        f"chattering: {names[1]}",
        "Each law at its best gains: holdout fronts (lines) and the file's gains (squares)",
    )
    written = save_figure(fig, out.parent, out.stem, (ext,))
    lines = [
        f"Least chattering ({names[1]}) at tracking ({names[0]}) <= each level, holdout samples:",
        "",
        *_table(fronts, grid),
        "",
        "File's own gains on the holdout samples (tracking, chattering): "
        + "; ".join(f"{k} ({v[0]:.4g}, {v[1]:.4g})" for k, v in baselines.items()),
        "",
        "Failure policy: exclude. A front point with a failed holdout run (or an undefined "
        "objective) is left out of its law's holdout front: "
        + "; ".join(f"{k} {n} of {m} points" for k, (n, m) in excluded.items()),
        "",
    ]
    written.append(write_atomic(table, "\n".join(lines)))
    return written
