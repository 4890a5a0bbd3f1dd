"""The torpedo family's lane engine: a batch of guided runs, one metrics row each (SPEC §6 and
§11), no signals.

Owns what a torpedo lane holds (:func:`lane_ready`: every run of the family with a built-in
law, autopilot or manoeuvre, whatever its actuator model, current or path), the batch key, the
packing of each lane (the scalar run's own, :func:`auvsmc.sim.torpedo_inputs.loop_inputs` and
:func:`~auvsmc.sim.torpedo_inputs.torpedo_noise`) and the rows from the sums of
:func:`auvsmc.sim.torpedo_lane_kernel.torpedo_lane` (:func:`run_batch`). The rudders'
spectra of the whole batch come from one FFT; the message and failure time from the same
function as the scalar engine's (:func:`~auvsmc.sim.torpedo_inputs.run_outcome`).
:data:`TORPEDO_LANES` is what the family registers (:mod:`auvsmc.sim.torpedo_family`);
:func:`auvsmc.sim.lanes.run_lanes` is the entry point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from auvsmc.control.controllers import SlidingModeController
from auvsmc.model.torpedo_scenario import TORPEDO_SPEC, TorpedoScenario
from auvsmc.sim.families import LaneEngine, seed_sequence
from auvsmc.sim.lane_kernel import Spans
from auvsmc.sim.lanes import (
    LaneRun,
    MetricPlan,
    MetricRow,
    convergence_from,
    metric_plan,
    window_spectra,
)
from auvsmc.sim.metrics import MetricSettings, covers
from auvsmc.sim.path_metrics import path_progress
from auvsmc.sim.torpedo_inputs import loop_inputs, run_outcome, torpedo_noise
from auvsmc.sim.torpedo_kernel import TorpedoTimes
from auvsmc.sim.torpedo_lane_kernel import TorpedoLaneSums, torpedo_lane

__all__ = ["TORPEDO_LANES", "batch_key", "lane_ready", "run_batch"]


def lane_ready(scenario: object, controller: SlidingModeController) -> bool:
    """True if a lane can hold this run: a torpedo scenario and a built-in law (the baseline
    autopilots and the manoeuvres too); a plug-in law runs on the scalar engine."""
    return isinstance(scenario, TorpedoScenario) and not controller.has_own_law


def batch_key(scenario: TorpedoScenario) -> tuple[float, int, int, float]:
    """What a batch of torpedo runs shares: the sample time, RK4 steps, samples and duration
    (so the metric windows)."""
    return scenario.ts, scenario.n_sub, scenario.n_samples, float(scenario.duration)


def run_batch(runs: Sequence[LaneRun], settings: MetricSettings | None) -> list[MetricRow]:
    """The rows of a batch of torpedo runs that share a :func:`batch_key`: each lane one call
    of the kernel, the batch's spectra one FFT."""
    first: TorpedoScenario = runs[0].scenario
    n, ts = first.n_samples, first.ts
    plan = metric_plan([run.scenario for run in runs], n, ts, float(first.duration), settings)
    w = plan.windows
    spans = Spans(w.whole, w.steady, w.chattering, w.tol, w.reach_tol, w.ts)
    window = np.zeros((len(runs), 2, max(w.chattering[1] - w.chattering[0], 0)))
    sums: list[TorpedoLaneSums] = []
    for lane, run in enumerate(runs):
        sc: TorpedoScenario = run.scenario
        law, baselines, guidance, plant, limits = loop_inputs(sc, run.controller)
        times = TorpedoTimes(torpedo_noise(sc, seed_sequence(run.seed)), sc.ts, sc.n_sub)
        sums.append(
            torpedo_lane(
                law,
                baselines,
                guidance,
                plant,
                limits,
                times,
                spans,
                int(w.before[lane]),
                window[lane],
            )
        )
    last = np.array([a.last for a in sums], dtype=np.int64)
    spectra = window_spectra(window, last, plan, ts)
    return [
        _row(run, lane, a, plan, spectra)
        for lane, (run, a) in enumerate(zip(runs, sums, strict=True))
    ]


