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
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.control.laws import ADAPT_CONTINUOUS, LAW_NONE, NO_PARAMS, Params, law_terms
from auvsmc.control.surfaces import ReferenceSample, control_from_reaching, sliding_variables
from auvsmc.model.actuators import apply_rate_limit, command_to_input, saturate, servo_rate
from auvsmc.model.inputs import TABLE_COEF, TABLE_CURRENT, TABLE_DIST, disturbance_on_plant
from auvsmc.model.plant import CoefficientTuple, plant_derivative
from auvsmc.sim.kernel_inputs import (
    STATUS_CODES,
    STATUS_DIVERGED,
    STATUS_OK,
    STATUS_SINGULAR_COS,
    STATUS_SINGULAR_SIGN,
    LawInputs,
    LimitInputs,
    Outputs,
    PlantInputs,
    Servo,
    StageLaw,
    TimeInputs,
)

__all__ = [
    "STATUS_CODES",
    "STATUS_DIVERGED",
    "STATUS_OK",
    "STATUS_SINGULAR_COS",
    "STATUS_SINGULAR_SIGN",
    "LawInputs",
    "LimitInputs",
    "Outputs",
    "PlantInputs",
    "Servo",
    "StageLaw",
    "TimeInputs",
    "actuator_step",
    "closed_loop",
    "controller_step",
    "integrate_sample",
    "measure",
    "nominal_tuple",
    "params_tuple",
    "plant_only",
    "servo_model",
]


# Classical RK4: stage nodes (in half steps) and weights 6 b_i.
_RK_HALF_STEPS = (0, 1, 1, 2)
_RK_WEIGHTS = (1.0, 2.0, 2.0, 1.0)

# The integrated state is a 9-tuple (v, r, psi, x_n, y, c_0, c_1, delta_a_s, delta_a_b): the
# plant, the controller state and the servo positions. Every inner-loop function takes and
# returns plain numbers: numba keeps them in registers, whereas each array passed to a function
# costs two atomic reference-count operations per call.
State = tuple[float, float, float, float, float, float, float, float, float]
#: Measurement noise of one sample on ``[v, r, psi, x_n, y]``.
Noise = tuple[float, float, float, float, float]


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
        z[7] + a * k[7],
        z[8] + a * k[8],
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
def measure(x: Any, noise: Any) -> tuple[Any, Any, Any, Any]:
    """What the controller measures, ``(v_m, r_m, psi_m, y_m)``: the state plus its noise.

    The one measurement model (SPEC §4), used by the loop, by :func:`auvsmc.simulate` for its
    ``psi_m`` and ``y_m`` signals and by the Gymnasium environment. ``x`` and ``noise`` are
    indexed by the state layout ``[v, r, psi, x_n, y]`` (a longer integrated state is fine);
    their entries may be numbers (one sample) or arrays (one row of samples per channel).
    """
    return x[0] + noise[0], x[1] + noise[1], x[2] + noise[2], x[4] + noise[4]


@jit_inline
def plant_only() -> StageLaw:
    """The :class:`StageLaw` of a loop without a controller (the plant alone)."""
    return StageLaw(LAW_NONE, NO_PARAMS, 0, 0.0, 0.0)


@jit_inline
def servo_model(time_constant: NDArray[np.float64], max_rate: NDArray[np.float64]) -> Servo:
    """The :class:`Servo` of the rudders: a servo on each rudder whose ``time_constant > 0``."""
    return Servo(
        time_constant[0] > 0.0,
        time_constant[1] > 0.0,
        time_constant[0],
        time_constant[1],
        max_rate[0],
        max_rate[1],
    )


@jit_inline
def _derivative(
    table: NDArray[np.float64],
    ref_table: NDArray[np.float64],
    row: int,
    z: State,
    delta_s: float,
    delta_b: float,
    noise: Noise,
    law: StageLaw,
    servo: Servo,
    u: float,
) -> State:
    """Closed-loop right-hand side at the node time of ``table[row]``.

    ``delta_s, delta_b`` are held over the sample: the rudder itself for an ideal rudder, the
    servo input ``u_k`` for a rudder with a servo (the plant then sees the position z[7|8]).
    """
    rudder_s, rudder_b = delta_s, delta_b
    servo_s_dot = servo_b_dot = 0.0
    if servo.on_s:
        rudder_s = z[7]
        servo_s_dot = servo_rate(delta_s, z[7], servo.t_s, servo.rate_s)
    if servo.on_b:
        rudder_b = z[8]
        servo_b_dot = servo_rate(delta_b, z[8], servo.t_b, servo.rate_b)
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
        rudder_s,
        rudder_b,
        coef,
        u,
        d_v,
        d_r,
        table[row, TABLE_CURRENT],
        table[row, TABLE_CURRENT + 1],
    )
    c0_dot = c1_dot = 0.0
    if law.n_int > 0:
        # Continuous adaptation: the law's state moves with S of the stage state, measured with
        # the noise sample held since t_k.
        v_m, r_m, psi_m, y_m = measure(z, noise)
        s1, s2, _ = sliding_variables(
            v_m, r_m, psi_m, y_m, _reference(ref_table, row), law.lam1, law.lam2, u
        )
        _, _, c0_dot, c1_dot = law_terms(law.law, s1, s2, z[5], z[6], law.p)
        if law.n_int < 2:
            c1_dot = 0.0
    return (v_dot, r_dot, psi_dot, x_dot, y_dot, c0_dot, c1_dot, servo_s_dot, servo_b_dot)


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
    noise: Noise,
    law: StageLaw,
    servo: Servo,
    u: float,
) -> State:
    """The plant (with a continuously integrated controller state and the servos) over one
    sample.

    ``n_sub`` classical RK4 steps of size ``h`` from the node ``row`` of the time tables, the
    rudders (or the servo inputs) held (zero-order hold); ``noise`` is the sample's
    measurement noise on ``[v, r, psi, x_n, y]``, ``law`` what the stages need of the controller
    (:func:`plant_only` for none) and ``servo`` the rudders' servos. The four stages share one
    call site, so that the inlined right-hand side is compiled once.
    """
    for j in range(n_sub):
        zs = z
        acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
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
                servo,
                u,
            )
            acc = _axpy(acc, _RK_WEIGHTS[stage], kst)
            if stage < 3:
                zs = _axpy(z, 0.5 * h * _RK_HALF_STEPS[stage + 1], kst)
        z = _axpy(z, h / 6.0, acc)
    return z


