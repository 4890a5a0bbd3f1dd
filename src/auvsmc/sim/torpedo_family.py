"""The torpedo family (SPEC §11): its run, its result, its metrics and its registration.

Owns a run of the family (:func:`run_torpedo`: the loop on the packed inputs, the assembly of
the :class:`~auvsmc.sim.result.SimulationResult`), the path metrics of every summary row and
the one registration, with the family's lane engine (the spec,
:data:`~auvsmc.model.torpedo_scenario.TORPEDO_SPEC`, is the model layer's; the packing,
:mod:`auvsmc.sim.torpedo_inputs`; the loop, :mod:`auvsmc.sim.torpedo_kernel`; the lanes,
:mod:`auvsmc.sim.torpedo_lanes`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted
from auvsmc.model.torpedo_scenario import TORPEDO_SPEC, TorpedoScenario
from auvsmc.sim.families import Episode, Family, RunRequest, register_family
from auvsmc.sim.metrics import register_family_metrics
from auvsmc.sim.path_metrics import path_metrics
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.torpedo_inputs import loop_inputs, run_outcome, torpedo_noise
from auvsmc.sim.torpedo_kernel import (
    LOG,
    TorpedoOutputs,
    TorpedoTimes,
    torpedo_loop,
)
from auvsmc.sim.torpedo_lanes import TORPEDO_LANES

__all__ = ["TORPEDO_FAMILY", "TORPEDO_SPEC", "run_torpedo"]


def run_torpedo(request: RunRequest) -> SimulationResult:
    """One simulation of the torpedo family, its signals named by :data:`TORPEDO_SPEC`."""
    sc, ctrl, sequence, _, use_python = request
    law, baselines, guidance, plant, limits = loop_inputs(sc, ctrl)
    noise = torpedo_noise(sc, sequence)
    n, n_state = sc.n_samples, law.state0.shape[0]
    out = TorpedoOutputs(np.empty((n, 6)), np.empty((n, len(LOG))), np.empty((n, n_state)))
    kernel: Any
    if not use_python:
        kernel = torpedo_loop
    elif ctrl.has_own_law:  # a plug-in law: its own terms in place of the built-in dispatcher
        kernel = interpreted(torpedo_loop, law_terms=ctrl.plugin_law_terms)
    else:
        kernel = interpreted(torpedo_loop)
    code, last = kernel(
        law, baselines, guidance, plant, limits, TorpedoTimes(noise, sc.ts, sc.n_sub), out
    )
    m = int(last) + 1
    spec = TORPEDO_SPEC
    signals: dict[str, NDArray[np.float64]] = {"t": np.arange(m) * sc.ts}
    for i, name in enumerate(spec.states):
        signals[name] = out.x[:m, i]
    log = {name: out.log[:m, i] for i, name in enumerate(LOG)}
    signals[spec.measured("psi")] = out.x[:m, 5] + noise[:m, 1]
    signals[spec.desired("psi")] = log["psi_d"]
    # psi~ wrapped to (-pi, pi]: a heading error of a full turn is none.
    signals[spec.error("psi")] = np.angle(np.exp(1j * (out.x[:m, 5] - log["psi_d"])))
    signals["s"] = log["s"]
    signals["delta"] = log["delta"]
    for i, name in enumerate(ctrl.state_names[:n_state]):
        signals[name] = out.state[:m, i]
    signals[spec.position("delta")] = log["delta_act"]
    signals[spec.saturated("delta")] = log["saturated"]
    for name in ("psi_ref", "r_d", "cross_track", "leg"):
        signals[name] = log[name]
    status, message, failure_time = run_outcome(sc, ctrl, int(code), m)
    return SimulationResult(
        signals=signals,
        status=status,
        message=message,
        scenario=sc,
        controller=ctrl,
        seed=int(sequence.entropy) if isinstance(sequence.entropy, int) else None,
        engine="python" if use_python else "compiled",
        failure_time=failure_time,
        spec=spec,
    )


def _episode(scenario: TorpedoScenario, sequence: np.random.SeedSequence) -> Episode:
    # The Gymnasium environment's episode; imported here, as it imports this module.
    from auvsmc.sim.torpedo_episode import TorpedoEpisode

    return TorpedoEpisode(scenario, sequence)


#: The torpedo family's registration (:func:`auvsmc.sim.families.register_family`).
TORPEDO_FAMILY = register_family(
    Family(
        spec=TORPEDO_SPEC,
        scenario_type=TorpedoScenario,
        run=run_torpedo,
        episode=_episode,
        lanes=TORPEDO_LANES,
    )
)

#: The path metrics of every torpedo run's summary row (SPEC §11; per leg and per waypoint:
#: :func:`auvsmc.sim.path_metrics.path_metrics`, on the result).
PATH_COLUMNS = (
    "cte_rms",
    "cte_max",
    "psi_err_rms",
    "psi_err_max",
    "progress",
    "complete",
    "t_complete",
)


def run_path_metrics(res: SimulationResult) -> dict[str, float]:
    """The path metrics of a torpedo run (:func:`~auvsmc.sim.path_metrics.path_metrics` with
    the logged leg index): cross-track error, heading error, progress, per leg and waypoint."""
    sc = res.scenario
    assert isinstance(sc, TorpedoScenario)
    return path_metrics(
        res.t,
        res.x_n,
        res.y_e,
        res.psi,
        res.psi_ref,
        sc.guidance.waypoint_array(),
        leg=res.leg.astype(np.int64),
        switching_radius=sc.guidance.switching_radius,
    )


register_family_metrics(TORPEDO_SPEC.family, PATH_COLUMNS, run_path_metrics)