def _row(
    run: LaneRun,
    lane: int,
    a: TorpedoLaneSums,
    plan: MetricPlan,
    spectra: tuple[Any, Any],
) -> MetricRow:
    """A lane's metrics row and message, as summary() and the scalar engine give them."""
    sc: TorpedoScenario = run.scenario
    ctrl = run.controller
    ts, last = sc.ts, int(a.last)
    m = last + 1
    status, message, failure_time = run_outcome(sc, ctrl, int(a.code), m)
    w = plan.windows
    spec = TORPEDO_SPEC
    row: dict[str, Any] = {"status": status}
    (ch,) = spec.outputs
    whole_ok = covers(last * ts, plan.whole)
    e = a.error
    row[f"iae_{ch}"] = e.iae if whole_ok else math.nan
    row[f"ise_{ch}"] = e.ise if whole_ok else math.nan
    row[f"itae_{ch}"] = e.itae if whole_ok else math.nan
    count = min(w.steady[1], m) - w.steady[0]
    steady_ok = covers(last * ts, plan.steady) and count > 0
    row[f"rms_{ch}"] = math.sqrt(e.steady_sq / count) if steady_ok else math.nan
    row[f"convergence_time_{ch}"] = convergence_from(
        e.last_outside, min(int(w.before[lane]), m), plan.until[lane], last, ts
    )
    reached = a.surface.reached
    row["reaching_time_s1"] = reached * ts if reached >= 0 else math.inf
    singular = status == "singular"
    kept = m - 1 if singular else m
    chattering_ok = covers(last * ts, plan.chattering)
    span = plan.chattering[1] - plan.chattering[0]
    share, amplitude = spectra
    (short,) = spec.input_keys
    r = a.rudder
    if kept < 2:
        effort = max_abs = max_rate = math.nan
    else:
        effort = (r.sq_2 if singular else r.sq_1) * ts
        max_abs = r.max_abs_1 if singular else r.max_abs
        max_rate = (r.max_step_1 if singular else r.max_step) / ts
    row[f"effort_{short}"] = effort
    row[f"max_abs_{short}"] = max_abs
    row[f"max_rate_{short}"] = max_rate
    row[f"chattering_{short}"] = r.variation / span if chattering_ok else math.nan
    row[f"hf_share_{short}"] = float(share[lane, 0])
    row[f"hf_amplitude_{short}"] = float(amplitude[lane, 0])
    # The run logs its first controller state (k_hat_1 of an adaptive law) and no other.
    logged = ctrl.state_names[:1]
    row["k_hat_1_final"] = a.state.last[0] if "k_hat_1" in logged else math.nan
    row["k_hat_1_max"] = a.state.largest[0] if "k_hat_1" in logged else math.nan
    row[f"chattering_{short}_act"] = a.position.variation / span if chattering_ok else math.nan
    row[f"hf_share_{short}_act"] = float(share[lane, 1])
    row[f"hf_amplitude_{short}_act"] = float(amplitude[lane, 1])
    # A singular run's last sample flags NaN, and so does its mean.
    row[f"saturated_{short}"] = math.nan if singular else r.at_limit / m
    row.update(_path_row(sc, a, m))
    return MetricRow(row, message, failure_time, tuple(float(v) for v in a.x_last))


def _path_row(sc: TorpedoScenario, a: TorpedoLaneSums, m: int) -> dict[str, float]:
    # path_metrics' columns of the summary row (torpedo_family.PATH_COLUMNS) from the sums.
    p = a.path
    progress = path_progress(sc.guidance.waypoint_array(), p.leg, p.along)
    return {
        "cte_rms": math.sqrt(p.cte_sq / m),
        "cte_max": p.cte_max,
        "psi_err_rms": math.sqrt(p.psi_err_sq / m),
        "psi_err_max": p.psi_err_max,
        "progress": progress["progress"],
        "complete": progress["complete"],
        "t_complete": p.complete_at * sc.ts if p.complete_at >= 0 else math.nan,
    }


#: The torpedo family's lane engine, registered with the family.
TORPEDO_LANES = LaneEngine(ready=lane_ready, batch_key=batch_key, run=run_batch)
