"""The compiled sample of :class:`~auvsmc.interfaces.realtime.RealTimeController` and what it
is given.

This module owns the controller's side of a real-time loop below the Python checks: the
layout of the controller's memory between samples (:data:`MEMORY` floats updated in place),
the inputs fixed between samples (:class:`StepInputs`, packed by :func:`step_inputs` from a
controller, its nominal model, the rudders' actuator model and the cross-flow drag), and
:func:`realtime_step`, which runs the simulation loop's own controller step and actuator
model (:func:`auvsmc.sim.kernel.controller_step`, :func:`auvsmc.sim.kernel.actuator_step`)
on one sample, the drag the controller models folded into the reference as the simulation
loop does it (:func:`auvsmc.sim.kernel.controller_reference`).
:mod:`auvsmc.interfaces.realtime` checks the caller's arguments and turns the step's status
codes into errors.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted, jit
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import LAW_NONE
from auvsmc.control.surfaces import Measured, NominalModel
from auvsmc.model.actuators import RudderLimits
from auvsmc.model.coefficients import (
    CoefficientSource,
    HydrodynamicCoefficients,
    PlantCoefficients,
    plant_coefficients,
)
from auvsmc.model.drag import DRAG_CONTROLLER, CrossFlowDrag, DragTuple
from auvsmc.sim.kernel import (
    STATUS_OK,
    LimitInputs,
    StageLaw,
    actuator_step,
    controller_reference,
    controller_step,
)

__all__ = [
    "MEMORY",
    "STATUS_NOT_FINITE",
    "StepArrays",
    "StepInputs",
    "realtime_step",
    "step_function",
    "step_inputs",
]

#: The step's answer when the command, the held rudders or the next controller state are not
#: finite (a code of the real-time controller only: the simulation reports divergence instead).
STATUS_NOT_FINITE = -1

# The memory of a controller between samples, one float array updated in place: the controller
# state (c0, c1), the held rudders, cos psi at the last sample (for the singularity check's sign
# test), the last sliding variables, the sample count (the delay line's row) and the last command.
C0, C1, HELD_S, HELD_B, COS_PREV, S1, S2, K, CMD_S, CMD_B = range(10)
#: Length of the memory array.
MEMORY = 10


class StepInputs(NamedTuple):
    """What the step needs of the controller: fixed between samples."""

    law: StageLaw
    nominal: NominalModel
    limits: LimitInputs
    #: The loop's sample time Ts (normalized time) and the controller's state count.
    ts: float
    n_state: int
    #: The packed drag the controller models (:meth:`CrossFlowDrag.packed`), or None when it
    #: models none: None compiles the step without any drag code.
    drag: DragTuple | None


class StepArrays(NamedTuple):
    """What the step reads and updates in place: the sample's inputs and the memory."""

    #: Measured ``v, r, psi, y`` (normalized, rad per normalized time, rad, normalized: the
    #: units of :data:`~auvsmc.model.plant.PAPER_SPEC`).
    measurement: NDArray[np.float64]
    #: ``y_d, y_d', y_d'', psi_d, psi_d', psi_d''`` (normalized and rad, with their first two
    #: derivatives in normalized time).
    ref: NDArray[np.float64]
    #: The controller's memory (:data:`MEMORY` floats).
    memory: NDArray[np.float64]
    #: The rudders' delay line, one row longer than the longest delay (rows x 2).
    queue: NDArray[np.float64]


def _controller_drag(
    drag: CrossFlowDrag | None,
    coefficients: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients,
) -> DragTuple | None:
    # Solved through the mass matrix of a HydrodynamicCoefficients set, else Table 1's, as a
    # scenario packs it. The controller has no plant, so a drag it does not model
    # ("unmodelled", or scale 0) is None here: the step is then the one without drag, compiled
    # once and bit-identical to it, instead of a second compilation that would skip the drag
    # at run time.
    return None if drag is None else modelled_drag(drag.packed(coefficients))


def modelled_drag(packed: DragTuple | None) -> DragTuple | None:
    """The packed drag as the controller sees it: None unless it models the drag."""
    if packed is None or packed[DRAG_CONTROLLER] == 0.0:
        return None
    return packed


