"""The torpedo family's lane kernel: one guided run with its metrics summed in the loop (SPEC
§6 and §11), no signals written.

:func:`torpedo_lane` is :func:`auvsmc.sim.torpedo_kernel.torpedo_loop` for a run whose
signals nobody keeps (every ``montecarlo``, ``sweep`` and ``tune`` run of the family): the
same sample, made of the same compiled pieces in the same order (guidance, heading
controller, rudder chain, reference model, RK4 with the servo), and instead of the logged
signals, the running sums that :func:`auvsmc.sim.metrics.summary` and
:func:`auvsmc.sim.path_metrics.path_metrics` reduce them to. The SPEC §6 sums are the paper
lanes' step functions (:mod:`auvsmc.sim.lane_kernel`: the heading error's
:class:`~auvsmc.sim.lane_kernel.ErrorSums`, the surface's reaching, the rudder's and its
position's sums, the controller state); the path sums are :class:`PathSums`. The heading error
is ``e = psi - psi_d`` wrapped to ``(-pi, pi]``: ``e`` itself when it is there already, else
``atan2(sin e, cos e)``, the result's ``np.angle(exp(i e))`` (the two agree to an ulp inside
the interval, and the shortcut saves 5 % of a run). The path's heading error ``psi - psi_ref``
is wrapped as :func:`~auvsmc.sim.path_metrics.path_metrics` wraps it.

The loop's orchestration is written here a second time, on purpose: the scalar loop with its
sample as one shared inlined function ran 12 % slower (measured; numba's inlining copies the
array-holding arguments of every nested call). The tests hold the two loops to each other:
every metric of a lane equals the scalar run's to 1e-10 for every law, autopilot, actuator
model and stop reason (tests/test_torpedo_lanes.py).

A batch's lanes are separate calls (:mod:`auvsmc.sim.torpedo_lanes`): a guided run costs 15-30
ms, against which a call's dispatch is nothing, and each lane may have its own vehicle, path
and number of waypoints. The rudder and its position over the chattering window are kept in
``window`` for one FFT of the whole batch.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit
from auvsmc.control.guidance import leg_geometry
from auvsmc.control.heading import AutopilotState
from auvsmc.sim.kernel_inputs import LimitInputs
from auvsmc.sim.lane_kernel import (
    NO_ERROR,
    NO_RUDDER,
    NO_STATE,
    NOT_REACHED,
    ErrorSums,
    RudderSums,
    Spans,
    StateSums,
    SurfaceSums,
    error_step,
    larger,
    rudder_step,
    state_step,
    surface_step,
)
from auvsmc.sim.rudders import one_rudder
from auvsmc.sim.torpedo_kernel import (
    AUTOPILOT_SMC,
    STATUS_DIVERGED,
    STATUS_NOT_FINITE,
    STATUS_OK,
    STATUS_SINGULAR,
    Baselines,
    Guidance,
    HeadingLaw,
    TorpedoPlant,
    TorpedoTimes,
    autopilot_command,
    guide,
    next_reference,
    rk4_step,
)

__all__ = ["PathSums", "TorpedoLaneSums", "torpedo_lane"]


class PathSums(NamedTuple):
    """The running sums of the path metrics (``auvsmc.sim.torpedo_family.PATH_COLUMNS``)."""

    #: Sum of the squared cross-track error and its largest magnitude (m², m).
    cte_sq: float
    cte_max: float
    #: Sum of the squared wrapped ``psi - psi_ref`` and its largest magnitude (rad², rad).
    psi_err_sq: float
    psi_err_max: float
    #: The first sample on the last leg (the path complete; -1: not yet).
    complete_at: int
    #: The active leg and the along-track distance on it at the latest sample (m).
    leg: int
    along: float


class TorpedoLaneSums(NamedTuple):
    """How a lane ended and every sum of its metrics."""

    #: The loop's stop code (``STATUS_OK`` ...) and its last complete sample.
    code: int
    last: int
    error: ErrorSums
    surface: SurfaceSums
    #: The held rudder and its position (the servo's, else the held rudder).
    rudder: RudderSums
    position: RudderSums
    state: StateSums
    path: PathSums
    #: The state ``[u, v, r, x_n, y_e, psi]`` at the last complete sample.
    x_last: tuple[float, float, float, float, float, float]


_NO_PATH = PathSums(0.0, -math.inf, 0.0, -math.inf, -1, 0, 0.0)


@jit
def _path_step(
    a: PathSums, k: int, cte: float, along: float, leg: int, heading_error: float, last_leg: int
) -> PathSums:
    """``a`` with sample ``k`` on ``leg`` (``heading_error``: ``psi - psi_ref``, unwrapped)."""
    # path_metrics' wrap to (-pi, pi], the same operations in the same order (np.ceil: numba's
    # math.ceil returns an integer, which overflows for a diverged heading).
    wrapped = heading_error - 2.0 * np.pi * np.ceil((heading_error - np.pi) / (2.0 * np.pi))
    complete_at = k if a.complete_at < 0 and leg >= last_leg else a.complete_at
    return PathSums(
        a.cte_sq + cte * cte,
        larger(a.cte_max, abs(cte)),
        a.psi_err_sq + wrapped * wrapped,
        larger(a.psi_err_max, abs(wrapped)),
        complete_at,
        leg,
        along,
    )


@jit
def torpedo_lane(
    law: HeadingLaw,
    baselines: Baselines,
    guidance: Guidance,
    plant: TorpedoPlant,
    limits: LimitInputs,
    times: TorpedoTimes,
    spans: Spans,
    before: int,
    window: NDArray[np.float64],
) -> TorpedoLaneSums:
    """One run of :func:`~auvsmc.sim.torpedo_kernel.torpedo_loop`, its metrics summed.

    ``spans`` are the metric windows as sample indices, ``before`` the samples before the
    convergence limit; ``window`` (2, chattering-window samples) receives the held rudder and
    its position over the chattering window. The sample is the scalar loop's, line for line
    (module docstring).
    """
    n = times.noise.shape[0]
    n_state = law.state0.shape[0]
    c0 = law.state0[0] if n_state > 0 else 0.0
    x0 = plant.x0
    x = (x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], 0.0)
    psi0 = x0[5]
    ref = (psi0, 0.0, 0.0)
    ap = AutopilotState(0.0, psi0, 0.0, 0.0)
    z = g_state = 0.0
    leg = 0
    queue = np.zeros((limits.delay[0] + 1, 1))
    previous = 0.0
    h = times.ts / times.n_sub
    waypoints = guidance.waypoints
    last_leg = waypoints.shape[0] - 1
    start = spans.chattering[0]
    error, surface, state = NO_ERROR, NOT_REACHED, NO_STATE
    rudder = position = NO_RUDDER
    path = _NO_PATH
    for k in range(n):
        x_k = (x[0], x[1], x[2], x[3], x[4], x[5])
        noise = times.noise[k]
        north, east = x[3] + noise[2], x[4] + noise[3]
        measured = (x[1], x[2] + noise[0], x[5] + noise[1])
        psi_target, g_rate, next_leg = guide(guidance, leg, north, east, g_state)
        s, cmd, rate0, z_rate, next_ap = autopilot_command(
            law, baselines, measured, ref, psi_target, (z, c0, ap), times.ts
        )
        psi_d = ref[0] if law.autopilot == AUTOPILOT_SMC else ap.psi_d
        e = x[5] - psi_d
        if not -math.pi < e <= math.pi:
            e = math.atan2(math.sin(e), math.cos(e))
        error = error_step(error, k, e, before, spans)
        surface = surface_step(surface, k, s, spans)
        state = state_step(state, (c0, 0.0), n_state)
        _, along, cte, _ = leg_geometry(waypoints, leg, x[3], x[4])
        path = _path_step(path, k, cte, along, leg, x[5] - psi_target, last_leg)
        in_window = spans.chattering[0] <= k < spans.chattering[1]
        if math.isnan(cmd):  # before the saturation, which would hide it
            rudder = rudder_step(rudder, k, math.nan, False, spans)
            position = rudder_step(position, k, math.nan, False, spans)
            if in_window:
                window[0, k - start] = window[1, k - start] = math.nan
            return TorpedoLaneSums(
                STATUS_SINGULAR, k, error, surface, rudder, position, state, path, x_k
            )
        held, act, limited = one_rudder(
            law.sign * cmd, k, queue, 0, limits, previous, x[6], times.ts
        )
        previous = held
        at = act if plant.time_constant > 0.0 else held
        rudder = rudder_step(rudder, k, held, limited, spans)
        position = rudder_step(position, k, at, False, spans)
        if in_window:
            window[0, k - start] = held
            window[1, k - start] = at
        if k == n - 1:
            break
        c0 += times.ts * rate0
        z += times.ts * z_rate
        g_state += times.ts * g_rate
        leg = next_leg
        ap = next_ap
        ref = next_reference(guidance, ref, psi_target, times.ts)
        for _ in range(times.n_sub):
            x = rk4_step(x, held, plant, h)
        big = max(abs(x[0]), abs(x[1]), abs(x[2]), abs(x[3]), abs(x[4]), abs(c0))
        if not big <= plant.bound:
            code = STATUS_NOT_FINITE if math.isnan(big) else STATUS_DIVERGED
            return TorpedoLaneSums(code, k, error, surface, rudder, position, state, path, x_k)
    x_k = (x[0], x[1], x[2], x[3], x[4], x[5])
    return TorpedoLaneSums(STATUS_OK, n - 1, error, surface, rudder, position, state, path, x_k)
