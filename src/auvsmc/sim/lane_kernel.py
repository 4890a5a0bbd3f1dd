"""The lane kernel: L paper runs in one call, their SPEC §6 metrics accumulated in the loop.

:func:`lanes_loop` runs L runs of the paper family (SPEC §4-§5), what a study runs when it
asks only for metrics. It writes no signal arrays. Each lane's sample is the scalar kernel's
own step (:func:`auvsmc.sim.kernel.controller_step`,
:func:`auvsmc.sim.sample_step.integrate_sample`), so a lane computes the same operations in
the same order as :func:`auvsmc.sim.kernel.closed_loop`; the metrics are sums over the samples
instead of numpy's reductions over the signals (pairwise sums), which is where the two
engines' numbers may differ in their last bits.

The lanes run one after another, each with its state and its running sums in registers
(:class:`LaneSums`). The sums' step functions are compiled once each and called, not inlined
at their call sites: inlined, they took 9 of the kernel's 22 s of compiling for 3 % of a run.
Two lockstep layouts were measured and left out (docs/performance.md):
stepping every lane one sample at a time through the same scalar step took 15 ms a run
instead of 4.4, because every lane's array views at every sample cost numba's reference
counting more than the sample itself; and a structure-of-arrays RK4, the lanes' sin/cos in
one loop and the arithmetic vectorized across lanes in another
(``benchmarks/soa_rk4.py``), gains under 10 %: the sin/cos calls, which numba cannot vectorize
without a vector math library, are most of the RK4's time.

A lane holds one run: its law and gains, nominal model, start, noise, time tables (shared by
the lanes that share a scenario, through :attr:`LaneTimes.table_of`) and rudder limits. A lane
that stops (singular, diverged) keeps its stop code, its last sample and the states its
message needs (:class:`LaneStops`); the other lanes do not depend on it.

The runs a lane can hold are those of the scalar kernel's plain path: built-in laws (Euler,
static or continuous adaptation), ideal rudders with magnitude and rate limits, no cross-flow
drag and no thruster on a speed profile (:func:`auvsmc.sim.paper_lanes.lane_ready`); the engine
runs every other run on the scalar kernel.

What the loop accumulates per lane (:class:`Streams`), sample ``k`` entering a metric when it
lies in that metric's window of sample indices (:class:`Windows`):

* per output ``j`` (``y``, ``psi``), from ``e = x - x_d``: the trapezoidal sums of ``|e|``,
  ``e^2`` and ``t |e|`` over ``[0, T]`` and the sum of ``e^2`` over the steady window, and the
  last sample before the convergence limit with ``|e| > tol``;
* per surface: the first sample at which ``s_i`` is within ``tol`` or left the sign of
  ``s_i(0)``;
* per rudder: the sums of ``delta^2`` and the largest ``|delta|`` and ``|delta_k -
  delta_k-1|`` without the last one or two samples (a singular run's last command is NaN and
  is left out, as :func:`auvsmc.sim.metrics.control_effort` does), the total variation over
  the chattering window, the samples at a limit; and the rudder over the chattering window,
  kept for its spectrum (computed after the loop, all lanes in one FFT);
* per controller-state entry: its last and largest value.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.control.laws import ADAPT_CONTINUOUS
from auvsmc.control.surfaces import NominalModel
from auvsmc.model.actuators import apply_rate_limit, saturate
from auvsmc.model.drag import NO_DRAG
from auvsmc.model.inputs import TABLE_U
from auvsmc.model.plant import NO_FOLD, at_surge_speed
from auvsmc.sim.kernel import controller_step, nominal_tuple, params_tuple
from auvsmc.sim.kernel_inputs import (
    STATUS_DIVERGED,
    STATUS_OK,
    SampleSetup,
    Servo,
    StageLaw,
    TimeInputs,
)
from auvsmc.sim.sample_step import integrate_sample, measure, reference_sample, within_bound

__all__ = [
    "LANE_RUNNING",
    "NOT_REACHED",
    "NO_ERROR",
    "NO_RUDDER",
    "NO_STATE",
    "ErrorSums",
    "LaneLaws",
    "LaneLimits",
    "LanePlants",
    "LaneStops",
    "LaneSums",
    "LaneTimes",
    "RudderSums",
    "Spans",
    "StateSums",
    "Streams",
    "SurfaceSums",
    "Windows",
    "error_step",
    "lanes_loop",
    "larger",
    "new_stops",
    "new_streams",
    "rudder_step",
    "state_step",
    "surface_step",
]

#: Status of a lane that has not stopped yet (the kernel's stop codes are >= 0).
LANE_RUNNING = -1

# The ideal rudders of every lane: no servo (their limits are LaneLimits').
_NO_SERVO = Servo(False, False, 0.0, 0.0, math.inf, math.inf)


class LaneLaws(NamedTuple):
    """The controllers of the lanes, one row each."""

    #: Reaching-law id per lane (a built-in law's ``LAW_*``), int64.
    law: NDArray[np.int64]
    #: Law parameters, (L, N_PARAMS).
    params: NDArray[np.float64]
    #: Initial controller state, zero-padded to 2 entries, (L, 2).
    state0: NDArray[np.float64]
    #: Controller-state entries per lane (0, 1 or 2), int64.
    n_state: NDArray[np.int64]
    #: Adaptation mode per lane (ADAPT_EULER or ADAPT_CONTINUOUS), int64.
    adapt_mode: NDArray[np.int64]
    #: Surface slopes ``[lam1, lam2]``, (L, 2).
    lam: NDArray[np.float64]


class LanePlants(NamedTuple):
    """The controllers' nominal models and the plants' initial states, one row per lane."""

    #: Nominal coefficients ``a11 ... b22``, (L, 8).
    coef_nominal: NDArray[np.float64]
    #: Initial state ``[v, r, psi, x_n, y]``, (L, 5).
    x0: NDArray[np.float64]


class LaneTimes(NamedTuple):
    """The time tables and the noise of the lanes."""

    #: The distinct scenarios' time tables (``PackedScenario.table`` of
    #: :mod:`auvsmc.model.packing`), stacked: (scenarios, RK4 nodes, columns).
    tables: NDArray[np.float64]
    #: Their reference tables, in the same order.
    ref_tables: NDArray[np.float64]
    #: Index into ``tables`` of each lane's scenario, int64 (L,).
    table_of: NDArray[np.int64]
    #: Measurement noise, (L, 5, N+1): channel ``[v, r, psi, x_n, y]``, then sample.
    noise: NDArray[np.float64]
    #: Controller sample time Ts (shared by the lanes).
    ts: float
    #: RK4 steps per sample (shared).
    n_sub: int


class LaneLimits(NamedTuple):
    """The rudders' limits and the stop criteria, one row per lane."""

    #: Magnitude limit per rudder, (L, 2) (``inf``: none).
    delta_max: NDArray[np.float64]
    #: Rate limit per rudder, (L, 2) (``inf``: none).
    rate_max: NDArray[np.float64]
    #: ``|cos psi_m|`` below which a lane stops as singular, (L,).
    singular_tol: NDArray[np.float64]
    #: State magnitude beyond which a lane stops as diverged, (L,).
    divergence_bound: NDArray[np.float64]


