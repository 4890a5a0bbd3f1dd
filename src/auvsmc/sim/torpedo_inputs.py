"""A torpedo run's inputs and outcome (SPEC §11): a scenario and a controller packed for the
loop, and the status and message of how the loop ended.

Owns the packing of a :class:`~auvsmc.model.torpedo_scenario.TorpedoScenario` and a controller
into the inputs of :func:`~auvsmc.sim.torpedo_kernel.torpedo_loop` (the nominal model in
steering coordinates, the noise, the start, the rudder chain) and :func:`run_outcome`, which
both of the family's engines use: the scalar one (:mod:`auvsmc.sim.torpedo_family`) and the
lane engine (:mod:`auvsmc.sim.torpedo_lanes`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.guidance import GUIDANCE_LAW_IDS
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
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.torpedo_kernel import (
    AUTOPILOTS,
    STATUS,
    Baselines,
    Guidance,
    HeadingLaw,
    TorpedoPlant,
)

__all__ = ["heading_nominal", "loop_inputs", "run_outcome", "torpedo_noise"]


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


def run_outcome(
    sc: TorpedoScenario, ctrl: SlidingModeController, code: int, m: int
) -> tuple[str, str, float | None]:
    """``(status, message, failure_time)`` of a run whose loop returned ``code`` after ``m``
    samples (failure time None: it reached its end)."""
    status = STATUS[code]
    end = (m - 1) * sc.ts  # the result's last t (np.arange(m) * ts)
    reasons = {
        "ok": f"reached t = {end:g} s",
        "singular": f"the nominal input gain is not positive (t = {end:g} s)",
        "diverged": f"the state left |x| <= {sc.divergence_bound:g} after t = {end:g} s",
        "not_finite": f"the state is not finite after t = {end:g} s",
    }
    failure_time = None if status == "ok" else m * sc.ts
    return status, f"{ctrl.display_name}: {reasons[status]}", failure_time
