"""The closed-loop simulation kernel: sampled controller, zero-order hold, RK4 plant (SPEC §4-§5).

One function, :func:`closed_loop`, runs a whole simulation over preallocated arrays and
allocates nothing per step. It is compiled by numba for the built-in laws and run by the
interpreter (through :func:`auvsmc._jit.interpreted`) for laws written in plain Python: the
same source in both cases.

At each controller instant ``t_k = k Ts``:

1. log the true state ``x_k``; measure ``m_k = x_k + noise_k``;
2. compute ``S_k`` from ``m_k`` and the desired outputs; stop with status ``singular`` if
   ``|cos psi_m| < tol`` or if ``cos psi_m`` changed sign since ``t_k-1`` (B_n of eq. (18) is
   singular at ``cos psi = 0``);
3. ``R_k = R(S_k, c_k)``; ``delta_k = B_n^-1 (N_r'' - A_n [v, r] + R_k)``, then rudder
   saturation and rate limit; ``delta_k`` is held on ``[t_k, t_k+1)``;
4. the controller state (e.g. Khat) moves by forward Euler, ``c_{k+1} = c_k + Ts c'(S_k)``,
   or, in continuous mode, is integrated with the plant from the stage states;
5. the plant is integrated over ``[t_k, t_k+1]`` by ``n_sub`` classical RK4 steps; parameter
   variation and disturbances enter at every stage time (read from the scenario's time tables,
   :func:`auvsmc.model.inputs.time_tables`, evaluated once per scenario). A non-finite state, or one
   beyond the divergence bound, stops the run with status ``diverged``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.control.laws import ADAPT_CONTINUOUS, Params, law_terms
from auvsmc.control.surfaces import ReferenceSample, control_from_reaching, sliding_variables
from auvsmc.model.inputs import TABLE_COEF, TABLE_CURRENT, TABLE_DIST, disturbance_on_plant
from auvsmc.model.plant import CoefficientTuple, plant_derivative

__all__ = [
    "STATUS_CODES",
    "closed_loop",
    "controller_step",
    "integrate_sample",
]


# Classical RK4: stage nodes (in half steps) and weights 6 b_i.
_RK_HALF_STEPS = (0, 1, 1, 2)
_RK_WEIGHTS = (1.0, 2.0, 2.0, 1.0)

STATUS_OK = 0
STATUS_SINGULAR = 1
STATUS_DIVERGED = 2
#: Status code of the kernel -> status name of the result.
STATUS_CODES = {STATUS_OK: "ok", STATUS_SINGULAR: "singular", STATUS_DIVERGED: "diverged"}

# The integrated state is a 7-tuple (v, r, psi, x_n, y, c_0, c_1) and every inner-loop function
# takes and returns plain numbers: numba keeps them in registers, whereas each array passed to
# a function costs two atomic reference-count operations per call.
State = tuple[float, float, float, float, float, float, float]


@jit_inline
def _axpy(z: State, a: float, k: State) -> State:
    return (
        z[0] + a * k[0],
        z[1] + a * k[1],
        z[2] + a * k[2],
        z[3] + a * k[3],
        z[4] + a * k[4],
        z[5] + a * k[5],
        z[6] + a * k[6],
    )


@jit_inline
def _coefficients(table: NDArray[np.float64], row: int) -> CoefficientTuple:
    c = TABLE_COEF
    return (
        table[row, c],
        table[row, c + 1],
        table[row, c + 2],
        table[row, c + 3],
        table[row, c + 4],
        table[row, c + 5],
        table[row, c + 6],
        table[row, c + 7],
    )


@jit_inline
def _reference(ref_table: NDArray[np.float64], row: int) -> ReferenceSample:
    return (
        ref_table[row, 0],
        ref_table[row, 1],
        ref_table[row, 2],
        ref_table[row, 3],
        ref_table[row, 4],
        ref_table[row, 5],
    )


@jit_inline
def _derivative(
    table: NDArray[np.float64],
    ref_table: NDArray[np.float64],
    row: int,
    z: State,
    delta_s: float,
    delta_b: float,
    noise: tuple[float, float, float, float],
    law: int,
    p: Params,
    n_int: int,
    lam1: float,
    lam2: float,
    u: float,
) -> State:
    """Closed-loop right-hand side at the node time of ``table[row]`` (rudders held)."""
    coef = _coefficients(table, row)
    d_v, d_r = disturbance_on_plant(
        table[row, TABLE_DIST],
        table[row, TABLE_DIST + 1],
        table[row, TABLE_DIST + 2],
        table[row, TABLE_DIST + 3],
        z[2],
    )
    v_dot, r_dot, psi_dot, x_dot, y_dot = plant_derivative(
        z[0],
        z[1],
        z[2],
        delta_s,
        delta_b,
        coef,
        u,
        d_v,
        d_r,
        table[row, TABLE_CURRENT],
        table[row, TABLE_CURRENT + 1],
    )
    c0_dot = c1_dot = 0.0
    if n_int > 0:
        # Continuous adaptation: the law's state moves with S of the stage state, measured with
        # the noise sample held since t_k (noise on v, r, psi, y).
        s1, s2, _ = sliding_variables(
            z[0] + noise[0],
            z[1] + noise[1],
            z[2] + noise[2],
            z[4] + noise[3],
            _reference(ref_table, row),
            lam1,
            lam2,
            u,
        )
        _, _, c0_dot, c1_dot = law_terms(law, s1, s2, z[5], z[6], p)
        if n_int < 2:
            c1_dot = 0.0
    return (v_dot, r_dot, psi_dot, x_dot, y_dot, c0_dot, c1_dot)


@jit_inline
def integrate_sample(
    table: NDArray[np.float64],
    ref_table: NDArray[np.float64],
    row: int,
    z: State,
    n_sub: int,
    h: float,
    delta_s: float,
    delta_b: float,
    noise: tuple[float, float, float, float],
    law: int,
    p: Params,
    n_int: int,
    lam1: float,
    lam2: float,
    u: float,
) -> State:
    """The plant (and a continuously integrated controller state) over one sample.

    ``n_sub`` classical RK4 steps of size ``h`` from the node ``row`` of the time tables, the
    rudders held (zero-order hold). The four stages share one call site, so that the inlined
    right-hand side is compiled once.
    """
    for j in range(n_sub):
        zs = z
        acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for stage in range(4):
            kst = _derivative(
                table,
                ref_table,
                row + 2 * j + _RK_HALF_STEPS[stage],
                zs,
                delta_s,
                delta_b,
                noise,
                law,
                p,
                n_int,
                lam1,
                lam2,
                u,
            )
            acc = _axpy(acc, _RK_WEIGHTS[stage], kst)
            if stage < 3:
                zs = _axpy(z, 0.5 * h * _RK_HALF_STEPS[stage + 1], kst)
        z = _axpy(z, h / 6.0, acc)
    return z


@jit_inline
def controller_step(
    law: int,
    p: Params,
    lam1: float,
    lam2: float,
    nominal: CoefficientTuple,
    u: float,
    v_m: float,
    r_m: float,
    psi_m: float,
    y_m: float,
    ref: ReferenceSample,
    c0: float,
    c1: float,
    delta_s: float,
    delta_b: float,
    max_s: float,
    max_b: float,
    rate_s: float,
    rate_b: float,
    ts: float,
    singular_tol: float,
    cos_prev: float,
) -> tuple[bool, float, float, float, float, float, float, float]:
    """One controller sample: surfaces, singularity check, reaching law, equivalent control,
    rudder saturation and rate limit (shared by the simulation loop and
    :class:`auvsmc.interfaces.realtime.RealTimeController`).

    Parameters are the measured ``v, r, psi, y``, the reference tuple, the controller state
    ``c0, c1``, the previously applied rudders, the rudder limits, ``Ts``, the singularity
    tolerance and the sign of ``cos psi_m`` at the previous sample.

    Returns
    -------
    (ok, s1, s2, delta_s, delta_b, c0', c1', cos_psi_m)
        ``ok`` is false when B_n is singular: ``|cos psi_m| < singular_tol``, or ``cos psi_m``
        changed sign since the previous sample (the heading crossed +-pi/2 in between); the
        rudders are then NaN.
    """
    s1, s2, y_dot = sliding_variables(v_m, r_m, psi_m, y_m, ref, lam1, lam2, u)
    cos_m = math.cos(psi_m)
    if not abs(cos_m) >= singular_tol or cos_m * cos_prev < 0.0:
        return False, s1, s2, math.nan, math.nan, 0.0, 0.0, cos_m
    reach1, reach2, rate0, rate1 = law_terms(law, s1, s2, c0, c1, p)
    cmd_s, cmd_b = control_from_reaching(
        v_m, r_m, psi_m, y_dot, ref, lam1, lam2, nominal, u, reach1, reach2
    )
    # Saturation, then rate limit from the previous (held) rudder angle.
    cmd_s = min(max(cmd_s, -max_s), max_s)
    cmd_b = min(max(cmd_b, -max_b), max_b)
    delta_s = min(max(cmd_s, delta_s - rate_s * ts), delta_s + rate_s * ts)
    delta_b = min(max(cmd_b, delta_b - rate_b * ts), delta_b + rate_b * ts)
    return True, s1, s2, delta_s, delta_b, rate0, rate1, cos_m


@jit
def closed_loop(
    law: int,
    law_params: NDArray[np.float64],
    state0: NDArray[np.float64],
    adapt_mode: int,
    lam: NDArray[np.float64],
    coef_nominal: NDArray[np.float64],
    u: float,
    table: NDArray[np.float64],
    ref_table: NDArray[np.float64],
    n_sub: int,
    noise: NDArray[np.float64],
    x0: NDArray[np.float64],
    ts: float,
    delta_max: NDArray[np.float64],
    rate_max: NDArray[np.float64],
    singular_tol: float,
    divergence_bound: float,
    out_x: NDArray[np.float64],
    out_s: NDArray[np.float64],
    out_delta: NDArray[np.float64],
    out_state: NDArray[np.float64],
    out_d: NDArray[np.float64],
) -> tuple[int, int]:
    """Run one closed-loop simulation; fill the ``out_*`` arrays row by row.

    Parameters
    ----------
    law, law_params, state0
        Reaching-law id, parameters (:data:`auvsmc.control.laws.N_PARAMS`, zero-padded) and initial
        controller state (at most :data:`auvsmc.control.laws.N_STATE` entries).
    adapt_mode
        :data:`~auvsmc.control.laws.ADAPT_EULER` or :data:`~auvsmc.control.laws.ADAPT_CONTINUOUS`.
    lam, coef_nominal, u
        Surface slopes, nominal plant coefficients (controller model) and surge speed.
    table, ref_table, n_sub
        Time tables of :func:`auvsmc.model.inputs.time_tables` (true-plant coefficients,
        disturbance and ocean current; reference) at every RK4 node, and RK4 steps per sample.
    noise
        Additive measurement noise on ``[v, r, psi, x_n, y]`` at every ``t_k``, shape (N+1, 5).
    x0, ts
        Initial state and controller sample time.
    delta_max, rate_max
        Rudder magnitude and rate limits per rudder (``inf``: none).
    singular_tol, divergence_bound
        ``|cos psi|`` below which the run stops as singular; state magnitude beyond which it
        stops as diverged.
    out_x, out_s, out_delta, out_state, out_d
        Outputs (N+1 rows): true state (5), sliding variables (2), applied rudders (2),
        controller state, disturbance accelerations ``[d_v, d_r]`` at ``t_k``.

    Returns
    -------
    (status, last)
        Status code (see :data:`STATUS_CODES`) and the index of the last complete sample.
    """
    n = out_x.shape[0]
    n_state = state0.shape[0]
    n_int = n_state if adapt_mode == ADAPT_CONTINUOUS else 0
    h = ts / n_sub
    per_step = 2 * n_sub
    p = (
        law_params[0],
        law_params[1],
        law_params[2],
        law_params[3],
        law_params[4],
        law_params[5],
        law_params[6],
        law_params[7],
        law_params[8],
        law_params[9],
        law_params[10],
        law_params[11],
    )
    nominal = (
        coef_nominal[0],
        coef_nominal[1],
        coef_nominal[2],
        coef_nominal[3],
        coef_nominal[4],
        coef_nominal[5],
        coef_nominal[6],
        coef_nominal[7],
    )
    lam1, lam2 = lam[0], lam[1]
    c0 = state0[0] if n_state > 0 else 0.0
    c1 = state0[1] if n_state > 1 else 0.0
    z = (x0[0], x0[1], x0[2], x0[3], x0[4], c0, c1)
    delta_s = delta_b = 0.0  # rudders at rest before t = 0, for the rate limiter
    cos_prev = 1.0 if math.cos(x0[2] + noise[0, 2]) >= 0.0 else -1.0

    for k in range(n):
        row = k * per_step
        out_x[k, 0] = z[0]
        out_x[k, 1] = z[1]
        out_x[k, 2] = z[2]
        out_x[k, 3] = z[3]
        out_x[k, 4] = z[4]
        if n_int > 0:
            c0, c1 = z[5], z[6]
        if n_state > 0:
            out_state[k, 0] = c0
        if n_state > 1:
            out_state[k, 1] = c1
        out_d[k, 0], out_d[k, 1] = disturbance_on_plant(
            table[row, TABLE_DIST],
            table[row, TABLE_DIST + 1],
            table[row, TABLE_DIST + 2],
            table[row, TABLE_DIST + 3],
            z[2],
        )

        # Controller: measured state, surfaces, reaching term, equivalent control.
        noise_k = (noise[k, 0], noise[k, 1], noise[k, 2], noise[k, 4])
        v_m = z[0] + noise_k[0]
        r_m = z[1] + noise_k[1]
        psi_m = z[2] + noise_k[2]
        y_m = z[4] + noise_k[3]
        ok, s1, s2, delta_s, delta_b, rate0, rate1, cos_prev = controller_step(
            law,
            p,
            lam1,
            lam2,
            nominal,
            u,
            v_m,
            r_m,
            psi_m,
            y_m,
            _reference(ref_table, row),
            c0,
            c1,
            delta_s,
            delta_b,
            delta_max[0],
            delta_max[1],
            rate_max[0],
            rate_max[1],
            ts,
            singular_tol,
            cos_prev,
        )
        out_s[k, 0] = s1
        out_s[k, 1] = s2
        if not ok:
            out_delta[k, 0] = math.nan
            out_delta[k, 1] = math.nan
            return STATUS_SINGULAR, k
        out_delta[k, 0] = delta_s
        out_delta[k, 1] = delta_b
        if k == n - 1:
            break
        if n_int == 0 and n_state > 0:
            c0 += ts * rate0
            if n_state > 1:
                c1 += ts * rate1

        z = integrate_sample(
            table,
            ref_table,
            row,
            z,
            n_sub,
            h,
            delta_s,
            delta_b,
            noise_k,
            law,
            p,
            n_int,
            lam1,
            lam2,
            u,
        )
        if not (
            abs(z[0]) <= divergence_bound
            and abs(z[1]) <= divergence_bound
            and abs(z[2]) <= divergence_bound
            and abs(z[3]) <= divergence_bound
            and abs(z[4]) <= divergence_bound
            and abs(z[5]) <= divergence_bound
            and abs(z[6]) <= divergence_bound
        ):
            # Keep the offending state one row past the last complete sample, for the message.
            out_x[k + 1, 0] = z[0]
            out_x[k + 1, 1] = z[1]
            out_x[k + 1, 2] = z[2]
            out_x[k + 1, 3] = z[3]
            out_x[k + 1, 4] = z[4]
            return STATUS_DIVERGED, k
    return STATUS_OK, n - 1
