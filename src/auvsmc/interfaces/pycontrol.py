"""python-control interfaces: the plant as a continuous ``nlsys``, the sampled closed loop as a
discrete-time ``nlsys`` (needs the optional extra ``auvsmc[control]``).

The update functions call auvsmc's own plant and controller step
(:func:`auvsmc.model.plant.plant_derivative`, :func:`auvsmc.sim.kernel.controller_step`), so the
systems behave exactly as the simulation does, and python-control's tools (linearisation,
simulation, interconnection) apply to them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import ADAPT_EULER, LAW_NONE
from auvsmc.control.surfaces import Measured, NominalModel
from auvsmc.errors import InputError, InputTypeError
from auvsmc.model.actuators import RudderLimits
from auvsmc.model.coefficients import (
    CoefficientSource,
    PlantCoefficients,
    plant_coefficients,
)
from auvsmc.model.drag import CrossFlowDrag, DragTuple, plant_drag
from auvsmc.model.inputs import TABLE_COEF, TABLE_U, TABLE_WIDTH
from auvsmc.model.plant import (
    NO_FORCING,
    PAPER_SPEC,
    PSI,
    STATE_NAMES,
    CoefficientTuple,
    Forcing,
    R,
    V,
    Y,
    plant_derivative,
)
from auvsmc.model.scenario import Scenario
from auvsmc.sim.kernel import (
    STATUS_OK,
    LimitInputs,
    SampleSetup,
    Servo,
    StageLaw,
    TimeInputs,
    actuator_step,
    controller_reference,
    controller_step,
    integrate_sample,
    plant_only,
    servo_model,
)

__all__ = ["LOOP_STATES", "closed_loop_system", "plant_jacobian", "plant_system"]

#: Inputs of the closed loop: the reference and its first two derivatives.
REFERENCE_INPUTS = tuple(
    f"{PAPER_SPEC.desired(o)}{d}" for o in PAPER_SPEC.outputs for d in ("", "_dot", "_ddot")
)


def _control() -> Any:
    try:
        import control
    except ImportError:  # pragma: no cover - depends on the installed extras
        raise ImportError(
            "auvsmc.interfaces.pycontrol needs python-control: pip install 'auvsmc[control]'"
        ) from None
    return control


def _coefficients(coefficients: CoefficientSource | PlantCoefficients) -> CoefficientTuple:
    return plant_coefficients(coefficients).as_tuple()


def _drag(
    drag: CrossFlowDrag | None, coefficients: CoefficientSource | PlantCoefficients
) -> DragTuple | None:
    """The packed drag, solved through the mass matrix of ``coefficients`` (as a scenario)."""
    return None if drag is None else drag.packed(coefficients)


def _plant_arguments(
    scenario: Scenario | None,
    coefficients: CoefficientSource | PlantCoefficients,
    surge_speed: float,
    drag: CrossFlowDrag | None,
) -> tuple[CoefficientTuple, float, DragTuple | None]:
    """The nominal coefficients, surge speed and packed drag of the arguments, or of
    ``scenario`` when one is given: in its units (SPEC §10b) and packed as it packs them."""
    if scenario is None:
        return _coefficients(coefficients), float(surge_speed), _drag(drag, coefficients)
    if not isinstance(scenario, Scenario):
        raise InputTypeError(f"scenario: expected a Scenario, got {type(scenario).__name__}")
    if scenario.surge_profile:
        # The systems are at one surge speed; u(t) would silently be its constant part.
        raise InputError(
            "scenario.surge_profile: python-control's systems are at a constant surge speed; "
            "give the scenario a constant surge_speed (or pass surge_speed=)"
        )
    coef = _coefficients(scenario.plant_coefficients)
    return coef, float(scenario.surge_speed), scenario.packed.drag


def _vector(values: Any) -> NDArray[np.float64]:
    return np.fromiter(values, dtype=np.float64)


def plant_system(
    coefficients: CoefficientSource | PlantCoefficients = "printed",
    surge_speed: float = 3.0,
    name: str = "auv",
    drag: CrossFlowDrag | None = None,
    scenario: Scenario | None = None,
) -> Any:
    """The AUV of eqs. (3)-(7) as a continuous ``control.NonlinearIOSystem``.

    States ``v, r, psi, x_n, y``; inputs ``delta_s, delta_b``; outputs the states. With
    ``drag``, the cross-flow drag of eqs. (1)-(2) (SPEC §10a) acts on ``v'`` and ``r'`` as in
    the simulation. With ``scenario``, its coefficients, surge speed and drag in its units
    (SPEC §10b) replace those three arguments.

    Examples
    --------
    >>> import numpy as np, control
    >>> lin = control.linearize(plant_system(), np.zeros(5), np.zeros(2))
    >>> lin.A.shape, lin.B.shape
    ((5, 5), (5, 2))
    """
    control = _control()
    coef, u, packed = _plant_arguments(scenario, coefficients, surge_speed, drag)

    def update(
        t: float, x: NDArray[np.float64], delta: NDArray[np.float64], params: Any
    ) -> NDArray[np.float64]:
        on, d_v, d_r = plant_drag(float(x[0]), float(x[1]), packed)
        forcing = Forcing(d_v, d_r, 0.0, 0.0) if on else NO_FORCING
        return _vector(plant_derivative(x[0], x[1], x[2], (delta[0], delta[1]), coef, u, forcing))

    return control.nlsys(
        update,
        None,
        states=list(STATE_NAMES),
        inputs=list(PAPER_SPEC.inputs),
        outputs=list(STATE_NAMES),
        name=name,
    )


def plant_jacobian(
    psi: float = 0.0,
    v: float = 0.0,
    r: float = 0.0,
    coefficients: CoefficientSource | PlantCoefficients = "printed",
    surge_speed: float = 3.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Analytic Jacobians ``(df/dx, df/ddelta)`` of eqs. (3)-(7) at ``(v, r, psi)``."""
    a11, a12, a21, a22, b11, b12, b21, b22 = _coefficients(coefficients)
    u = float(surge_speed)
    sn, cs = math.sin(psi), math.cos(psi)
    jx = np.array(
        [
            [a11 * u, a12 * u, 0.0, 0.0, 0.0],
            [a21 * u, a22 * u, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [-sn, 0.0, -u * sn - v * cs, 0.0, 0.0],
            [cs, 0.0, u * cs - v * sn, 0.0, 0.0],
        ]
    )
    ju = np.array(
        [[b11 * u * u, b12 * u * u], [b21 * u * u, b22 * u * u], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]
    )
    return jx, ju


def _nominal_tables(
    coef: CoefficientTuple, n_sub: int, u: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    # The time tables of one sample on the nominal plant (no variation, disturbance, current;
    # the constant surge speed u): the simulation's own RK4 sample step then integrates it.
    table = np.zeros((2 * n_sub + 1, TABLE_WIDTH))
    table[:, TABLE_COEF : TABLE_COEF + 8] = coef
    table[:, TABLE_U] = u
    return table, np.zeros((2 * n_sub + 1, 6))


def _limits(rudders: RudderLimits) -> LimitInputs:
    return LimitInputs(
        np.array(rudders.max_angle, dtype=np.float64),
        np.array(rudders.max_rate, dtype=np.float64),
        1e-3,
        math.inf,
        np.array(rudders.time_constant, dtype=np.float64),
        np.array(rudders.delay, dtype=np.int64),
        np.array(rudders.dead_band, dtype=np.float64),
        np.array(rudders.quantum, dtype=np.float64),
    )


#: States of the closed loop before its delay line (``queue_<row>_<rudder>`` entries follow).
LOOP_STATES = (
    *STATE_NAMES,
    "c0",
    "c1",
    *(f"{name}_held" for name in PAPER_SPEC.inputs),
    "cos_psi_prev",
    *PAPER_SPEC.positions,
    "sample",
)


def _check_discrete_loop(controller: SlidingModeController, ts: float, n_sub: int) -> None:
    # What the discrete closed loop can run: Euler adaptation at ts, a built-in law.
    if controller.adaptation_mode != ADAPT_EULER:
        raise InputError(
            "controller.adaptation: the discrete system integrates the controller "
            "state by forward Euler at ts; use adaptation='euler'"
        )
    if not (math.isfinite(ts) and ts > 0) or n_sub < 1:
        raise InputError(f"ts: must be > 0 and n_sub >= 1, got {ts!r} and {n_sub!r}")
    if controller.has_own_law:
        raise InputError(
            "controller: the discrete system runs built-in laws only (this one "
            "writes its own reach/rate)"
        )


#: The closed loop's measurement: the nominal plant's state, without noise.
_NO_NOISE = (0.0, 0.0, 0.0, 0.0, 0.0)


def _sample_setup(
    coef: CoefficientTuple,
    u: float,
    ts: float,
    n_sub: int,
    servo: Servo,
    drag: DragTuple | None,
) -> SampleSetup:
    # The simulation's sample step on the nominal plant: its time tables, no noise.
    table, ref_table = _nominal_tables(coef, n_sub, u)
    times = TimeInputs(table, ref_table, np.zeros((1, 5)), ts, n_sub)
    return SampleSetup(times, ts / n_sub, servo, drag)


def closed_loop_system(
    controller: SlidingModeController,
    ts: float,
    coefficients: CoefficientSource | PlantCoefficients = "printed",
    surge_speed: float = 3.0,
    n_sub: int = 1,
    name: str = "closed_loop",
    rudders: RudderLimits | None = None,
    drag: CrossFlowDrag | None = None,
    scenario: Scenario | None = None,
) -> Any:
    """The sampled closed loop on the nominal plant as a discrete-time ``nlsys`` (``dt = ts``).

    One step: the controller step of the simulation, the rudders' actuator model (SPEC §9,
    ``rudders``; default ideal), then the simulation's sample step (``n_sub`` RK4 steps of the
    plant and the servos, zero-order hold). States: :data:`LOOP_STATES` (the plant state, the
    controller state ``c0, c1``, the held rudders or servo inputs, the sign memory of the
    singularity check, the servo positions, the sample count) and the delay line; inputs: the
    reference and its derivatives (:data:`REFERENCE_INPUTS`); outputs ``y, psi, delta_s,
    delta_b`` (the held values) and ``delta_s_act, delta_b_act`` (the rudder positions). A
    singular step gives NaN (and NaN states after it). With ``drag`` the plant has the
    cross-flow drag of eqs. (1)-(2), and the controller models it if the drag says so (SPEC
    §10a), as in the simulation. With ``scenario``: its coefficients, surge speed, drag and
    rudders, in its units (SPEC §10b).
    """
    control = _control()
    _check_discrete_loop(controller, ts, n_sub)
    rudders = rudders or (scenario.rudders if scenario is not None else RudderLimits())
    coef, u, packed = _plant_arguments(scenario, coefficients, surge_speed, drag)
    law = controller.law_id if controller.law_id is not None else LAW_NONE
    lam1, lam2 = map(float, controller.lam)
    stage_law = StageLaw(law, controller._params(), 0, (lam1, lam2))
    n_state = len(controller.state_names)
    limits = _limits(rudders)
    servo = servo_model(limits.time_constant, limits.rate_max)
    setup = _sample_setup(coef, u, ts, n_sub, servo, packed)
    nominal = NominalModel(coef, u)
    rows = max(rudders.delay) + 1
    n_loop = len(LOOP_STATES)

    def update(
        t: float, z: NDArray[np.float64], ref: NDArray[np.float64], p: Any
    ) -> NDArray[np.float64]:
        measured = Measured(z[V], z[R], z[PSI], z[Y])
        r0, r1, r2, r3, r4, r5 = (float(value) for value in ref)
        reference = controller_reference((r0, r1, r2, r3, r4, r5), measured, packed)
        code, _, _, cmd_s, cmd_b, rate0, rate1, cos_m = controller_step(
            stage_law, nominal, measured, reference, (z[5], z[6]), 1e-3, z[9]
        )
        if code != STATUS_OK:
            return np.full(z.shape, np.nan)
        queue = z[n_loop:].reshape(rows, 2).copy()
        k = int(z[12])
        held_s, held_b, _, _, _, _ = actuator_step(
            (cmd_s, cmd_b), k, queue, limits, (z[7], z[8]), (z[10], z[11]), ts
        )
        start = (z[0], z[1], z[2], z[3], z[4], 0.0, 0.0, z[10], z[11])
        x = integrate_sample(setup, 0, start, (held_s, held_b), _NO_NOISE, plant_only())
        c0 = z[5] + ts * rate0 if n_state > 0 else 0.0
        c1 = z[6] + ts * rate1 if n_state > 1 else 0.0
        head = [*x[:5], c0, c1, held_s, held_b, cos_m, x[7], x[8], k + 1]
        return np.concatenate([head, queue.ravel()])

    def output(
        t: float, z: NDArray[np.float64], ref: NDArray[np.float64], p: Any
    ) -> NDArray[np.float64]:
        act_s = z[10] if servo.on_s else z[7]
        act_b = z[11] if servo.on_b else z[8]
        return np.array([z[4], z[2], z[7], z[8], act_s, act_b])

    queue_names = [f"queue_{row}_{rudder}" for row in range(rows) for rudder in "sb"]
    return control.nlsys(
        update,
        output,
        dt=ts,
        name=name,
        inputs=list(REFERENCE_INPUTS),
        outputs=[*PAPER_SPEC.outputs, *PAPER_SPEC.inputs, *PAPER_SPEC.positions],
        states=[*LOOP_STATES, *queue_names],
    )
