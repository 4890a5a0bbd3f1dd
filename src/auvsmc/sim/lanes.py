"""The lane engine: many paper runs in one compiled call, one metrics row each (SPEC §6), no
signals.

:func:`run_lanes` takes runs a lane can hold (:func:`lane_ready`) and returns each run's
metrics row, message and failure time, as :func:`auvsmc.simulate` followed by
:func:`auvsmc.sim.metrics.summary` gives them, to the tolerance the tests state (1e-12
relative for the run, 1e-10 for a metric): the lane kernel
(:func:`auvsmc.sim.lane_kernel.lanes_loop`) steps each lane exactly as the scalar kernel steps
a run, and its metrics are running sums where :mod:`auvsmc.sim.metrics` reduces whole
signals. The batch runners (:func:`auvsmc.simulate_many`, the study chunks of
:mod:`auvsmc.studies.chunks`) send it their metric-only, lane-ready runs and run every other
run with :func:`auvsmc.simulate`.

Lanes are grouped by what they must share in one call: the sample time, the RK4 steps, the
number of samples and the duration. Lanes of one scenario share its time tables; the noise is
drawn per lane from the run's seed, exactly as :func:`auvsmc.sim.engine.measurement_noise`
draws it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import LAW_NONE, N_STATE
from auvsmc.errors import InputError
from auvsmc.model.plant import NO_FOLD, PAPER_SPEC
from auvsmc.model.scenario import Scenario
from auvsmc.sim.defaults import DEFAULT_LANES
from auvsmc.sim.engine import check_run
from auvsmc.sim.families import family_of, seed_sequence
from auvsmc.sim.kernel_inputs import STATUS_DIVERGED
from auvsmc.sim.lane_kernel import (
    LaneLaws,
    LaneLimits,
    LanePlants,
    LaneStops,
    LaneTimes,
    Streams,
    Windows,
    lanes_loop,
    new_stops,
    new_streams,
)
from auvsmc.sim.metrics import (
    REACHING_TOL,
    MetricSettings,
    band_content,
    covers,
    periodogram,
    scenario_onset,
    window_slice,
)
from auvsmc.sim.paper_engine import (
    StopRecord,
    fill_measurement_noise,
    run_outcome,
    saturation_note,
)

__all__ = ["DEFAULT_LANES", "LaneRun", "MetricRow", "lane_ready", "run_lanes"]


class LaneRun(NamedTuple):
    """One run for the lane engine: a paper scenario, a controller, the noise's seed."""

    scenario: Scenario
    controller: SlidingModeController
    seed: int | np.random.SeedSequence | None


class MetricRow(NamedTuple):
    """A run's metrics row (:func:`auvsmc.sim.metrics.summary`'s keys), its message and its
    failure time (None: it reached its end), as :class:`~auvsmc.sim.result.SimulationResult`
    has them."""

    metrics: dict[str, Any]
    message: str
    failure_time: float | None
    #: The state ``[v, r, psi, x_n, y]`` at the last complete sample (the result's last row).
    final_state: tuple[float, ...]


def lane_ready(scenario: object, controller: SlidingModeController) -> bool:
    """True if a lane can hold this run: a paper scenario with the scalar kernel's plain path
    (ideal rudders with magnitude and rate limits only, no cross-flow drag, no thruster on a
    speed profile) and a built-in law."""
    if not isinstance(scenario, Scenario) or controller.has_own_law or controller.law_id is None:
        return False
    if len(controller.state_names) > 2:
        return False
    p = scenario.packed
    return (
        p.drag is None
        and tuple(p.thruster_fold) == NO_FOLD
        and not p.time_constant.any()
        and not p.delay.any()
        and not p.dead_band.any()
        and not p.quantum.any()
    )


def _group_key(scenario: Scenario) -> tuple[float, int, int, float]:
    p = scenario.packed
    return p.ts, p.n_sub, p.n_samples, float(scenario.duration)


def run_lanes(
    runs: Sequence[LaneRun], settings: MetricSettings | None = None, lanes: int = DEFAULT_LANES
) -> list[MetricRow]:
    """The metrics rows of lane-ready runs (:func:`lane_ready`), in their order.

    Runs that share the sample time, RK4 steps and duration go in batches of ``lanes``.

    Raises
    ------
    InputError
        If ``lanes`` is not a positive integer, or a run is not lane-ready.
    """
    if not (isinstance(lanes, int) and not isinstance(lanes, bool) and lanes >= 1):
        raise InputError(f"lanes: must be a positive integer, got {lanes!r}")
    groups: dict[tuple[float, int, int, float], list[int]] = {}
    for index, run in enumerate(runs):
        if not lane_ready(run.scenario, run.controller):
            raise InputError(
                f"runs[{index}]: not lane-ready (a plug-in law, a servo, delay, dead band, "
                "quantum, drag or thruster profile): run it with simulate()"
            )
        # What simulate() checks and warns about a run (SamplingWarning), run by run.
        check_run(family_of(run.scenario), run.scenario, run.controller, "compiled")
        groups.setdefault(_group_key(run.scenario), []).append(index)
    rows: list[MetricRow | None] = [None] * len(runs)
    for members in groups.values():
        for start in range(0, len(members), lanes):
            batch = members[start : start + lanes]
            done = _run_batch([runs[i] for i in batch], settings)
            for index, row in zip(batch, done, strict=True):
                rows[index] = row
    return [row for row in rows if row is not None]