class Windows(NamedTuple):
    """The metrics' windows as half-open ranges of sample indices (SPEC §6)."""

    #: ``[0, T]``: the integrals IAE, ISE, ITAE.
    whole: tuple[int, int]
    #: The steady window of the RMS error.
    steady: tuple[int, int]
    #: The chattering window (total variation, spectrum).
    chattering: tuple[int, int]
    #: Per lane, the samples before the convergence limit (``t < until``), int64 (L,).
    before: NDArray[np.int64]
    #: Convergence tolerance on ``|e|``.
    tol: float
    #: Reaching tolerance on ``|s_i|`` (:func:`auvsmc.sim.metrics.reaching_time`).
    reach_tol: float
    #: The sample time Ts: the trapezoid's step.
    ts: float


class Spans(NamedTuple):
    """:class:`Windows` without its array: what every sample's sums read (numbers only, so
    that passing it costs no reference counting)."""

    whole: tuple[int, int]
    steady: tuple[int, int]
    chattering: tuple[int, int]
    tol: float
    reach_tol: float
    ts: float


class Streams(NamedTuple):
    """The metrics' sums of every lane at its end (:func:`new_streams`); a lane keeps them in
    registers while it runs (:class:`LaneSums`). Indices: lane, then channel (output,
    surface, rudder or state entry)."""

    #: Trapezoidal sums of ``|e|``, ``e^2``, ``t |e|`` over the whole window (L, 2) each.
    iae: NDArray[np.float64]
    ise: NDArray[np.float64]
    itae: NDArray[np.float64]
    #: Sum of ``e^2`` over the steady window.
    steady_sq: NDArray[np.float64]
    #: Last sample before the convergence limit with ``|e| > tol`` (-1: none), int64.
    last_outside: NDArray[np.int64]
    #: The first sample at which ``s_i`` reached (-1: never), int64.
    reached: NDArray[np.int64]
    #: Per rudder: the sum of ``delta^2`` over all but the last sample (``sq_1``) and all but
    #: the last two (``sq_2``).
    sq_1: NDArray[np.float64]
    sq_2: NDArray[np.float64]
    #: Largest ``|delta|``: over every sample, and over all but the last.
    max_abs: NDArray[np.float64]
    max_abs_1: NDArray[np.float64]
    #: Largest ``|delta_k - delta_k-1|``: over every sample, and without the last.
    max_step: NDArray[np.float64]
    max_step_1: NDArray[np.float64]
    #: Total variation over the chattering window.
    variation: NDArray[np.float64]
    #: Samples at which a limit acts.
    at_limit: NDArray[np.float64]
    #: The rudders over the chattering window, (L, 2, window length).
    window: NDArray[np.float64]
    #: Per controller-state entry: its value at the last sample, and its largest.
    state_last: NDArray[np.float64]
    state_max: NDArray[np.float64]


