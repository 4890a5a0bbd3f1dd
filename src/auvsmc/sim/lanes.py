"""The lane engine: many metric-only runs in batches, one metrics row each (SPEC §6), no
signals.

:func:`run_lanes` takes runs a lane can hold (:func:`lane_ready`) and returns each run's
metrics row, message and failure time, as :func:`auvsmc.simulate` followed by
:func:`auvsmc.sim.metrics.summary` gives them, to the tolerance the tests state (1e-12
relative for the run, 1e-10 for a metric). Each family gives its own lane engine
(:class:`~auvsmc.sim.families.LaneEngine`, registered with the family): the paper's
(:mod:`auvsmc.sim.paper_lanes`) and the torpedo AUVs' (:mod:`auvsmc.sim.torpedo_lanes`). Its
kernel steps a run exactly as the family's scalar kernel does, and its metrics are running
sums where :mod:`auvsmc.sim.metrics` reduces whole signals. The batch runners
(:func:`auvsmc.simulate_many`, the study chunks of :mod:`auvsmc.studies.chunks`) send it their
metric-only, lane-ready runs and run every other run with :func:`auvsmc.simulate`.

Runs are grouped by family and by what a batch must share (the family's
:attr:`~auvsmc.sim.families.LaneEngine.batch_key`: the sample grid and the duration, so the
metric windows). This module also owns what the families' batches share: the windows as
sample indices (:func:`metric_plan`), the convergence time from the last sample outside the
tolerance (:func:`convergence_from`) and the rudders' spectra from their window buffers
(:func:`window_spectra`), and the metrics of an output and of a rudder from their sums
(:func:`error_columns`, :func:`rudder_columns`, :func:`chattering_from`,
:func:`reaching_from`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import InputError, InputTypeError
from auvsmc.sim.defaults import DEFAULT_LANES
from auvsmc.sim.families import LaneEngine, family_of
from auvsmc.sim.lane_kernel import ErrorSums, RudderSums, Windows
from auvsmc.sim.metrics import (
    REACHING_TOL,
    MetricSettings,
    band_content,
    covers,
    periodogram,
    scenario_onset,
    window_slice,
)

__all__ = [
    "DEFAULT_LANES",
    "LaneRun",
    "MetricPlan",
    "MetricRow",
    "chattering_from",
    "check_lanes",
    "convergence_from",
    "error_columns",
    "lane_ready",
    "metric_plan",
    "reaching_from",
    "rudder_columns",
    "run_lanes",
    "window_spectra",
]


class LaneRun(NamedTuple):
    """One run for the lane engine: a family's scenario, a controller, the noise's seed."""

    scenario: Any
    controller: SlidingModeController
    seed: int | np.random.SeedSequence | None


class MetricRow(NamedTuple):
    """A run's metrics row (:func:`auvsmc.sim.metrics.summary`'s keys), its message and its
    failure time (None: it reached its end), as :class:`~auvsmc.sim.result.SimulationResult`
    has them."""

    metrics: dict[str, Any]
    message: str
    failure_time: float | None
    #: The state at the last complete sample (the result's last row), in the family's
    #: ``spec.states`` order.
    final_state: tuple[float, ...]


def lane_ready(scenario: object, controller: SlidingModeController) -> bool:
    """True if a lane can hold this run: its family has a lane engine that takes it (the
    paper's: the scalar kernel's plain path with a built-in law; the torpedo AUVs': a built-in
    law or autopilot; see each family's ``lane_ready``)."""
    try:
        engine = family_of(scenario).lanes
    except InputTypeError:  # no family's scenario
        return False
    return engine is not None and engine.ready(scenario, controller)


def check_lanes(lanes: object) -> None:
    """Check a number of runs per lane batch: a positive integer (numpy's too, not a bool).

    Raises
    ------
    InputError
        Naming ``lanes`` and its allowed values.
    """
    if isinstance(lanes, bool) or not (isinstance(lanes, numbers.Integral) and int(lanes) >= 1):
        raise InputError(f"lanes: must be a positive integer, got {lanes!r}")


def run_lanes(
    runs: Sequence[LaneRun], settings: MetricSettings | None = None, lanes: int = DEFAULT_LANES
) -> list[MetricRow]:
    """The metrics rows of lane-ready runs (:func:`lane_ready`), in their order.

    Runs of one family that share its batch key go in batches of ``lanes``.

    Raises
    ------
    InputError
        If ``lanes`` is not a positive integer, or a run is not lane-ready.
    """
    # Imported here: the engine imports the paper's family, whose lane engine imports this.
    from auvsmc.sim.engine import check_run

    check_lanes(lanes)
    groups: dict[tuple[Any, ...], tuple[LaneEngine, list[int]]] = {}
    for index, run in enumerate(runs):
        if not lane_ready(run.scenario, run.controller):
            raise InputError(
                f"runs[{index}]: not lane-ready (a plug-in law, or what its family's lanes do "
                "not hold: see auvsmc.sim.lanes.lane_ready): run it with simulate()"
            )
        family = family_of(run.scenario)
        # What simulate() checks and warns about a run (SamplingWarning), run by run.
        check_run(family, run.scenario, run.controller, "compiled")
        assert family.lanes is not None  # lane_ready checked it
        key = (family.spec.family, *family.lanes.batch_key(run.scenario))
        groups.setdefault(key, (family.lanes, []))[1].append(index)
    rows: list[MetricRow | None] = [None] * len(runs)
    for engine, members in groups.values():
        for start in range(0, len(members), lanes):
            batch = members[start : start + lanes]
            done = engine.run([runs[i] for i in batch], settings)
            for index, row in zip(batch, done, strict=True):
                rows[index] = row
    return [row for row in rows if row is not None]


class MetricPlan(NamedTuple):
    """A batch's metric windows in time (SPEC §6) and as sample indices."""

    whole: tuple[float, float]
    steady: tuple[float, float]
    chattering: tuple[float, float]
    #: Per run, the end of its convergence window (its t_dist, or the settings').
    until: list[float]
    windows: Windows
    cutoff: float


def _indices(t: NDArray[np.float64], window: tuple[float, float]) -> tuple[int, int]:
    # The window's samples on the full time grid, as metrics' slice of a run's signals.
    m = window_slice(t, window)
    return m.start, m.stop


def metric_plan(
    scenarios: Sequence[Any],
    n_samples: int,
    ts: float,
    end: float,
    settings: MetricSettings | None,
) -> MetricPlan:
    """The windows of a batch of runs on one grid (``n_samples`` samples ``k Ts``, duration
    ``end``), as :func:`auvsmc.sim.metrics.summary` takes them with ``settings`` (None: its
    defaults, which are :class:`~auvsmc.sim.metrics.MetricSettings`')."""
    settings = settings if settings is not None else MetricSettings()
    t = (np.arange(n_samples) * ts).astype(np.float64)
    onset = settings.disturbance_onset
    until = [float(onset) if onset is not None else scenario_onset(sc, end) for sc in scenarios]
    whole = (0.0, end)
    steady = (settings.steady_start, max(settings.steady_start, end))
    chattering = (settings.chattering_start, max(settings.chattering_start, end))
    before = np.array([np.searchsorted(t, u - 1e-9, "left") for u in until], dtype=np.int64)
    windows = Windows(
        _indices(t, whole),
        _indices(t, steady),
        _indices(t, chattering),
        before,
        settings.tolerance,
        REACHING_TOL,
        ts,
    )
    return MetricPlan(whole, steady, chattering, until, windows, settings.cutoff)


def window_spectra(
    window: NDArray[np.float64], last: NDArray[np.int64], plan: MetricPlan, ts: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The high-frequency share and amplitude of each run's rudders (runs, channels) from
    their chattering-window buffers ``window`` (runs, channels, samples), NaN where a run
    (its last sample ``last``) does not cover the window: all covered runs in one FFT."""
    shape = window.shape[:2]
    share, amplitude = np.full(shape, math.nan), np.full(shape, math.nan)
    covered = np.array([covers(int(k) * ts, plan.chattering) for k in last], dtype=bool)
    if window.shape[2] >= 4 and covered.any():
        s, a = band_content(periodogram(window[covered], 1.0 / ts), plan.cutoff)
        share[covered], amplitude[covered] = s, a
    return share, amplitude


def convergence_from(last_outside: int, count: int, until: float, last: int, ts: float) -> float:
    """:func:`auvsmc.sim.metrics.convergence_time` from the last sample before ``until`` with
    ``|e| > tol`` (-1: none), of the ``count`` samples before it, for a run whose last sample
    is ``last``."""
    if not covers(last * ts, (0.0, until)):
        return math.nan
    if last_outside < 0:
        return 0.0
    if last_outside + 1 >= count:
        return math.inf
    return (last_outside + 1) * ts


def error_columns(
    ch: str, e: ErrorSums, before: int, until: float, last: int, plan: MetricPlan, ts: float
) -> dict[str, float]:
    """``iae_<ch>`` ... ``convergence_time_<ch>`` of :func:`auvsmc.sim.metrics.summary` from
    an output's sums ``e``, for a run whose last sample is ``last`` (``before``: the samples
    before its convergence limit ``until``). NaN for a window the run does not cover."""
    m = last + 1
    whole_ok = covers(last * ts, plan.whole)
    count = min(plan.windows.steady[1], m) - plan.windows.steady[0]
    steady_ok = covers(last * ts, plan.steady) and count > 0
    return {
        f"iae_{ch}": float(e.iae) if whole_ok else math.nan,
        f"ise_{ch}": float(e.ise) if whole_ok else math.nan,
        f"itae_{ch}": float(e.itae) if whole_ok else math.nan,
        f"rms_{ch}": math.sqrt(float(e.steady_sq) / count) if steady_ok else math.nan,
        f"convergence_time_{ch}": convergence_from(
            int(e.last_outside), min(before, m), until, last, ts
        ),
    }


def rudder_columns(
    short: str, r: RudderSums, singular: bool, last: int, plan: MetricPlan, ts: float
) -> dict[str, float]:
    """``effort_<short>``, ``max_abs_``, ``max_rate_`` and ``chattering_<short>`` of
    :func:`auvsmc.sim.metrics.summary` from a rudder's sums ``r``: a singular run's last
    command (NaN) is left out, as :func:`~auvsmc.sim.metrics.control_effort` does."""
    kept = last if singular else last + 1
    if kept < 2:
        effort = max_abs = max_rate = math.nan
    else:
        effort = float(r.sq_2 if singular else r.sq_1) * ts
        max_abs = float(r.max_abs_1 if singular else r.max_abs)
        max_rate = float(r.max_step_1 if singular else r.max_step) / ts
    return {
        f"effort_{short}": effort,
        f"max_abs_{short}": max_abs,
        f"max_rate_{short}": max_rate,
        f"chattering_{short}": chattering_from(r.variation, last, plan, ts),
    }


def chattering_from(variation: float, last: int, plan: MetricPlan, ts: float) -> float:
    """:func:`auvsmc.sim.metrics.chattering_index` from the total variation over the
    chattering window (NaN if the run, its last sample ``last``, does not cover it)."""
    if not covers(last * ts, plan.chattering):
        return math.nan
    return float(variation) / (plan.chattering[1] - plan.chattering[0])


def reaching_from(reached: int, ts: float) -> float:
    """:func:`auvsmc.sim.metrics.reaching_time` from the first sample that reached (-1:
    none)."""
    return reached * ts if reached >= 0 else math.inf