def step_inputs(
    controller: SlidingModeController,
    ts: float,
    coefficients: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients,
    surge_speed: float,
    singular_tol: float,
    rudders: RudderLimits,
    drag: CrossFlowDrag | None,
) -> StepInputs:
    """The step's fixed inputs, from arguments already checked by the caller.

    Parameters
    ----------
    controller : SlidingModeController
        The controller (law id, parameters, surface slopes, state count).
    ts : float
        Sample time Ts (normalized time).
    coefficients : {"printed", "table1"} or PlantCoefficients or HydrodynamicCoefficients
        The controller's nominal model (:func:`auvsmc.plant_coefficients`); a
        :class:`HydrodynamicCoefficients` set also gives the drag's mass matrix ``M``.
    surge_speed : float
        Surge speed u (normalized speed unit, as in eqs. (3)-(4)).
    singular_tol : float
        The singularity tolerance on ``|cos psi|`` (1).
    rudders : RudderLimits
        The rudders' actuator model (rad, rad per normalized time, normalized time, samples).
    drag : CrossFlowDrag or None
        The cross-flow drag; it enters the equivalent control only if its ``controller`` is
        ``"nominal"`` (and its ``scale > 0``), as in the simulation.
    """
    nominal = NominalModel(plant_coefficients(coefficients).as_tuple(), float(surge_speed))
    law_id = LAW_NONE if controller.law_id is None else controller.law_id
    lam1, lam2 = controller.lam
    law = StageLaw(law_id, controller._params(), 0, (float(lam1), float(lam2)))
    limits = LimitInputs(
        np.array(rudders.max_angle, dtype=np.float64),
        np.array(rudders.max_rate, dtype=np.float64),
        float(singular_tol),
        math.inf,
        np.array(rudders.time_constant, dtype=np.float64),
        np.array(rudders.delay, dtype=np.int64),
        np.array(rudders.dead_band, dtype=np.float64),
        np.array(rudders.quantum, dtype=np.float64),
    )
    n_state = len(controller.state_names)
    return StepInputs(
        law, nominal, limits, float(ts), n_state, _controller_drag(drag, coefficients)
    )


@jit
def realtime_step(ctrl: StepInputs, arrays: StepArrays) -> int:
    """One sample: the controller step, then the rudders' actuator model; the memory and the
    delay line are updated in place only when the step succeeds.

    Parameters
    ----------
    ctrl : StepInputs
        The fixed inputs (:func:`step_inputs`).
    arrays : StepArrays
        The sample's measurement and reference, the memory and the delay line.

    Returns
    -------
    int
        :data:`~auvsmc.sim.kernel.STATUS_OK`, a singular code of
        :func:`~auvsmc.sim.kernel.controller_step`, or :data:`STATUS_NOT_FINITE`.
    """
    # The servo positions are the outside loop's, so only the held values of the actuator
    # model are used.
    law, nominal, limits, ts, n_state, drag = ctrl
    measurement, ref_array, memory, queue = arrays
    ref = (ref_array[0], ref_array[1], ref_array[2], ref_array[3], ref_array[4], ref_array[5])
    measured = Measured(measurement[0], measurement[1], measurement[2], measurement[3])
    code, s1, s2, cmd_s, cmd_b, rate0, rate1, cos_m = controller_step(
        law,
        nominal,
        measured,
        controller_reference(ref, measured, drag),
        (memory[C0], memory[C1]),
        limits.singular_tol,
        memory[COS_PREV],
    )
    memory[S1] = s1
    memory[S2] = s2
    if code != STATUS_OK:
        return code
    # The next controller state, checked with the command before anything is written: a step
    # that fails leaves the controller as it was (the delay line's row k is written again by
    # the next step, as k does not move).
    c0 = memory[C0] + ts * rate0 if n_state > 0 else memory[C0]
    c1 = memory[C1] + ts * rate1 if n_state > 1 else memory[C1]
    if not (
        math.isfinite(cmd_s) and math.isfinite(cmd_b) and math.isfinite(c0) and math.isfinite(c1)
    ):
        return STATUS_NOT_FINITE
    k = int(memory[K])
    held_s, held_b, _, _, _, _ = actuator_step(
        (cmd_s, cmd_b),
        k,
        queue,
        limits,
        (memory[HELD_S], memory[HELD_B]),
        (0.0, 0.0),
        ts,
    )
    if not (math.isfinite(held_s) and math.isfinite(held_b)):
        return STATUS_NOT_FINITE
    memory[HELD_S] = held_s
    memory[HELD_B] = held_b
    memory[CMD_S] = cmd_s
    memory[CMD_B] = cmd_b
    memory[K] = k + 1
    memory[COS_PREV] = cos_m
    memory[C0] = c0
    memory[C1] = c1
    return code


def step_function(controller: SlidingModeController) -> Any:
    """The compiled :func:`realtime_step`, or, for a plain-Python law (a plug-in that writes
    its own reach/rate), the same source run by the interpreter with that law."""
    if controller.has_own_law:
        return interpreted(realtime_step, law_terms=controller.plugin_law_terms)
    return realtime_step