class _Plan(NamedTuple):
    """A batch's windows in time (SPEC §6) and as sample indices."""

    whole: tuple[float, float]
    steady: tuple[float, float]
    chattering: tuple[float, float]
    until: list[float]
    windows: Windows
    cutoff: float


def _indices(t: NDArray[np.float64], window: tuple[float, float]) -> tuple[int, int]:
    # The window's samples on the full time grid, as metrics' slice of a run's signals.
    m = window_slice(t, window)
    return m.start, m.stop


def _plan(runs: Sequence[LaneRun], settings: MetricSettings | None) -> _Plan:
    # No settings: summary()'s defaults, which are MetricSettings' (SPEC §6).
    settings = settings if settings is not None else MetricSettings()
    p = runs[0].scenario.packed
    end = float(runs[0].scenario.duration)
    t = (np.arange(p.n_samples) * p.ts).astype(np.float64)
    onset = settings.disturbance_onset
    until = [
        float(onset) if onset is not None else scenario_onset(run.scenario, end) for run in runs
    ]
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
        p.ts,
    )
    return _Plan(whole, steady, chattering, until, windows, settings.cutoff)


def _run_batch(runs: Sequence[LaneRun], settings: MetricSettings | None) -> list[MetricRow]:
    """One lane per run, all in one call of the kernel."""
    plan = _plan(runs, settings)
    packed = [run.scenario.packed for run in runs]
    n_lanes, n = len(runs), packed[0].n_samples
    laws = _laws([run.controller for run in runs])
    plants = LanePlants(
        np.array([p.coef_nominal for p in packed]), np.array([p.x0 for p in packed])
    )
    scenario_index: dict[int, int] = {}
    table_of = np.array(
        [scenario_index.setdefault(id(p), len(scenario_index)) for p in packed], dtype=np.int64
    )
    distinct = list({id(p): p for p in packed}.values())
    noise = np.zeros((n_lanes, 5, n))
    for lane, (run, p) in enumerate(zip(runs, packed, strict=True)):
        fill_measurement_noise(p, seed_sequence(run.seed), noise[lane])
    times = LaneTimes(
        _stacked([p.table for p in distinct]),
        _stacked([p.ref_table for p in distinct]),
        table_of,
        noise,
        packed[0].ts,
        packed[0].n_sub,
    )
    limits = LaneLimits(
        np.array([p.delta_max for p in packed]),
        np.array([p.rate_max for p in packed]),
        np.array([p.singular_tol for p in packed]),
        np.array([p.divergence_bound for p in packed]),
    )
    w = plan.windows
    streams = new_streams(n_lanes, max(w.chattering[1] - w.chattering[0], 0))
    stops = new_stops(n_lanes)
    lanes_loop(laws, plants, times, limits, w, streams, stops)
    spectra = _spectra(streams, stops, plan, packed[0].ts)
    return [
        _row(run, p, lane, streams, stops, plan, spectra, noise[lane])
        for lane, (run, p) in enumerate(zip(runs, packed, strict=True))
    ]