class LaneStops(NamedTuple):
    """How each lane ended, and what its message needs."""

    #: The kernel's stop code (STATUS_OK ...), int64 (L,).
    status: NDArray[np.int64]
    #: Index of the last complete sample, int64 (L,).
    last: NDArray[np.int64]
    #: The state at the last complete sample, (L, 5).
    x_last: NDArray[np.float64]
    #: The heading one sample before (for the sign-change message), (L,).
    psi_before: NDArray[np.float64]
    #: The diverged state after the last sample (NaN unless diverged), (L, 5).
    x_diverged: NDArray[np.float64]


def new_streams(lanes: int, window: int) -> Streams:
    """Empty running sums for ``lanes`` lanes and a chattering window of ``window`` samples."""

    def zeros() -> NDArray[np.float64]:
        return np.zeros((lanes, 2))

    def filled(value: float) -> NDArray[np.float64]:
        return np.full((lanes, 2), value)

    return Streams(
        iae=zeros(),
        ise=zeros(),
        itae=zeros(),
        steady_sq=zeros(),
        last_outside=np.full((lanes, 2), -1, dtype=np.int64),
        reached=np.full((lanes, 2), -1, dtype=np.int64),
        sq_1=zeros(),
        sq_2=zeros(),
        max_abs=filled(-math.inf),
        max_abs_1=filled(-math.inf),
        max_step=filled(-math.inf),
        max_step_1=filled(-math.inf),
        variation=zeros(),
        at_limit=zeros(),
        window=np.zeros((lanes, 2, window)),
        state_last=filled(math.nan),
        state_max=filled(-math.inf),
    )


def new_stops(lanes: int) -> LaneStops:
    """The stop record of ``lanes`` lanes, none stopped."""
    return LaneStops(
        np.full(lanes, LANE_RUNNING, dtype=np.int64),
        np.zeros(lanes, dtype=np.int64),
        np.zeros((lanes, 5)),
        np.zeros(lanes),
        np.full((lanes, 5), math.nan),
    )


@jit_inline
def _sign(value: float) -> float:
    # numpy's sign: 0 at 0, NaN for NaN.
    if value > 0.0:
        return 1.0
    if value < 0.0:
        return -1.0
    return value


@jit_inline
def larger(current: float, value: float) -> float:
    # max that propagates NaN, as np.max does: once NaN, NaN.
    if value > current or value != value:
        return value
    return current


@jit_inline
def _inside(k: int, window: tuple[int, int]) -> bool:
    return window[0] <= k < window[1]


class ErrorSums(NamedTuple):
    """The running sums of one output's tracking error ``e`` (numbers: kept in registers)."""

    iae: float
    ise: float
    itae: float
    #: ``|e|``, ``e^2``, ``t |e|`` at the previous sample (the trapezoid's left ends).
    prev_abs: float
    prev_sq: float
    prev_tabs: float
    steady_sq: float
    last_outside: int


