"""The closed-loop simulation kernel: sampled controller, zero-order hold, RK4 plant (SPEC §4-§5).

One function, :func:`closed_loop`, runs a whole simulation over preallocated arrays and
allocates nothing per step. It is compiled by numba for the built-in laws and run by the
interpreter (through :func:`auvsmc._jit.interpreted`) for laws written in plain Python: the
same source in both cases.

At each controller instant ``t_k = k Ts``:

1. log the true state ``x_k``; measure ``m_k = x_k + noise_k``;
2. compute ``S_k`` from ``m_k`` and the desired outputs; stop with status ``singular`` if
   ``|cos psi_m| < tol`` (B_n of eq. (18) is singular);
3. ``R_k = R(S_k, c_k)``; ``delta_k = B_n^-1 (N_r'' - A_n [v, r] + R_k)``, then rudder
   saturation and rate limit; ``delta_k`` is held on ``[t_k, t_k+1)``;
4. the controller state (e.g. Khat) moves by forward Euler, ``c_{k+1} = c_k + Ts c'(S_k)``,
   or, in continuous mode, is integrated with the plant from the stage states;
5. the plant is integrated over ``[t_k, t_k+1]`` by ``n_sub`` classical RK4 steps; parameter
   variation and disturbances are evaluated at every stage time. A non-finite state, or one
   beyond the divergence bound, stops the run with status ``diverged``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit
from auvsmc.laws import reaching_term, state_rate
from auvsmc.plant import effective_coefficients, plant_derivative
from auvsmc.signals import disturbance_accelerations, reference_at
from auvsmc.surfaces import control_from_reaching, sliding_variables

__all__ = ["ADAPT_CONTINUOUS", "ADAPT_EULER", "STATUS_CODES", "closed_loop"]

#: Controller state integrated by forward Euler at the sample time (SPEC §3 default).
ADAPT_EULER = 0
#: Controller state integrated with the plant, by RK4 at every stage.
ADAPT_CONTINUOUS = 1

STATUS_OK = 0
STATUS_SINGULAR = 1
STATUS_DIVERGED = 2
#: Status code of the kernel -> status name of the result.
STATUS_CODES = {STATUS_OK: "ok", STATUS_SINGULAR: "singular", STATUS_DIVERGED: "diverged"}


@jit
def _derivative(
    t: float,
    z: NDArray[np.float64],
    delta: NDArray[np.float64],
    noise_k: NDArray[np.float64],
    law: int,
    law_params: NDArray[np.float64],
    n_state: int,
    lam: NDArray[np.float64],
    u: float,
    var_mode: int,
    var_base: NDArray[np.float64],
    var_osc: NDArray[np.int64],
    var_amp: NDArray[np.float64],
    var_off: NDArray[np.float64],
    osc_omega: NDArray[np.float64],
    osc_phase: NDArray[np.float64],
    ref_terms: NDArray[np.float64],
    dist_terms: NDArray[np.float64],
    current: NDArray[np.float64],
    work: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    # work layout: [0:8] coefficients, [8:10] disturbance, [10:16] reference, [16:18] S,
    # [18:] scratch for the variation.
    coef = work[0:8]
    d_acc = work[8:10]
    effective_coefficients(t, var_mode, var_base, var_osc, var_amp, var_off,
                           osc_omega, osc_phase, work[18:], coef)
    disturbance_accelerations(t, dist_terms, z[2], coef, u, d_acc)
    plant_derivative(z, delta[0], delta[1], coef, u, d_acc, current, out)
    if n_state > 0:
        # Continuous adaptation: the law's state moves with S of the stage state, measured with
        # the noise sample held since t_k.
        ref = work[10:16]
        s = work[16:18]
        reference_at(t, ref_terms, ref)
        sliding_variables(z[0] + noise_k[0], z[1] + noise_k[1], z[2] + noise_k[2],
                          z[4] + noise_k[4], ref, lam, u, s)
        state_rate(law, s, z[5:], law_params, out[5:])


@jit
def closed_loop(
    law: int,
    law_params: NDArray[np.float64],
    state0: NDArray[np.float64],
    adapt_mode: int,
    lam: NDArray[np.float64],
    coef_nominal: NDArray[np.float64],
    u: float,
    var_mode: int,
    var_base: NDArray[np.float64],
    var_osc: NDArray[np.int64],
    var_amp: NDArray[np.float64],
    var_off: NDArray[np.float64],
    osc_omega: NDArray[np.float64],
    osc_phase: NDArray[np.float64],
    ref_terms: NDArray[np.float64],
    ref_grid: NDArray[np.float64],
    dist_terms: NDArray[np.float64],
    current: NDArray[np.float64],
    noise: NDArray[np.float64],
    x0: NDArray[np.float64],
    ts: float,
    n_sub: int,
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
        Reaching-law id, packed parameters and initial controller state (:mod:`auvsmc.laws`).
    adapt_mode
        :data:`ADAPT_EULER` or :data:`ADAPT_CONTINUOUS`.
    lam, coef_nominal, u
        Surface slopes, nominal plant coefficients (controller model) and surge speed.
    var_mode, var_base, var_osc, var_amp, var_off, osc_omega, osc_phase
        True-plant coefficients and their variation (:func:`auvsmc.plant.effective_coefficients`).
    ref_terms, ref_grid
        Reference terms, and the reference evaluated at every ``t_k`` (shape (N+1, 6)).
    dist_terms, current
        Disturbance terms (:mod:`auvsmc.signals`) and ocean current ``[c_x, c_y]``.
    noise
        Additive measurement noise on ``[v, r, psi, x_n, y]`` at every ``t_k``, shape (N+1, 5).
    x0, ts, n_sub
        Initial state, controller sample time and RK4 steps per sample.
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
    nz = 5 + n_int
    h = ts / n_sub
    z = np.empty(nz)
    z[:5] = x0
    state = np.empty(n_state)
    state[:] = state0
    if n_int > 0:
        z[5:] = state0
    k1 = np.empty(nz)
    k2 = np.empty(nz)
    k3 = np.empty(nz)
    k4 = np.empty(nz)
    zs = np.empty(nz)
    work = np.empty(18 + osc_omega.shape[0] + 15)
    s = np.empty(2)
    reach = np.empty(2)
    cmd = np.empty(2)
    delta = np.zeros(2)
    rate = np.empty(n_state)
    coef_k = np.empty(8)

    for k in range(n):
        t = k * ts
        for i in range(5):
            out_x[k, i] = z[i]
        if n_int > 0:
            state[:] = z[5:]
        for i in range(n_state):
            out_state[k, i] = state[i]
        # Disturbance at t_k, for the log.
        effective_coefficients(t, var_mode, var_base, var_osc, var_amp, var_off,
                               osc_omega, osc_phase, work[18:], coef_k)
        disturbance_accelerations(t, dist_terms, z[2], coef_k, u, out_d[k])

        # Controller: measured state, surfaces, reaching term, equivalent control.
        v_m = z[0] + noise[k, 0]
        r_m = z[1] + noise[k, 1]
        psi_m = z[2] + noise[k, 2]
        y_m = z[4] + noise[k, 4]
        ref = ref_grid[k]
        y_dot = sliding_variables(v_m, r_m, psi_m, y_m, ref, lam, u, s)
        out_s[k, 0] = s[0]
        out_s[k, 1] = s[1]
        if not abs(math.cos(psi_m)) >= singular_tol:
            out_delta[k, 0] = math.nan
            out_delta[k, 1] = math.nan
            return STATUS_SINGULAR, k
        reaching_term(law, s, state, law_params, reach)
        control_from_reaching(v_m, r_m, psi_m, y_dot, ref, lam, coef_nominal, u, reach, cmd)
        for i in range(2):
            d = min(max(cmd[i], -delta_max[i]), delta_max[i])
            step = rate_max[i] * ts
            delta[i] = min(max(d, delta[i] - step), delta[i] + step)
            out_delta[k, i] = delta[i]
        if k == n - 1:
            break
        if n_int == 0 and n_state > 0:
            state_rate(law, s, state, law_params, rate)
            for i in range(n_state):
                state[i] += ts * rate[i]

        # Plant: n_sub classical RK4 steps over [t_k, t_k+1].
        noise_k = noise[k]
        for j in range(n_sub):
            tj = t + j * h
            _derivative(tj, z, delta, noise_k, law, law_params, n_int, lam, u, var_mode,
                        var_base, var_osc, var_amp, var_off, osc_omega, osc_phase, ref_terms,
                        dist_terms, current, work, k1)
            for i in range(nz):
                zs[i] = z[i] + 0.5 * h * k1[i]
            _derivative(tj + 0.5 * h, zs, delta, noise_k, law, law_params, n_int, lam, u,
                        var_mode, var_base, var_osc, var_amp, var_off, osc_omega, osc_phase,
                        ref_terms, dist_terms, current, work, k2)
            for i in range(nz):
                zs[i] = z[i] + 0.5 * h * k2[i]
            _derivative(tj + 0.5 * h, zs, delta, noise_k, law, law_params, n_int, lam, u,
                        var_mode, var_base, var_osc, var_amp, var_off, osc_omega, osc_phase,
                        ref_terms, dist_terms, current, work, k3)
            for i in range(nz):
                zs[i] = z[i] + h * k3[i]
            _derivative(tj + h, zs, delta, noise_k, law, law_params, n_int, lam, u, var_mode,
                        var_base, var_osc, var_amp, var_off, osc_omega, osc_phase, ref_terms,
                        dist_terms, current, work, k4)
            for i in range(nz):
                z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        for i in range(nz):
            if not abs(z[i]) <= divergence_bound:
                # Keep the offending state one row past the last complete sample, for the message.
                for q in range(5):
                    out_x[k + 1, q] = z[q]
                return STATUS_DIVERGED, k
    return STATUS_OK, n - 1
