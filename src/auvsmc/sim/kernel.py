"""The closed-loop simulation kernel: sampled controller, zero-order hold, RK4 plant (SPEC §4-§5).

One function, :func:`closed_loop`, runs a whole simulation over preallocated arrays and
allocates nothing per step. It is compiled by numba for the built-in laws and run by the
interpreter (through :func:`auvsmc._jit.interpreted`) for laws written in plain Python: the
same source in both cases.

At each controller instant ``t_k = k Ts``:

1. log the true state ``x_k``; measure ``m_k = x_k + noise_k``;
2. compute ``S_k`` from ``m_k`` and the desired outputs; stop as singular (B_n of eq. (18) is
   singular at ``cos psi = 0``) if ``|cos psi_m| < tol`` (:data:`STATUS_SINGULAR_COS`) or if
   ``cos psi_m`` changed sign since ``t_k-1`` (:data:`STATUS_SINGULAR_SIGN`);
3. ``R_k = R(S_k, c_k)``; ``delta_k = B_n^-1 (N_r'' - A_n [v, r] + R_k)``, then rudder
   saturation and rate limit; ``delta_k`` is held on ``[t_k, t_k+1)``;
4. the controller state (e.g. Khat) moves by forward Euler, ``c_{k+1} = c_k + Ts c'(S_k)``,
   or, in continuous mode, is integrated with the plant from the stage states;
5. the plant is integrated over ``[t_k, t_k+1]`` by ``n_sub`` classical RK4 steps; parameter
   variation and disturbances enter at every stage time (read from the scenario's time tables,
   :func:`auvsmc.model.inputs.time_tables`, evaluated once per scenario). A non-finite state, or one
   beyond the divergence bound, stops the run with :data:`STATUS_DIVERGED`.

The inputs come in five named structures, defined with the stop codes in
:mod:`auvsmc.sim.kernel_inputs`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.control.laws import ADAPT_CONTINUOUS, Params, law_terms
from auvsmc.control.surfaces import (
    Measured,
    NominalModel,
    ReferenceSample,
    control_from_reaching,
    sliding_variables,
)
from auvsmc.model.actuators import apply_rate_limit, saturate
from auvsmc.model.drag import DragTuple, controller_drag
from auvsmc.model.inputs import TABLE_DIST, TABLE_U, disturbance_on_plant
from auvsmc.model.plant import CoefficientTuple, at_surge_speed
from auvsmc.sim import kernel_inputs
from auvsmc.sim.kernel_inputs import (
    STATUS_CODES,  # noqa: F401 (re-exported: __all__ += kernel_inputs.__all__)
    STATUS_DIVERGED,
    STATUS_OK,
    STATUS_SINGULAR_COS,
    STATUS_SINGULAR_SIGN,
    LawInputs,
    LimitInputs,
    NominalInputs,
    Outputs,
    SampleSetup,
    Servo,  # noqa: F401 (re-exported)
    StageLaw,
    TimeInputs,
)
from auvsmc.sim.rudders import actuator_step
from auvsmc.sim.sample_step import (
    integrate_sample,
    measure,
    plant_only,
    reference_sample,
    servo_model,
    within_bound,
)

__all__ = [
    "actuator_step",
    "closed_loop",
    "controller_reference",
    "controller_step",
    "integrate_sample",
    "measure",
    "nominal_tuple",
    "params_tuple",
    "plant_only",
    "servo_model",
    "with_nominal_drag",
]
# The inputs and stop codes stay public here too (the engine and the interfaces import them
# from the kernel).
__all__ += kernel_inputs.__all__


@jit_inline
def controller_step(
    law: StageLaw,
    nominal: NominalModel,
    measured: Measured,
    ref: ReferenceSample,
    state: tuple[float, float],
    singular_tol: float,
    cos_prev: float,
) -> tuple[int, float, float, float, float, float, float, float]:
    """One controller sample: surfaces, singularity check, reaching law, equivalent control
    (shared by the simulation loop, :class:`auvsmc.interfaces.realtime.RealTimeController` and
    the python-control system). The rudders' actuator model acts on the returned command
    (:func:`actuator_step`).

    Parameters are the law (:class:`StageLaw`), the controller's plant model, the measured
    ``(v, r, psi, y)`` (:func:`measure`), the reference tuple, the controller state
    ``(c0, c1)``, the singularity tolerance and ``cos psi_m`` at the previous sample.

    Returns
    -------
    (code, s1, s2, delta_c_s, delta_c_b, c0', c1', cos_psi_m)
        ``code`` is :data:`STATUS_OK`, or the reason why B_n is singular:
        :data:`STATUS_SINGULAR_COS` (``|cos psi_m| < singular_tol``) or
        :data:`STATUS_SINGULAR_SIGN` (``cos psi_m`` changed sign since the previous sample:
        the heading crossed +-pi/2 in between); the command is then NaN.
    """
    s1, s2, y_dot = sliding_variables(measured, ref, law.lam, nominal.u)
    cos_m = math.cos(measured.psi)
    if not abs(cos_m) >= singular_tol:
        return STATUS_SINGULAR_COS, s1, s2, math.nan, math.nan, 0.0, 0.0, cos_m
    if cos_m * cos_prev < 0.0:
        return STATUS_SINGULAR_SIGN, s1, s2, math.nan, math.nan, 0.0, 0.0, cos_m
    reach1, reach2, rate0, rate1 = law_terms(law.law, s1, s2, state[0], state[1], law.p)
    cmd_s, cmd_b = control_from_reaching(measured, y_dot, ref, law.lam, nominal, (reach1, reach2))
    return STATUS_OK, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_m


@jit_inline
def with_nominal_drag(
    ref: ReferenceSample, measured: Measured, dv: float, dr: float
) -> ReferenceSample:
    """The reference as a controller that models the drag sees it (SPEC §10a, option).

    With the drag ``D = [dv, dr] = M^-1 [Y_cf, N_cf]`` in the nominal model (on the measured
    ``v, r``, times the controller's multiplier: :func:`auvsmc.model.drag.controller_drag`),
    eq. (18) gains ``D_n = [dv cos psi, dr]`` (``y'' = v' cos psi + ...``, ``psi'' = r'``)
    and the equivalent control becomes ``B_n^-1 (N_r'' - A_n [v, r] - D_n + R)``. ``N_r''``
    of eq. (21) holds ``y_d''`` and ``psi_d''`` only there, so ``-D_n`` enters as a change of
    those two entries: the surfaces (which read neither) and :func:`controller_step` are
    unchanged.
    """
    return (ref[0], ref[1], ref[2] - dv * math.cos(measured.psi), ref[3], ref[4], ref[5] - dr)


@jit_inline
def controller_reference(
    ref: ReferenceSample, measured: Measured, drag: DragTuple | None
) -> ReferenceSample:
    """The reference :func:`controller_step` is given: ``ref`` itself, or, when the controller
    models the drag (:func:`auvsmc.model.drag.controller_drag`), :func:`with_nominal_drag` of
    it. Without drag (``None``) this compiles to ``ref``."""
    modelled, dv, dr = controller_drag(measured.v, measured.r, drag)
    if modelled:
        return with_nominal_drag(ref, measured, dv, dr)
    return ref


@jit_inline
def params_tuple(a: NDArray[np.float64]) -> Params:
    """The :data:`~auvsmc.control.laws.N_PARAMS` law parameters of an array, as a tuple."""
    return (a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])


@jit_inline
def nominal_tuple(a: NDArray[np.float64]) -> CoefficientTuple:
    """The eight plant coefficients ``a11 ... b22`` of an array, as a tuple."""
    return (a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7])


@jit
def closed_loop(
    law: LawInputs,
    plant: NominalInputs,
    times: TimeInputs,
    limits: LimitInputs,
    out: Outputs,
) -> tuple[int, int]:
    """Run one closed-loop simulation; fill the arrays of ``out`` row by row.

    Parameters
    ----------
    law : LawInputs
        The controller: law id, parameters, initial state, adaptation mode, surface slopes.
    plant : NominalInputs
        The controller's nominal plant model, the surge speed and the initial state.
    times : TimeInputs
        Time tables, measurement noise, sample time and RK4 steps per sample.
    limits : LimitInputs
        The rudders' actuator model, the singularity tolerance and the divergence bound.
    out : Outputs
        Arrays of N+1 rows, filled up to the last complete sample.

    Returns
    -------
    (status, last)
        Status code (see :data:`STATUS_CODES`) and the index of the last complete sample.
    """
    x_out, noise, table = out.x, times.noise, times.table
    drag = plant.drag
    n = x_out.shape[0]
    n_state = law.state0.shape[0]
    n_int = n_state if law.adapt_mode == ADAPT_CONTINUOUS else 0
    ts, n_sub = times.ts, times.n_sub
    h = ts / n_sub
    per_step = 2 * n_sub
    stage_law = StageLaw(law.law, params_tuple(law.params), n_int, (law.lam[0], law.lam[1]))
    servo = servo_model(limits.time_constant, limits.rate_max)
    setup = SampleSetup(times, h, servo, drag)
    plain = (
        not (servo.on_s or servo.on_b)
        and limits.delay[0] == 0
        and limits.delay[1] == 0
        and limits.quantum[0] == 0.0
        and limits.quantum[1] == 0.0
        and limits.dead_band[0] == 0.0
        and limits.dead_band[1] == 0.0
    )
    max_s, max_b = limits.delta_max[0], limits.delta_max[1]
    rate_s, rate_b = limits.rate_max[0], limits.rate_max[1]
    limited = not plain or min(max_s, max_b, rate_s, rate_b) < math.inf
    coef_nominal = nominal_tuple(plant.coef_nominal)
    bound = limits.divergence_bound
    x0 = plant.x0
    c0 = law.state0[0] if n_state > 0 else 0.0
    c1 = law.state0[1] if n_state > 1 else 0.0
    z = (x0[0], x0[1], x0[2], x0[3], x0[4], c0, c1, 0.0, 0.0)
    delta_s = delta_b = 0.0  # rudders at rest before t = 0, for the rate limiter
    cos_prev = 1.0 if math.cos(x0[2] + noise[0, 2]) >= 0.0 else -1.0

    for k in range(n):
        row = k * per_step
        x_out[k, 0] = z[0]
        x_out[k, 1] = z[1]
        x_out[k, 2] = z[2]
        x_out[k, 3] = z[3]
        x_out[k, 4] = z[4]
        if n_int > 0:
            c0, c1 = z[5], z[6]
        if n_state > 0:
            out.state[k, 0] = c0
        if n_state > 1:
            out.state[k, 1] = c1
        out.d[k, 0], out.d[k, 1] = disturbance_on_plant(
            table[row, TABLE_DIST],
            table[row, TABLE_DIST + 1],
            table[row, TABLE_DIST + 2],
            table[row, TABLE_DIST + 3],
            z[2],
        )

        # Controller: measured state, surfaces, reaching term, equivalent control; its model
        # at the measured surge speed u(t_k), a thruster's column moved to it (SPEC §10c).
        u_k = table[row, TABLE_U]
        nominal = NominalModel(at_surge_speed(coef_nominal, plant.thruster_fold, u_k), u_k)
        noise_k = (noise[k, 0], noise[k, 1], noise[k, 2], noise[k, 3], noise[k, 4])
        measured = measure(z, noise_k)
        ref_k = controller_reference(reference_sample(times.ref_table, row), measured, drag)
        code, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_prev = controller_step(
            stage_law,
            nominal,
            measured,
            ref_k,
            (c0, c1),
            limits.singular_tol,
            cos_prev,
        )
        out.s[k, 0] = s1
        out.s[k, 1] = s2
        if code != STATUS_OK:
            out.held[k, 0] = out.held[k, 1] = math.nan
            if not plain:
                out.delta_act[k, 0] = z[7] if servo.on_s else math.nan
                out.delta_act[k, 1] = z[8] if servo.on_b else math.nan
            if limited:
                out.saturated[k, 0] = out.saturated[k, 1] = 0.0
            return code, k

        # Actuators: an ideal rudder holds its rate-limited angle; a servo holds its input and
        # its position z[7|8] is integrated below.
        if plain:
            # Only saturation and rate limit (the paper's and every scenario before the servo
            # model): the same operations as actuator_step, without its delay line. A limit
            # acts exactly where the applied angle differs from the command.
            delta_s = apply_rate_limit(saturate(cmd_s, max_s), delta_s, rate_s, ts)
            delta_b = apply_rate_limit(saturate(cmd_b, max_b), delta_b, rate_b, ts)
            act_s, act_b = delta_s, delta_b
            lim_s, lim_b = delta_s != cmd_s, delta_b != cmd_b
        else:
            delta_s, delta_b, act_s, act_b, lim_s, lim_b = actuator_step(
                (cmd_s, cmd_b), k, out.queue, limits, (delta_s, delta_b), (z[7], z[8]), ts
            )
        out.held[k, 0] = cmd_s if servo.on_s else delta_s
        out.held[k, 1] = cmd_b if servo.on_b else delta_b
        # Logged only where they can differ from the rudders and from 0 (see Outputs).
        if not plain:
            out.delta_act[k, 0] = act_s
            out.delta_act[k, 1] = act_b
        if limited:
            out.saturated[k, 0] = 1.0 if lim_s else 0.0
            out.saturated[k, 1] = 1.0 if lim_b else 0.0
        if k == n - 1:
            break
        if n_int == 0 and n_state > 0:
            c0 += ts * rate0
            if n_state > 1:
                c1 += ts * rate1

        z = integrate_sample(setup, row, z, (delta_s, delta_b), noise_k, stage_law)
        if not within_bound(z, bound):
            # Keep the offending state one row past the last complete sample, for the message.
            x_out[k + 1, 0] = z[0]
            x_out[k + 1, 1] = z[1]
            x_out[k + 1, 2] = z[2]
            x_out[k + 1, 3] = z[3]
            x_out[k + 1, 4] = z[4]
            return STATUS_DIVERGED, k
    return STATUS_OK, n - 1