class SurfaceSums(NamedTuple):
    """The sign of ``s_i(0)`` and the first sample that reached (-1: none yet)."""

    sign0: float
    reached: int


class RudderSums(NamedTuple):
    """The running sums of one rudder (see :class:`Streams`)."""

    sq_1: float
    sq_2: float
    max_abs: float
    max_abs_1: float
    max_step: float
    max_step_1: float
    prev: float
    variation: float
    at_limit: float


NO_ERROR = ErrorSums(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1)
NO_RUDDER = RudderSums(0.0, 0.0, -math.inf, -math.inf, -math.inf, -math.inf, 0.0, 0.0, 0.0)


@jit
def error_step(a: ErrorSums, k: int, e: float, before: int, w: Spans) -> ErrorSums:
    """``a`` with sample ``k`` of the error ``e`` (``before``: the samples before the
    convergence limit)."""
    t = k * w.ts  # the result's t_k (np.arange(m) * ts)
    f_abs = abs(e)
    f_sq = e**2
    f_tabs = t * f_abs
    iae, ise, itae = a.iae, a.ise, a.itae
    prev_abs, prev_sq, prev_tabs = a.prev_abs, a.prev_sq, a.prev_tabs
    if _inside(k, w.whole):
        if k > w.whole[0]:
            # np.trapezoid's terms, dx (f_k + f_k-1) / 2, summed in order.
            iae += w.ts * (f_abs + prev_abs) / 2.0
            ise += w.ts * (f_sq + prev_sq) / 2.0
            itae += w.ts * (f_tabs + prev_tabs) / 2.0
        prev_abs, prev_sq, prev_tabs = f_abs, f_sq, f_tabs
    steady_sq = a.steady_sq + f_sq if _inside(k, w.steady) else a.steady_sq
    last_outside = k if k < before and f_abs > w.tol else a.last_outside
    return ErrorSums(iae, ise, itae, prev_abs, prev_sq, prev_tabs, steady_sq, last_outside)


@jit
def surface_step(a: SurfaceSums, k: int, s: float, w: Spans) -> SurfaceSums:
    """``a`` with sample ``k`` of a sliding variable."""
    sign0 = _sign(s) if k == 0 else a.sign0
    if a.reached < 0 and (abs(s) <= w.reach_tol or _sign(s) != sign0):
        return SurfaceSums(sign0, k)
    return SurfaceSums(sign0, a.reached)


@jit
def rudder_step(a: RudderSums, k: int, d: float, limited: bool, w: Spans) -> RudderSums:
    """``a`` with sample ``k`` of a held rudder ``d`` (``limited``: a limit acts on it)."""
    sq_1, sq_2 = a.sq_1, a.sq_2
    max_abs_1, max_step, max_step_1 = a.max_abs_1, a.max_step, a.max_step_1
    variation = a.variation
    if k > 0:
        # The sums and maxima without the newest sample (a singular run's last is NaN).
        sq_2 = sq_1
        sq_1 += a.prev**2
        max_abs_1 = a.max_abs
        max_step_1 = max_step
        max_step = larger(max_step, abs(d - a.prev))
        if _inside(k - 1, w.chattering) and _inside(k, w.chattering):
            variation += abs(d - a.prev)
    at_limit = a.at_limit + 1.0 if limited else a.at_limit
    return RudderSums(
        sq_1,
        sq_2,
        larger(a.max_abs, abs(d)),
        max_abs_1,
        max_step,
        max_step_1,
        d,
        variation,
        at_limit,
    )


@jit_inline
def _store_output(st: Streams, lane: int, j: int, a: ErrorSums) -> None:
    st.iae[lane, j] = a.iae
    st.ise[lane, j] = a.ise
    st.itae[lane, j] = a.itae
    st.steady_sq[lane, j] = a.steady_sq
    st.last_outside[lane, j] = a.last_outside


@jit_inline
def _store_rudder(st: Streams, lane: int, i: int, a: RudderSums) -> None:
    st.sq_1[lane, i] = a.sq_1
    st.sq_2[lane, i] = a.sq_2
    st.max_abs[lane, i] = a.max_abs
    st.max_abs_1[lane, i] = a.max_abs_1
    st.max_step[lane, i] = a.max_step
    st.max_step_1[lane, i] = a.max_step_1
    st.variation[lane, i] = a.variation
    st.at_limit[lane, i] = a.at_limit


