"""What every figure of runs shares: legend labels, titles naming the test conditions, the time
axis, failure marks, the rudder notes, and the y range of an applied rudder and its command.

Examples
--------
>>> from auvsmc import controller, paper_scenario, simulate
>>> res = simulate(paper_scenario(duration=1), controller("blc"), seed=0)
>>> run_label("blc", res, {"blc": "BLC"}), applied_signal(res, res.spec.inputs[1])
('BLC', None)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from auvsmc.model.scenario import Scenario
from auvsmc.plots.style import DPI, sized
from auvsmc.sim.result import SimulationResult

__all__ = [
    "RANGE_RATIO",
    "FigureLayout",
    "applied_signal",
    "fit_to_applied",
    "new_figure",
    "run_label",
    "unlimited_rudders",
]


@dataclass(frozen=True)
class FigureLayout:
    """One figure: its kind, the controllers it draws and its title."""

    kind: str  # "outputs", "rudders", "gains" or an input's name (one rudder, every law)
    names: tuple[str, ...]
    title: str


#: Said once on every figure of unlimited rudders (the paper's): their angles are values of the
#: normalized model (eqs. (3)-(7)), not physical deflections, so ±15 "rad" is no error.
RUDDER_NOTE = "rudders as in the paper: normalized and unlimited (not physical angles)"
#: Said on every rudder figure where a run models its rudders as actuators.
ACTUATOR_NOTE = "in colour: the applied rudder (actuator position); grey: the command"
#: A command whose peak exceeds the applied rudder's this many times is drawn off scale, and a
#: row whose peak exceeds another's this many times gets its own y range.
RANGE_RATIO = 10.0


def run_label(name: str, res: SimulationResult, labels: Mapping[str, str] | None = None) -> str:
    """Legend label of a run (``labels[name]``, else ``name``); a failed run says how and when
    it stopped."""
    label = (labels or {}).get(name, name)
    if not res.ok:
        when = res.failure_time if res.failure_time is not None else res.duration
        label += f" ({res.status} at t = {when:.4g})"
    return label


def conditions_text(res: SimulationResult) -> str:
    """Test conditions of a run's scenario, e.g. ``parameter variation + disturbance + noise``
    (for another family's scenario, its ``conditions()`` if it has one)."""
    sc = res.scenario
    if sc is None:
        return ""
    if not isinstance(sc, Scenario):
        describe = getattr(sc, "conditions", None)
        return str(describe()) if callable(describe) else ""
    parts = [
        text
        for on, text in (
            (sc.variation is not None, "parameter variation"),
            (bool(sc.disturbances), "disturbance"),
            (sc.current is not None, "ocean current"),
            (sc.noise is not None, "noise"),
        )
        if on
    ]
    return " + ".join(parts) or "nominal plant, no disturbance, no noise"


def unlimited_rudders(runs: Sequence[SimulationResult]) -> bool:
    """``True`` if every run's scenario leaves both rudders ideal (no servo, delay, dead band or
    quantum) and without angle and rate limits: the paper's rudders."""
    for res in runs:
        if res.scenario is None:
            continue
        if not isinstance(res.scenario, Scenario):  # another family: not the paper's rudders
            return False
        limits = res.scenario.rudders
        if not limits.ideal or any(math.isfinite(x) for x in (*limits.max_angle, *limits.max_rate)):
            return False
    return True


def time_span(runs: Sequence[SimulationResult]) -> float:
    """End of the time axis: the scenarios' duration (so a failed run shows as cut short)."""
    ends = [r.scenario.duration if r.scenario is not None else r.duration for r in runs]
    ends = [e for e in ends if math.isfinite(e) and e > 0]
    return max(ends, default=1.0)


def new_figure(
    figsize: tuple[float, float], title: str, runs: Sequence[SimulationResult]
) -> Figure:
    """An empty figure with constrained layout and a title naming the conditions."""
    fig = Figure(figsize=sized(figsize), dpi=DPI, layout="constrained")
    conditions = sorted({c for c in map(conditions_text, runs) if c})
    if conditions:
        title += "\n(" + " / ".join(conditions) + ")"
    fig.suptitle(title)
    return fig


def mark_failure(ax: Axes, res: SimulationResult) -> None:
    """A dotted vertical line where a failed run stopped."""
    if not res.ok and len(res):
        ax.axvline(res.duration, color="0.4", linestyle=":", linewidth=1.0)


def signal_window(
    res: SimulationResult, name: str, t_end: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Time and signal ``name`` of a run, up to ``t_end`` (all samples if ``None``)."""
    t, x = res.t, res[name]
    if t_end is None:
        return t, x
    n = int(np.searchsorted(t, t_end, side="right"))
    return t[:n], x[:n]


def applied_signal(res: SimulationResult, command: str) -> str | None:
    """The signal of the applied rudder (``delta_s_act`` for ``delta_s``) if the run models its
    rudders as actuators, i.e. if the position differs from the command; ``None`` for ideal
    rudders, where the two are one signal."""
    name = res.spec.position(command)
    if name not in res.signals or command not in res.signals:
        return None
    return None if np.array_equal(res[name], res[command], equal_nan=True) else name


def peak(x: NDArray[np.float64]) -> float:
    """Largest finite ``|x|`` (0 for none): the scale a panel needs to show ``x``."""
    finite = np.abs(x[np.isfinite(x)])
    return float(finite.max()) if finite.size else 0.0


def comparable(signals: Sequence[NDArray[np.float64]]) -> bool:
    """``True`` if no signal's peak exceeds another's :data:`RANGE_RATIO` times, so that one
    shared y axis shows them all."""
    peaks = [peak(x) for x in signals]
    return not peaks or max(peaks) <= RANGE_RATIO * min(peaks)


def fit_to_applied(
    ax: Axes, applied: Sequence[NDArray[np.float64]], commands: Sequence[NDArray[np.float64]]
) -> None:
    """Fit ``ax``'s y range to the applied rudders if a command's peak exceeds theirs
    :data:`RANGE_RATIO` times (a saturated, runaway command), and say so in the panel: the
    rudder is what acts on the vehicle; the command then leaves the axis."""
    top = max((peak(x) for x in applied), default=0.0)
    runaway = max((peak(x) for x in commands), default=0.0)
    if runaway <= RANGE_RATIO * top:
        return
    finite = np.concatenate([x[np.isfinite(x)] for x in applied])
    if not finite.size:
        return
    lo, hi = float(finite.min()), float(finite.max())
    margin = 0.05 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-3)
    ax.set_ylim(lo - margin, hi + margin)
    ax.text(
        0.01,
        0.97,
        f"command off scale: |command| up to {runaway:.3g}",
        transform=ax.transAxes,
        fontsize="small",
        va="top",
        color="0.25",
        zorder=5,
        bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5},
    )
