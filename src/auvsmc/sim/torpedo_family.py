"""The torpedo family (SPEC §11): its scenario packed for the loop, its result, its metrics and
its registration.

Owns the packing of a :class:`~auvsmc.model.torpedo_scenario.TorpedoScenario` and a controller
into the inputs of :func:`~auvsmc.sim.torpedo_kernel.torpedo_loop` (the nominal model in
steering coordinates, the noise, the start, the rudder chain), the assembly of the
:class:`~auvsmc.sim.result.SimulationResult`, the path metrics of every summary row and the
one registration (the spec, :data:`~auvsmc.model.torpedo_scenario.TORPEDO_SPEC`, is the model
layer's; the loop, :mod:`auvsmc.sim.torpedo_kernel`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.guidance import (
    GUIDANCE_LAW_IDS,
)
from auvsmc.control.heading import (
    SURFACE_INTEGRAL,
    SURFACE_PLAIN,
    HeadingNominal,
    IntegralSMCParams,
    MssPIDParams,
    nomoto_nominal,
    sway_yaw_nominal,
)
from auvsmc.control.laws import LAW_NONE
from auvsmc.model.torpedo_dynamics import nomoto, sway_yaw_linear
from auvsmc.model.torpedo_scenario import TORPEDO_SPEC, TorpedoScenario
from auvsmc.sim.families import Episode, Family, RunRequest, register_family
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.metrics import register_family_metrics
from auvsmc.sim.path_metrics import path_metrics
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.torpedo_kernel import (
    AUTOPILOTS,
    LOG,
    STATUS,
    Baselines,
    Guidance,
    HeadingLaw,
    TorpedoOutputs,
    TorpedoPlant,
    TorpedoTimes,
    torpedo_loop,
)

__all__ = ["TORPEDO_FAMILY", "TORPEDO_SPEC", "run_torpedo"]


def heading_nominal(sc: TorpedoScenario) -> HeadingNominal:
    """The controller's nominal model of the scenario's vehicle, in steering coordinates (a
    positive command turns to starboard): Nomoto's ``(K, T)`` or the sway-yaw ``A, b``."""
    vessel = sc.vessel
    sign = vessel.rudder_sign
    if sc.heading.nominal == "nomoto":
        gain, time_constant = nomoto(vessel.coeffs, vessel.speed)
        return nomoto_nominal(sign * gain, time_constant)
    a, b = sway_yaw_linear(vessel.coeffs, vessel.speed)
    return sway_yaw_nominal(a, sign * np.asarray(b))


def torpedo_noise(sc: TorpedoScenario, sequence: np.random.SeedSequence) -> NDArray[np.float64]:
    # Channels r, psi, north, east, each from its own child of the run's seed sequence.
    stds = (sc.noise_r, sc.noise_psi, sc.noise_position, sc.noise_position)
    noise = np.zeros((sc.n_samples, 4))
    for i, std in enumerate(stds):
        if std > 0.0:
            child = np.random.SeedSequence(
                sequence.entropy, spawn_key=(*sequence.spawn_key, i), pool_size=sequence.pool_size
            )
            noise[:, i] = std * np.random.default_rng(child).standard_normal(sc.n_samples)
    return noise


def _start(sc: TorpedoScenario) -> NDArray[np.float64]:
    # Straight running at U through the water: over ground, U plus the current.
    vc, beta = sc.current.speed, sc.current.direction
    psi = sc.start.psi
    u0 = sc.vessel.speed + vc * math.cos(beta - psi)
    v0 = vc * math.sin(beta - psi)
    return np.array([u0, v0, 0.0, sc.start.north, sc.start.east, psi])


def loop_inputs(
    sc: TorpedoScenario, ctrl: SlidingModeController
) -> tuple[HeadingLaw, Baselines, Guidance, TorpedoPlant, LimitInputs]:
    n_state = min(len(ctrl.state_names), 1)
    law = HeadingLaw(
        AUTOPILOTS[sc.heading.autopilot],
        LAW_NONE if ctrl.law_id is None else int(ctrl.law_id),
        ctrl.padded_parameters(),
        np.asarray(ctrl.initial_state(), dtype=np.float64)[:n_state],
        float(ctrl.lam[0]),
        SURFACE_INTEGRAL if sc.heading.surface == "integral" else SURFACE_PLAIN,
        heading_nominal(sc),
        float(sc.vessel.rudder_sign),
        sc.heading.rudder_angle,
        sc.heading.switch_heading,
    )
    g = sc.guidance
    guidance = Guidance(
        GUIDANCE_LAW_IDS[g.law],
        np.ascontiguousarray(g.waypoint_array(), dtype=np.float64),
        g.lookahead,
        g.kappa if g.law == "ilos" else g.gamma,
        g.switching_radius,
        g.omega_n,
        g.zeta,
        g.r_max,
    )
    plant = TorpedoPlant(
        sc.vessel.coeffs,
        (sc.current.speed, sc.current.direction),
        _start(sc),
        sc.time_constant,
        sc.rudder.max_rate,
        sc.divergence_bound,
    )
    r = sc.rudder
    limits = LimitInputs(
        np.array([sc.max_angle]),
        np.array([r.max_rate]),
        0.0,
        sc.divergence_bound,
        np.array([sc.time_constant]),
        np.array([r.delay], dtype=np.int64),
        np.array([r.dead_band]),
        np.array([r.quantum]),
    )
    # The baselines' published gains, their reference model the scenario's ([guidance]
    # omega_n, zeta, r_max): every autopilot follows the same desired heading.
    ref_model = {"wn_d": g.omega_n, "zeta_d": g.zeta, "r_max": g.r_max}
    gains = sc.heading.baseline.model_dump()
    baselines = Baselines(
        IntegralSMCParams(**gains, **ref_model), MssPIDParams(**gains, **ref_model)
    )
    return law, baselines, guidance, plant, limits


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
    status = STATUS[int(code)]
    end = float(signals["t"][-1])
    reasons = {
        "ok": f"reached t = {end:g} s",
        "singular": f"the nominal input gain is not positive (t = {end:g} s)",
        "diverged": f"the state left |x| <= {sc.divergence_bound:g} after t = {end:g} s",
        "not_finite": f"the state is not finite after t = {end:g} s",
    }
    return SimulationResult(
        signals=signals,
        status=status,
        message=f"{ctrl.display_name}: {reasons[status]}",
        scenario=sc,
        controller=ctrl,
        seed=int(sequence.entropy) if isinstance(sequence.entropy, int) else None,
        engine="python" if use_python else "compiled",
        failure_time=None if status == "ok" else m * sc.ts,
        spec=spec,
    )


def _episode(scenario: TorpedoScenario, sequence: np.random.SeedSequence) -> Episode:
    # The Gymnasium environment's episode; imported here, as it imports this module.
    from auvsmc.sim.torpedo_episode import TorpedoEpisode

    return TorpedoEpisode(scenario, sequence)


#: The torpedo family's registration (:func:`auvsmc.sim.families.register_family`).
TORPEDO_FAMILY = register_family(
    Family(spec=TORPEDO_SPEC, scenario_type=TorpedoScenario, run=run_torpedo, episode=_episode)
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