class StateSums(NamedTuple):
    """The controller state's entries at the last sample and their largest values."""

    last: tuple[float, float]
    largest: tuple[float, float]


class LaneSums(NamedTuple):
    """Every running sum of a lane at its end: the two outputs' errors, the two surfaces, the
    two rudders and the controller state (while the lane runs, each is a variable of its
    own, updated by its step function)."""

    error_y: ErrorSums
    error_psi: ErrorSums
    surface_1: SurfaceSums
    surface_2: SurfaceSums
    rudder_s: RudderSums
    rudder_b: RudderSums
    state: StateSums


NOT_REACHED = SurfaceSums(0.0, -1)
NO_STATE = StateSums((math.nan, math.nan), (-math.inf, -math.inf))


@jit
def state_step(a: StateSums, state: tuple[float, float], n_state: int) -> StateSums:
    """``a`` with the controller state ``(c0, c1)`` of a sample (its first ``n_state``
    entries)."""
    last, largest = a.last, a.largest
    if n_state > 0:
        last = (state[0], last[1])
        largest = (larger(largest[0], state[0]), largest[1])
    if n_state > 1:
        last = (last[0], state[1])
        largest = (largest[0], larger(largest[1], state[1]))
    return StateSums(last, largest)


@jit_inline
def _store(st: Streams, lane: int, a: LaneSums) -> None:
    """A finished lane's sums into the streams' rows."""
    _store_output(st, lane, 0, a.error_y)
    _store_output(st, lane, 1, a.error_psi)
    st.reached[lane, 0] = a.surface_1.reached
    st.reached[lane, 1] = a.surface_2.reached
    _store_rudder(st, lane, 0, a.rudder_s)
    _store_rudder(st, lane, 1, a.rudder_b)
    for i in range(2):
        st.state_last[lane, i] = a.state.last[i]
        st.state_max[lane, i] = a.state.largest[i]