def _stacked(tables: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    """The scenarios' tables as one read-only (scenarios, rows, columns) array: a view of a
    lone scenario's (every lane of simulate_many's batch shares it), else a copy."""
    if len(tables) == 1:
        return tables[0][np.newaxis]
    stacked = np.stack(tables)
    stacked.setflags(write=False)  # the lone table's view is read-only: one kernel signature
    return stacked


def _laws(controllers: Sequence[SlidingModeController]) -> LaneLaws:
    state0 = np.zeros((len(controllers), 2))
    n_state = np.zeros(len(controllers), dtype=np.int64)
    for lane, ctrl in enumerate(controllers):
        initial = np.asarray(ctrl.initial_state(), dtype=np.float64)
        if initial.shape[0] != len(ctrl.state_names) or initial.shape[0] > N_STATE:
            raise InputError(
                f"{type(ctrl).__name__}: initial_state() must have one entry per state name "
                f"and at most {N_STATE}, got {initial.shape[0]} for {ctrl.state_names}"
            )
        state0[lane, : initial.shape[0]] = initial
        n_state[lane] = initial.shape[0]
    return LaneLaws(
        np.array(
            [LAW_NONE if c.law_id is None else int(c.law_id) for c in controllers], dtype=np.int64
        ),
        np.array([c.padded_parameters() for c in controllers]),
        state0,
        n_state,
        np.array([int(c.adaptation_mode) for c in controllers], dtype=np.int64),
        np.array([c.lam for c in controllers], dtype=np.float64),
    )


def _spectra(
    streams: Streams, stops: LaneStops, plan: _Plan, ts: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The high-frequency share and amplitude of every lane's rudders, (L, 2) each (NaN where
    the run does not cover the chattering window), from one FFT of all covered lanes."""
    n_lanes = stops.last.shape[0]
    share = np.full((n_lanes, 2), math.nan)
    amplitude = np.full((n_lanes, 2), math.nan)
    covered = np.array([covers(int(last) * ts, plan.chattering) for last in stops.last])
    if streams.window.shape[2] >= 4 and covered.any():
        s, a = band_content(periodogram(streams.window[covered], 1.0 / ts), plan.cutoff)
        share[covered], amplitude[covered] = s, a
    return share, amplitude


def _row(
    run: LaneRun,
    p: Any,
    lane: int,
    st: Streams,
    stops: LaneStops,
    plan: _Plan,
    spectra: tuple[NDArray[np.float64], NDArray[np.float64]],
    noise: NDArray[np.float64],
) -> MetricRow:
    """A lane's metrics row and message, as summary() and the scalar engine give them."""
    code, last = int(stops.status[lane]), int(stops.last[lane])
    ts, m = p.ts, last + 1
    x_last = stops.x_last[lane]
    psi_before = float(stops.psi_before[lane]) + float(noise[2, last - 1]) if last else math.nan
    stop = StopRecord(
        code,
        last,
        x_last,
        stops.x_diverged[lane] if code == STATUS_DIVERGED else x_last,
        float(x_last[2] + noise[2, last]),
        psi_before,
    )
    ctrl = run.controller
    status, failure_time, _, message = run_outcome(ctrl.display_name, p, stop)
    w = plan.windows
    row: dict[str, Any] = {"status": status}
    whole_ok = covers(last * ts, plan.whole)
    steady_ok = covers(last * ts, plan.steady)
    for j, ch in enumerate(PAPER_SPEC.outputs):
        row[f"iae_{ch}"] = float(st.iae[lane, j]) if whole_ok else math.nan
        row[f"ise_{ch}"] = float(st.ise[lane, j]) if whole_ok else math.nan
        row[f"itae_{ch}"] = float(st.itae[lane, j]) if whole_ok else math.nan
        count = min(w.steady[1], m) - w.steady[0]
        row[f"rms_{ch}"] = (
            math.sqrt(float(st.steady_sq[lane, j]) / count) if steady_ok and count > 0 else math.nan
        )
        row[f"convergence_time_{ch}"] = _convergence(
            int(st.last_outside[lane, j]), min(int(w.before[lane]), m), plan.until[lane], last, ts
        )
    for i in range(len(PAPER_SPEC.surfaces)):
        reached = int(st.reached[lane, i])
        row[f"reaching_time_s{i + 1}"] = reached * ts if reached >= 0 else math.inf
    singular = status == "singular"
    kept = m - 1 if singular else m
    chattering_ok = covers(last * ts, plan.chattering)
    span = plan.chattering[1] - plan.chattering[0]
    share, amplitude = spectra
    for i, short in enumerate(PAPER_SPEC.input_keys):
        if kept < 2:
            effort = max_abs = max_rate = math.nan
        else:
            effort = float(st.sq_2[lane, i] if singular else st.sq_1[lane, i]) * ts
            max_abs = float(st.max_abs_1[lane, i] if singular else st.max_abs[lane, i])
            step = float(st.max_step_1[lane, i] if singular else st.max_step[lane, i])
            max_rate = step / ts
        row[f"effort_{short}"] = effort
        row[f"max_abs_{short}"] = max_abs
        row[f"max_rate_{short}"] = max_rate
        row[f"chattering_{short}"] = (
            float(st.variation[lane, i]) / span if chattering_ok else math.nan
        )
        row[f"hf_share_{short}"] = float(share[lane, i])
        row[f"hf_amplitude_{short}"] = float(amplitude[lane, i])
    for i in range(1, len(PAPER_SPEC.surfaces) + 1):
        name = f"k_hat_{i}"
        index = ctrl.state_names.index(name) if name in ctrl.state_names else None
        row[f"{name}_final"] = math.nan if index is None else float(st.state_last[lane, index])
        row[f"{name}_max"] = math.nan if index is None else float(st.state_max[lane, index])
    # Ideal rudders: the positions are the rudders (SPEC §9), so are their measures.
    for short in PAPER_SPEC.input_keys:
        row[f"chattering_{short}_act"] = row[f"chattering_{short}"]
        row[f"hf_share_{short}_act"] = row[f"hf_share_{short}"]
        row[f"hf_amplitude_{short}_act"] = row[f"hf_amplitude_{short}"]
    at_limit = st.at_limit[lane] / m
    for i, short in enumerate(PAPER_SPEC.input_keys):
        row[f"saturated_{short}"] = float(at_limit[i])
    rudders = run.scenario.rudders
    if min(*rudders.max_angle, *rudders.max_rate) < math.inf:
        message += saturation_note(at_limit)
    return MetricRow(row, message, failure_time, tuple(float(x) for x in x_last))


def _convergence(last_outside: int, count: int, until: float, last: int, ts: float) -> float:
    # metrics.convergence_time from the last sample before `until` with |e| > tol.
    if not covers(last * ts, (0.0, until)):
        return math.nan
    if last_outside < 0:
        return 0.0
    if last_outside + 1 >= count:
        return math.inf
    return (last_outside + 1) * ts