@jit_inline
def controller_step(
    law: StageLaw,
    nominal: CoefficientTuple,
    u: float,
    measured: tuple[float, float, float, float],
    ref: ReferenceSample,
    c0: float,
    c1: float,
    singular_tol: float,
    cos_prev: float,
) -> tuple[int, float, float, float, float, float, float, float]:
    """One controller sample: surfaces, singularity check, reaching law, equivalent control
    (shared by the simulation loop, :class:`auvsmc.interfaces.realtime.RealTimeController` and
    the python-control system). The rudders' actuator model acts on the returned command
    (:func:`actuator_step`).

    Parameters are the law (:class:`StageLaw`), the controller's plant model ``nominal`` and
    ``u``, the measured ``(v, r, psi, y)`` (:func:`measure`), the reference tuple, the controller
    state ``c0, c1``, the singularity tolerance and ``cos psi_m`` at the previous sample.

    Returns
    -------
    (code, s1, s2, delta_c_s, delta_c_b, c0', c1', cos_psi_m)
        ``code`` is :data:`STATUS_OK`, or the reason why B_n is singular:
        :data:`STATUS_SINGULAR_COS` (``|cos psi_m| < singular_tol``) or
        :data:`STATUS_SINGULAR_SIGN` (``cos psi_m`` changed sign since the previous sample:
        the heading crossed +-pi/2 in between); the command is then NaN.
    """
    v_m, r_m, psi_m, y_m = measured
    s1, s2, y_dot = sliding_variables(v_m, r_m, psi_m, y_m, ref, law.lam1, law.lam2, u)
    cos_m = math.cos(psi_m)
    if not abs(cos_m) >= singular_tol:
        return STATUS_SINGULAR_COS, s1, s2, math.nan, math.nan, 0.0, 0.0, cos_m
    if cos_m * cos_prev < 0.0:
        return STATUS_SINGULAR_SIGN, s1, s2, math.nan, math.nan, 0.0, 0.0, cos_m
    reach1, reach2, rate0, rate1 = law_terms(law.law, s1, s2, c0, c1, law.p)
    cmd_s, cmd_b = control_from_reaching(
        v_m, r_m, psi_m, y_dot, ref, law.lam1, law.lam2, nominal, u, reach1, reach2
    )
    return STATUS_OK, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_m


@jit_inline
def _rudder_input(
    command: float, k: int, queue: NDArray[np.float64], rudder: int, limits: LimitInputs
) -> tuple[float, bool]:
    # Steps 1-4 of the chain: the quantised, dead-banded command goes into the delay line
    # (a ring buffer of queue.shape[0] > delay rows; a run's queue has a row per sample), and
    # the one of `delay` samples earlier (0 before the first arrives) is saturated.
    rows = queue.shape[0]
    queue[k % rows, rudder] = command_to_input(
        command, limits.quantum[rudder], limits.dead_band[rudder]
    )
    delay = limits.delay[rudder]
    delayed = queue[(k - delay) % rows, rudder] if k >= delay else 0.0
    return saturate(delayed, limits.delta_max[rudder]), not abs(delayed) <= limits.delta_max[rudder]


@jit_inline
def _one_rudder(
    command: float,
    k: int,
    queue: NDArray[np.float64],
    rudder: int,
    limits: LimitInputs,
    previous: float,
    position: float,
    ts: float,
) -> tuple[float, float, bool]:
    held, clipped = _rudder_input(command, k, queue, rudder, limits)
    tau, max_rate = limits.time_constant[rudder], limits.rate_max[rudder]
    if tau > 0.0:
        # A servo: it follows the held input; its rate clip binds now if |u - delta_a| / T is
        # beyond max_rate.
        return held, position, clipped or abs(held - position) > max_rate * tau
    applied = apply_rate_limit(held, previous, max_rate, ts)
    return applied, applied, clipped or applied != held


