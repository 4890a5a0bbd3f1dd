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
    chattering_from,
    error_columns,
    metric_plan,
    reaching_from,
    rudder_columns,
    window_spectra,
)
from auvsmc.sim.metrics import MetricSettings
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
    spec = TORPEDO_SPEC
    singular = status == "singular"
    (ch,) = spec.outputs
    (short,) = spec.input_keys
    share, amplitude = spectra
    row: dict[str, Any] = {"status": status}
    row.update(
        error_columns(ch, a.error, int(plan.windows.before[lane]), plan.until[lane], last, plan, ts)
    )
    row["reaching_time_s1"] = reaching_from(a.surface.reached, ts)
    row.update(rudder_columns(short, a.rudder, singular, last, plan, ts))
    row[f"hf_share_{short}"] = float(share[lane, 0])
    row[f"hf_amplitude_{short}"] = float(amplitude[lane, 0])
    # The run logs its first controller state (k_hat_1 of an adaptive law) and no other.
    logged = ctrl.state_names[:1]
    row["k_hat_1_final"] = a.state.last[0] if "k_hat_1" in logged else math.nan
    row["k_hat_1_max"] = a.state.largest[0] if "k_hat_1" in logged else math.nan
    row[f"chattering_{short}_act"] = chattering_from(a.position.variation, last, plan, ts)
    row[f"hf_share_{short}_act"] = float(share[lane, 1])
    row[f"hf_amplitude_{short}_act"] = float(amplitude[lane, 1])
    # A singular run's last sample flags NaN, and so does its mean.
    row[f"saturated_{short}"] = math.nan if singular else a.rudder.at_limit / m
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
