"""The paper family's lane engine: a batch of paper runs in one call of the lane kernel, one
metrics row each (SPEC §6).

Owns what a lane of the paper's kernel can hold (:func:`lane_ready`), the batch key
(:func:`batch_key`), the packing of a batch into the inputs of
:func:`auvsmc.sim.lane_kernel.lanes_loop` and the rows from its sums (:func:`run_batch`);
:data:`PAPER_LANES` is what the family registers (:mod:`auvsmc.sim.paper_family`), and
:func:`auvsmc.sim.lanes.run_lanes` is the entry point.

Lanes of one scenario share its time tables; the noise is drawn per lane from the run's seed,
exactly as :func:`auvsmc.sim.engine.measurement_noise` draws it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import LAW_NONE, N_STATE
from auvsmc.errors import InputError
from auvsmc.model.plant import NO_FOLD, PAPER_SPEC
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import LaneEngine, seed_sequence
from auvsmc.sim.kernel_inputs import STATUS_DIVERGED
from auvsmc.sim.lane_kernel import (
    ErrorSums,
    LaneLaws,
    LaneLimits,
    LanePlants,
    LaneStops,
    LaneTimes,
    RudderSums,
    Streams,
    lanes_loop,
    new_stops,
    new_streams,
)
from auvsmc.sim.lanes import (
    LaneRun,
    MetricPlan,
    MetricRow,
    error_columns,
    metric_plan,
    reaching_from,
    rudder_columns,
    window_spectra,
)
from auvsmc.sim.metrics import MetricSettings
from auvsmc.sim.paper_engine import (
    StopRecord,
    fill_measurement_noise,
    run_outcome,
    saturation_note,
)

__all__ = ["PAPER_LANES", "batch_key", "lane_ready", "run_batch"]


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


def batch_key(scenario: Scenario) -> tuple[float, int, int, float]:
    """What a batch of paper runs shares: the sample time, RK4 steps, samples and duration."""
    p = scenario.packed
    return p.ts, p.n_sub, p.n_samples, float(scenario.duration)


def run_batch(runs: Sequence[LaneRun], settings: MetricSettings | None) -> list[MetricRow]:
    """The rows of a batch of lane-ready paper runs that share a :func:`batch_key`: one lane
    per run, all in one call of the kernel."""
    packed = [run.scenario.packed for run in runs]
    p0 = packed[0]
    plan = metric_plan(
        [run.scenario for run in runs],
        p0.n_samples,
        p0.ts,
        float(runs[0].scenario.duration),
        settings,
    )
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
    spectra = window_spectra(streams.window, stops.last, plan, packed[0].ts)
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


def _row(
    run: LaneRun,
    p: Any,
    lane: int,
    st: Streams,
    stops: LaneStops,
    plan: MetricPlan,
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
    row: dict[str, Any] = {"status": status}
    before, until = int(plan.windows.before[lane]), plan.until[lane]
    for j, ch in enumerate(PAPER_SPEC.outputs):
        row.update(error_columns(ch, _error_sums(st, lane, j), before, until, last, plan, ts))
    for i in range(len(PAPER_SPEC.surfaces)):
        row[f"reaching_time_s{i + 1}"] = reaching_from(int(st.reached[lane, i]), ts)
    singular = status == "singular"
    share, amplitude = spectra
    for i, short in enumerate(PAPER_SPEC.input_keys):
        row.update(rudder_columns(short, _rudder_sums(st, lane, i), singular, last, plan, ts))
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


def _error_sums(st: Streams, lane: int, j: int) -> ErrorSums:
    # A lane's stored sums of output j (the trapezoid's left ends are not stored: not needed).
    return ErrorSums(
        st.iae[lane, j],
        st.ise[lane, j],
        st.itae[lane, j],
        math.nan,
        math.nan,
        math.nan,
        st.steady_sq[lane, j],
        int(st.last_outside[lane, j]),
    )


def _rudder_sums(st: Streams, lane: int, i: int) -> RudderSums:
    # A lane's stored sums of rudder i (its last value is not stored: not needed).
    return RudderSums(
        st.sq_1[lane, i],
        st.sq_2[lane, i],
        st.max_abs[lane, i],
        st.max_abs_1[lane, i],
        st.max_step[lane, i],
        st.max_step_1[lane, i],
        math.nan,
        st.variation[lane, i],
        st.at_limit[lane, i],
    )


#: The paper family's lane engine, registered with the family.
PAPER_LANES = LaneEngine(ready=lane_ready, batch_key=batch_key, run=run_batch)
