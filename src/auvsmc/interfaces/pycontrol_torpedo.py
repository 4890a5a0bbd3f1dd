"""python-control interfaces of the torpedo family (SPEC §11; needs ``auvsmc[control]``).

Owns :func:`torpedo_plant_system`, the family's 3-DOF plant as a continuous
``control.NonlinearIOSystem`` whose update function is the family's own compiled
:func:`~auvsmc.model.torpedo_dynamics.torpedo_derivative` with the scenario's preset, speed
(thrust) and current; :func:`straight_running`, the operating point the simulation starts
from; and :func:`torpedo_jacobian` / :func:`torpedo_linearization`, the system linearised there
(differences of the same compiled derivative), whose sway-yaw block is the design model
:func:`~auvsmc.model.torpedo_dynamics.sway_yaw_linear` (tested to 1e-9 without a current).
The systems match the simulation's plant; they have no controller or guidance
(:class:`~auvsmc.interfaces.realtime_heading.HeadingRealTimeController` is the controller
side, one sample at a time). Units are SI: s, m, rad, m/s.

The input is the rudder angle the plant sees (rad, the preset's sign convention: a positive
angle turns REMUS 100 to starboard, the NPS AUV II to port), i.e. a servo's position: the
scenario's servo and rudder chain are not part of the plant (the simulation integrates the
servo with it; give the system the position, or use an ideal rudder).

Examples
--------
>>> import control
>>> from auvsmc.model.torpedo_scenario import TorpedoScenario
>>> sys = torpedo_plant_system(TorpedoScenario(speed=1.5))
>>> sys.nstates, sys.ninputs, sys.noutputs
(6, 1, 6)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvsmc.control.controllers import controller
from auvsmc.errors import InputTypeError
from auvsmc.interfaces.pycontrol import _control
from auvsmc.model.torpedo_dynamics import torpedo_derivative
from auvsmc.model.torpedo_scenario import TorpedoScenario
from auvsmc.sim.torpedo_family import TORPEDO_SPEC
from auvsmc.sim.torpedo_inputs import loop_inputs

__all__ = [
    "straight_running",
    "torpedo_jacobian",
    "torpedo_linearization",
    "torpedo_plant_system",
]


def _plant(scenario: object) -> Any:
    if not isinstance(scenario, TorpedoScenario):
        raise InputTypeError(f"scenario: expected a TorpedoScenario, got {type(scenario).__name__}")
    # The loop's packing of the plant (preset at its speed, current, start); its controller
    # part is not used.
    return loop_inputs(scenario, controller("blc"))[3]


def torpedo_plant_system(scenario: TorpedoScenario, name: str = "torpedo") -> Any:
    """The torpedo AUV of ``scenario`` as a continuous ``control.NonlinearIOSystem``.

    States and outputs ``u, v, r, x_n, y_e, psi`` (m/s, m/s, rad/s, m, m, rad); input
    ``delta``, the rudder angle applied (rad, the preset's sign convention). The update
    function is :func:`~auvsmc.model.torpedo_dynamics.torpedo_derivative` with the
    scenario's coefficients (thrust balanced at its speed) and current, as the simulation's.

    Parameters
    ----------
    scenario : TorpedoScenario
        The vehicle (preset, speed) and current.
    name : str
        The system's name.

    Raises
    ------
    TypeError
        If ``scenario`` is not a TorpedoScenario.
    """
    control = _control()
    plant = _plant(scenario)
    coeffs, current = plant.coeffs, plant.current

    def update(
        t: float, x: NDArray[np.float64], u: NDArray[np.float64], params: Any
    ) -> NDArray[np.float64]:
        state = (float(x[0]), float(x[1]), float(x[2]), float(x[3]), float(x[4]), float(x[5]))
        return np.array(torpedo_derivative(state, float(u[0]), current, coeffs))

    states = list(TORPEDO_SPEC.states)
    return control.nlsys(
        update, None, states=states, inputs=list(TORPEDO_SPEC.inputs), outputs=states, name=name
    )


def straight_running(scenario: TorpedoScenario) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The simulation's start as an operating point ``(x0, u0)``: straight running at the
    scenario's speed through the water on ``start.psi`` from ``start.north, start.east``
    (over ground: the speed plus the current), the rudder at 0.

    ``u, v, r`` are at rest there (the thrust balances the drag); the position moves.
    """
    return np.array(_plant(scenario).x0, dtype=np.float64), np.zeros(1)


def torpedo_jacobian(
    scenario: TorpedoScenario,
    x: ArrayLike | None = None,
    delta: float = 0.0,
    step: float = 1e-5,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Jacobians ``(df/dx, df/ddelta)`` of the plant of ``scenario`` (the derivative of
    :func:`torpedo_plant_system`) at ``x`` (default :func:`straight_running`) and ``delta``.

    Central differences of the compiled derivative with one Richardson step,
    ``2 D(h/2) - D(h)``, ``h = step max(1, |z_i|)`` per variable: the cross-flow drag
    ``|w| w`` has a kink in its second derivative at ``w = 0`` (straight running), where a
    plain difference is off by ``O(h)``; this removes it, leaving ``O(h^2)``.

    Returns
    -------
    (A, B) : (ndarray (6, 6), ndarray (6, 1))
        In the units of the states (m/s, m/s, rad/s, m, m, rad) and of ``delta`` (rad).
    """
    plant = _plant(scenario)
    coeffs, current = plant.coeffs, plant.current
    x0 = np.array(plant.x0 if x is None else x, dtype=np.float64)
    z0 = np.append(x0, float(delta))

    def f(z: NDArray[np.float64]) -> NDArray[np.float64]:
        state = (float(z[0]), float(z[1]), float(z[2]), float(z[3]), float(z[4]), float(z[5]))
        return np.array(torpedo_derivative(state, float(z[6]), current, coeffs))

    def central(i: int, h: float) -> NDArray[np.float64]:
        e = np.zeros(7)
        e[i] = h
        return (f(z0 + e) - f(z0 - e)) / (2.0 * h)

    columns = []
    for i in range(7):
        h = step * max(1.0, abs(z0[i]))
        columns.append(2.0 * central(i, 0.5 * h) - central(i, h))
    jac = np.column_stack(columns)
    return jac[:, :6], jac[:, 6:]


def torpedo_linearization(scenario: TorpedoScenario, name: str = "torpedo_linear") -> Any:
    """:func:`torpedo_plant_system` linearised at :func:`straight_running`
    (:func:`torpedo_jacobian`), a ``control.StateSpace`` with the states as outputs.

    Without a current, its sway-yaw block (``v, r`` rows and columns, the ``delta`` column)
    is the design model :func:`~auvsmc.model.torpedo_dynamics.sway_yaw_linear` at the
    scenario's speed (tested to 1e-9), and its surge row is decoupled; with one, the current
    turning in the body frame couples ``psi`` into ``u, v`` and ``r`` into ``u, v``.
    """
    control = _control()
    a, b = torpedo_jacobian(scenario)
    states = list(TORPEDO_SPEC.states)
    return control.ss(
        a,
        b,
        np.eye(6),
        np.zeros((6, 1)),
        states=states,
        inputs=list(TORPEDO_SPEC.inputs),
        outputs=states,
        name=name,
    )
