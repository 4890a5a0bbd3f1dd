"""One sample of the plant: the RK4 integrator of the closed loop (SPEC §4) and the measurement.

:func:`integrate_sample` advances the plant, a continuously integrated controller state and
the rudder servos over one controller sample with the rudders held (zero-order hold), reading
the true-plant coefficients, disturbance and current from the time tables at every RK4 stage.
:func:`measure` is the one measurement model (state + noise). Both are shared by the
simulation loop (:mod:`auvsmc.sim.kernel`) and the adapters (:mod:`auvsmc.interfaces`).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit_inline
from auvsmc.control.laws import LAW_NONE, NO_PARAMS, law_terms
from auvsmc.control.surfaces import Measured, ReferenceSample, sliding_variables
from auvsmc.model.actuators import servo_rate
from auvsmc.model.drag import DragTuple, plant_drag
from auvsmc.model.inputs import (
    TABLE_COEF,
    TABLE_CURRENT,
    TABLE_DIST,
    TABLE_U,
    disturbance_on_plant,
)
from auvsmc.model.plant import PSI, CoefficientTuple, Forcing, R, V, Y, plant_derivative
from auvsmc.sim.kernel_inputs import SampleSetup, Servo, StageLaw

__all__ = [
    "NoiseSample",
    "SampleSetup",
    "StagePlant",
    "State",
    "axpy7",
    "integrate_sample",
    "measure",
    "plant_only",
    "reference_sample",
    "servo_model",
    "within_bound",
]


# Classical RK4: stage nodes (in half steps) and weights 6 b_i.
_RK_HALF_STEPS = (0, 1, 1, 2)
_RK_WEIGHTS = (1.0, 2.0, 2.0, 1.0)

# The integrated state is a 9-tuple (v, r, psi, x_n, y, c_0, c_1, delta_a_s, delta_a_b): the
# plant, the controller state and the servo positions; without a servo the RK4 integrates the
# first seven only (the servo entries stay 0), which keeps the ideal rudders' loop as fast as
# before the servo model. Every inner-loop function takes and returns plain numbers: numba
# keeps them in registers, whereas each array passed to a function costs two atomic
# reference-count operations per call.
State = tuple[float, float, float, float, float, float, float, float, float]
PlantState = tuple[float, float, float, float, float, float, float]
#: Measurement noise of one sample on ``[v, r, psi, x_n, y]`` (the scenario's ``[noise]`` part,
#: :class:`auvsmc.model.parts.Noise`, is its distribution).
NoiseSample = tuple[float, float, float, float, float]


@jit_inline
def axpy7(z: PlantState, a: float, k: PlantState) -> PlantState:
    """``z + a k`` of two 7-tuples (an RK4 stage of a 7-entry state)."""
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
def _axpy9(z: State, a: float, k: State) -> State:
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
def within_bound(z: State, bound: float) -> bool:
    """True if every entry of the integrated state is finite and within ``bound`` in magnitude
    (else the run stops as diverged)."""
    return (
        abs(z[0]) <= bound
        and abs(z[1]) <= bound
        and abs(z[2]) <= bound
        and abs(z[3]) <= bound
        and abs(z[4]) <= bound
        and abs(z[5]) <= bound
        and abs(z[6]) <= bound
        and abs(z[7]) <= bound
        and abs(z[8]) <= bound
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
def reference_sample(ref_table: NDArray[np.float64], row: int) -> ReferenceSample:
    """The reference ``(y_d, y_d', y_d'', psi_d, psi_d', psi_d'')`` of row ``row``."""
    return (
        ref_table[row, 0],
        ref_table[row, 1],
        ref_table[row, 2],
        ref_table[row, 3],
        ref_table[row, 4],
        ref_table[row, 5],
    )


@jit_inline
def measure(x: Any, noise: Any) -> Measured:
    """What the controller measures, ``(v_m, r_m, psi_m, y_m)``: the state plus its noise.

    The one measurement model (SPEC §4), used by the loop, by :func:`auvsmc.simulate` for its
    ``psi_m`` and ``y_m`` signals and by the Gymnasium environment. ``x`` and ``noise`` are
    indexed by the state layout ``[v, r, psi, x_n, y]`` (a longer integrated state is fine);
    their entries may be numbers (one sample) or arrays (one row of samples per channel).
    """
    return Measured(x[V] + noise[V], x[R] + noise[R], x[PSI] + noise[PSI], x[Y] + noise[Y])


@jit_inline
def plant_only() -> StageLaw:
    """The :class:`StageLaw` of a loop without a controller (the plant alone)."""
    return StageLaw(LAW_NONE, NO_PARAMS, 0, (0.0, 0.0))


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


class StagePlant(NamedTuple):
    """What an RK4 stage needs of the plant besides the time tables (which hold the surge
    speed u(t)): numbers only."""

    #: The packed drag (None: no drag, compiled to nothing).
    drag: DragTuple | None


@jit_inline
def _derivative(
    table: NDArray[np.float64],
    ref_table: NDArray[np.float64],
    row: int,
    z: Any,
    rudders: tuple[float, float],
    noise: NoiseSample,
    law: StageLaw,
    plant: StagePlant,
) -> PlantState:
    """Plant and controller-state right-hand side at the node time of ``table[row]`` (the time
    tables, ``ref_table`` the reference's), with the rudders ``(delta_s, delta_b)``, the surge
    speed of the time table (u(t), SPEC §10c) and the drag of ``plant`` (``z`` is the 7- or
    9-entry state)."""
    u = table[row, TABLE_U]
    coef = _coefficients(table, row)
    d_v, d_r = disturbance_on_plant(
        table[row, TABLE_DIST],
        table[row, TABLE_DIST + 1],
        table[row, TABLE_DIST + 2],
        table[row, TABLE_DIST + 3],
        z[2],
    )
    # The cross-flow drag of eqs. (1)-(2), solved through their mass matrix: an acceleration
    # on v' and r' beside the linear terms of (3)-(4). Without drag (plant.drag is None) this
    # compiles to nothing: the paper's runs stay bit-identical and as fast.
    on, dv_cf, dr_cf = plant_drag(z[0], z[1], plant.drag)
    if on:
        d_v += dv_cf
        d_r += dr_cf
    forcing = Forcing(d_v, d_r, table[row, TABLE_CURRENT], table[row, TABLE_CURRENT + 1])
    v_dot, r_dot, psi_dot, x_dot, y_dot = plant_derivative(
        z[0], z[1], z[2], rudders, coef, u, forcing
    )
    c0_dot = c1_dot = 0.0
    if law.n_int > 0:
        # Continuous adaptation: the law's state moves with S of the stage state, measured with
        # the noise sample held since t_k.
        s1, s2, _ = sliding_variables(
            measure(z, noise), reference_sample(ref_table, row), law.lam, u
        )
        _, _, c0_dot, c1_dot = law_terms(law.law, s1, s2, z[5], z[6], law.p)
        if law.n_int < 2:
            c1_dot = 0.0
    return (v_dot, r_dot, psi_dot, x_dot, y_dot, c0_dot, c1_dot)


@jit_inline
def _servo_positions(
    servo: Servo, z: State, held: tuple[float, float]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The rudder positions the plant sees and the servos' rates: with a servo the plant sees
    its position ``z[7|8]``, which follows the held input; without one, the held input."""
    held_s, held_b = held
    rudder_s, rudder_b = held_s, held_b
    servo_s_dot = servo_b_dot = 0.0
    if servo.on_s:
        rudder_s = z[7]
        servo_s_dot = servo_rate(held_s, z[7], servo.t_s, servo.rate_s)
    if servo.on_b:
        rudder_b = z[8]
        servo_b_dot = servo_rate(held_b, z[8], servo.t_b, servo.rate_b)
    return (rudder_s, rudder_b), (servo_s_dot, servo_b_dot)


@jit_inline
def integrate_sample(
    setup: SampleSetup,
    row: int,
    z: State,
    held: tuple[float, float],
    noise: NoiseSample,
    law: StageLaw,
) -> State:
    """The plant (with a continuously integrated controller state and the servos) over one
    sample.

    ``setup.times.n_sub`` classical RK4 steps of size ``setup.h`` from the node ``row`` of the time
    tables, the rudders (or the servo inputs) ``held`` (zero-order hold); ``noise`` is the
    sample's measurement noise on ``[v, r, psi, x_n, y]``, ``law`` what the stages need of the
    controller (:func:`plant_only` for none) and ``setup.servo`` the rudders' servos. In each
    loop the four stages share one call site, so that the inlined right-hand side is compiled
    once per loop.
    """
    n_sub, h = setup.times.n_sub, setup.h
    # The arrays leave their tuples once per sample and branch, and the stages get them apart
    # from the numbers they need (StagePlant): binding a tuple that holds arrays in every stage
    # costs reference counting, which kept the loop about 10 % slower.
    servo = setup.servo
    plant = StagePlant(setup.drag)
    if servo.on_s or servo.on_b:
        table, ref_table = setup.times.table, setup.times.ref_table
        for j in range(n_sub):
            zs = z
            acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for stage in range(4):
                rudders, rates = _servo_positions(servo, zs, held)
                d = _derivative(
                    table,
                    ref_table,
                    row + 2 * j + _RK_HALF_STEPS[stage],
                    zs,
                    rudders,
                    noise,
                    law,
                    plant,
                )
                kst = (d[0], d[1], d[2], d[3], d[4], d[5], d[6], rates[0], rates[1])
                acc = _axpy9(acc, _RK_WEIGHTS[stage], kst)
                if stage < 3:
                    zs = _axpy9(z, 0.5 * h * _RK_HALF_STEPS[stage + 1], kst)
            z = _axpy9(z, h / 6.0, acc)
        return z
    # Ideal rudders: the seven states of the plant and the controller only.
    y = (z[0], z[1], z[2], z[3], z[4], z[5], z[6])
    table, ref_table = setup.times.table, setup.times.ref_table
    for j in range(n_sub):
        ys = y
        acc7 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for stage in range(4):
            kst7 = _derivative(
                table, ref_table, row + 2 * j + _RK_HALF_STEPS[stage], ys, held, noise, law, plant
            )
            acc7 = axpy7(acc7, _RK_WEIGHTS[stage], kst7)
            if stage < 3:
                ys = axpy7(y, 0.5 * h * _RK_HALF_STEPS[stage + 1], kst7)
        y = axpy7(y, h / 6.0, acc7)
    return (y[0], y[1], y[2], y[3], y[4], y[5], y[6], z[7], z[8])