@jit_inline
def actuator_step(
    command: tuple[float, float],
    k: int,
    queue: NDArray[np.float64],
    limits: LimitInputs,
    previous: tuple[float, float],
    position: tuple[float, float],
    ts: float,
) -> tuple[float, float, float, float, bool, bool]:
    """The rudders' actuator model at controller sample ``k`` (SPEC §9), both rudders.

    Parameters
    ----------
    command
        The law's command ``(delta_c_s, delta_c_b)``.
    k, queue
        The sample index and the delay line (written at row ``k mod rows``).
    limits
        The actuator model.
    previous
        The ideal rudders' angles of the previous sample (where their rate limit starts).
    position
        The servo positions at ``t_k`` (read for a rudder with a servo only).
    ts
        The sample time.

    Returns
    -------
    (held_s, held_b, act_s, act_b, limited_s, limited_b)
        What is held over the sample (an ideal rudder's angle; a servo's input ``u_k``), the
        rudder positions at ``t_k``, and whether a limit acts on each rudder.
    """
    held_s, act_s, lim_s = _one_rudder(
        command[0], k, queue, 0, limits, previous[0], position[0], ts
    )
    held_b, act_b, lim_b = _one_rudder(
        command[1], k, queue, 1, limits, previous[1], position[1], ts
    )
    return held_s, held_b, act_s, act_b, lim_s, lim_b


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
    plant: PlantInputs,
    times: TimeInputs,
    limits: LimitInputs,
    out: Outputs,
) -> tuple[int, int]:
    """Run one closed-loop simulation; fill the arrays of ``out`` row by row.

    Parameters
    ----------
    law : LawInputs
        The controller: law id, parameters, initial state, adaptation mode, surface slopes.
    plant : PlantInputs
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
    n = x_out.shape[0]
    n_state = law.state0.shape[0]
    n_int = n_state if law.adapt_mode == ADAPT_CONTINUOUS else 0
    ts, n_sub, u = times.ts, times.n_sub, plant.u
    h = ts / n_sub
    per_step = 2 * n_sub
    stage_law = StageLaw(law.law, params_tuple(law.params), n_int, law.lam[0], law.lam[1])
    servo = servo_model(limits.time_constant, limits.rate_max)
    nominal = nominal_tuple(plant.coef_nominal)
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

        # Controller: measured state, surfaces, reaching term, equivalent control.
        noise_k = (noise[k, 0], noise[k, 1], noise[k, 2], noise[k, 3], noise[k, 4])
        code, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_prev = controller_step(
            stage_law,
            nominal,
            u,
            measure(z, noise_k),
            _reference(times.ref_table, row),
            c0,
            c1,
            limits.singular_tol,
            cos_prev,
        )
        out.s[k, 0] = s1
        out.s[k, 1] = s2
        if code != STATUS_OK:
            out.delta[k, 0] = out.delta[k, 1] = math.nan
            out.delta_act[k, 0] = z[7] if servo.on_s else math.nan
            out.delta_act[k, 1] = z[8] if servo.on_b else math.nan
            out.saturated[k, 0] = out.saturated[k, 1] = 0.0
            return code, k

        # Actuators: an ideal rudder holds its rate-limited angle; a servo holds its input and
        # its position z[7|8] is integrated below.
        delta_s, delta_b, act_s, act_b, lim_s, lim_b = actuator_step(
            (cmd_s, cmd_b), k, out.queue, limits, (delta_s, delta_b), (z[7], z[8]), ts
        )
        out.delta[k, 0] = cmd_s if servo.on_s else delta_s
        out.delta[k, 1] = cmd_b if servo.on_b else delta_b
        out.delta_act[k, 0] = act_s
        out.delta_act[k, 1] = act_b
        out.saturated[k, 0] = 1.0 if lim_s else 0.0
        out.saturated[k, 1] = 1.0 if lim_b else 0.0
        if k == n - 1:
            break
        if n_int == 0 and n_state > 0:
            c0 += ts * rate0
            if n_state > 1:
                c1 += ts * rate1

        z = integrate_sample(
            table, times.ref_table, row, z, n_sub, h, delta_s, delta_b, noise_k, stage_law, servo, u
        )
        if not (
            abs(z[0]) <= bound
            and abs(z[1]) <= bound
            and abs(z[2]) <= bound
            and abs(z[3]) <= bound
            and abs(z[4]) <= bound
            and abs(z[5]) <= bound
            and abs(z[6]) <= bound
            and abs(z[7]) <= bound
            and abs(z[8]) <= bound
        ):
            # Keep the offending state one row past the last complete sample, for the message.
            x_out[k + 1, 0] = z[0]
            x_out[k + 1, 1] = z[1]
            x_out[k + 1, 2] = z[2]
            x_out[k + 1, 3] = z[3]
            x_out[k + 1, 4] = z[4]
            return STATUS_DIVERGED, k
    return STATUS_OK, n - 1