@jit_inline
def _run_lane(
    laws: LaneLaws,
    plants: LanePlants,
    limits: LaneLimits,
    w: Windows,
    st: Streams,
    stops: LaneStops,
    lane: int,
    lane_times: TimeInputs,
) -> tuple[int, int]:
    """One lane from start to stop: :func:`auvsmc.sim.kernel.closed_loop`'s plain path step
    for step, each sample entering the lane's sums. Returns ``(code, last)``."""
    ts, n_sub = lane_times.ts, lane_times.n_sub
    table, ref_table, noise = lane_times.table, lane_times.ref_table, lane_times.noise
    n = noise.shape[0]
    per_step = 2 * n_sub
    n_state = laws.n_state[lane]
    n_int = n_state if laws.adapt_mode[lane] == ADAPT_CONTINUOUS else 0
    stage_law = StageLaw(
        laws.law[lane],
        params_tuple(laws.params[lane]),
        n_int,
        (laws.lam[lane, 0], laws.lam[lane, 1]),
    )
    setup = SampleSetup(lane_times, ts / n_sub, _NO_SERVO, NO_DRAG)
    coef_nominal = nominal_tuple(plants.coef_nominal[lane])
    max_s, max_b = limits.delta_max[lane, 0], limits.delta_max[lane, 1]
    rate_s, rate_b = limits.rate_max[lane, 0], limits.rate_max[lane, 1]
    singular_tol, bound = limits.singular_tol[lane], limits.divergence_bound[lane]
    before = w.before[lane]
    spans = Spans(w.whole, w.steady, w.chattering, w.tol, w.reach_tol, w.ts)
    # The rudders over the chattering window, kept for their spectrum.
    window, window_start = st.window[lane], w.chattering[0]
    x0 = plants.x0[lane]
    c0, c1 = laws.state0[lane, 0], laws.state0[lane, 1]
    z = (x0[0], x0[1], x0[2], x0[3], x0[4], c0, c1, 0.0, 0.0)
    delta_s = delta_b = 0.0  # rudders at rest before t = 0, for the rate limiter
    cos_prev = 1.0 if math.cos(x0[2] + noise[0, 2]) >= 0.0 else -1.0
    psi_before = z[2]
    error_y = error_psi = NO_ERROR
    surface_1 = surface_2 = NOT_REACHED
    rudder_s = rudder_b = NO_RUDDER
    state_sums = NO_STATE
    for k in range(n):
        row = k * per_step
        if n_int > 0:
            c0, c1 = z[5], z[6]
        u_k = table[row, TABLE_U]
        nominal = NominalModel(at_surge_speed(coef_nominal, NO_FOLD, u_k), u_k)
        noise_k = (noise[k, 0], noise[k, 1], noise[k, 2], noise[k, 3], noise[k, 4])
        measured = measure(z, noise_k)
        ref_k = reference_sample(ref_table, row)
        code, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_prev = controller_step(
            stage_law, nominal, measured, ref_k, (c0, c1), singular_tol, cos_prev
        )
        error_y = error_step(error_y, k, z[4] - ref_k[0], before, spans)
        error_psi = error_step(error_psi, k, z[2] - ref_k[3], before, spans)
        surface_1 = surface_step(surface_1, k, s1, spans)
        surface_2 = surface_step(surface_2, k, s2, spans)
        state_sums = state_step(state_sums, (c0, c1), n_state)
        if code != STATUS_OK:
            rudder_s = rudder_step(rudder_s, k, math.nan, False, spans)
            rudder_b = rudder_step(rudder_b, k, math.nan, False, spans)
            if _inside(k, spans.chattering):
                window[0, k - window_start] = window[1, k - window_start] = math.nan
            _store(
                st,
                lane,
                LaneSums(error_y, error_psi, surface_1, surface_2, rudder_s, rudder_b, state_sums),
            )
            _stop_state(stops, lane, z, psi_before)
            return code, k
        delta_s = apply_rate_limit(saturate(cmd_s, max_s), delta_s, rate_s, ts)
        delta_b = apply_rate_limit(saturate(cmd_b, max_b), delta_b, rate_b, ts)
        rudder_s = rudder_step(rudder_s, k, delta_s, delta_s != cmd_s, spans)
        rudder_b = rudder_step(rudder_b, k, delta_b, delta_b != cmd_b, spans)
        if _inside(k, spans.chattering):
            window[0, k - window_start] = delta_s
            window[1, k - window_start] = delta_b
        if k == n - 1:
            break
        if n_int == 0 and n_state > 0:
            c0 += ts * rate0
            if n_state > 1:
                c1 += ts * rate1
        psi_before = z[2]
        z_next = integrate_sample(setup, row, z, (delta_s, delta_b), noise_k, stage_law)
        if not within_bound(z_next, bound):
            _store(
                st,
                lane,
                LaneSums(error_y, error_psi, surface_1, surface_2, rudder_s, rudder_b, state_sums),
            )
            _stop_state(stops, lane, z, psi_before)
            for i in range(5):
                stops.x_diverged[lane, i] = z_next[i]
            return STATUS_DIVERGED, k
        z = z_next
    _store(
        st, lane, LaneSums(error_y, error_psi, surface_1, surface_2, rudder_s, rudder_b, state_sums)
    )
    _stop_state(stops, lane, z, psi_before)
    return STATUS_OK, n - 1


@jit_inline
def _stop_state(stops: LaneStops, lane: int, z: Any, psi_before: float) -> None:
    # The state at the last complete sample, and the heading one sample before it.
    for i in range(5):
        stops.x_last[lane, i] = z[i]
    stops.psi_before[lane] = psi_before


@jit
def lanes_loop(
    laws: LaneLaws,
    plants: LanePlants,
    times: LaneTimes,
    limits: LaneLimits,
    windows: Windows,
    streams: Streams,
    stops: LaneStops,
) -> None:
    """Run every lane to its end or its stop; fill ``streams`` and ``stops``.

    A lane is :func:`auvsmc.sim.kernel.closed_loop`'s plain path (ideal rudders with
    magnitude and rate limits) step for step; see the module docstring for what is
    accumulated, and why the lanes run one after another.
    """
    for lane in range(laws.law.shape[0]):
        scenario = times.table_of[lane]
        lane_times = TimeInputs(
            times.tables[scenario],
            times.ref_tables[scenario],
            times.noise[lane].T,
            times.ts,
            times.n_sub,
        )
        code, last = _run_lane(laws, plants, limits, windows, streams, stops, lane, lane_times)
        stops.status[lane] = code
        stops.last[lane] = last
