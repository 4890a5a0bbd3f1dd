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
from auvsmc.model.coefficients import CoefficientSource, PlantCoefficients, plant_coefficients
from auvsmc.model.plant import STATE_NAMES, CoefficientTuple, plant_derivative
from auvsmc.sim.kernel import STATUS_OK, StageLaw, controller_step

__all__ = ["closed_loop_system", "plant_jacobian", "plant_system"]

#: Inputs of the closed loop: the reference and its first two derivatives.
REFERENCE_INPUTS = ("y_d", "y_d_dot", "y_d_ddot", "psi_d", "psi_d_dot", "psi_d_ddot")


def _control() -> Any:
    try:
        import control
    except ImportError:  # pragma: no cover - depends on the installed extras
        raise ImportError(
            "auvsmc.interfaces.pycontrol needs python-control: pip install 'auvsmc[control]'"
        ) from None
    return control


def _coefficients(coefficients: CoefficientSource | PlantCoefficients) -> CoefficientTuple:
    plant = (
        coefficients
        if isinstance(coefficients, PlantCoefficients)
        else plant_coefficients(coefficients)
    )
    a = [float(c) for c in plant.as_array()]
    return (a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7])


def _vector(values: Any) -> NDArray[np.float64]:
    return np.fromiter(values, dtype=np.float64)


def plant_system(
    coefficients: CoefficientSource | PlantCoefficients = "printed",
    surge_speed: float = 3.0,
    name: str = "auv",
) -> Any:
    """The AUV of eqs. (3)-(7) as a continuous ``control.NonlinearIOSystem``.

    States ``v, r, psi, x_n, y``; inputs ``delta_s, delta_b``; outputs the states.

    Examples
    --------
    >>> import numpy as np, control
    >>> lin = control.linearize(plant_system(), np.zeros(5), np.zeros(2))
    >>> lin.A.shape, lin.B.shape
    ((5, 5), (5, 2))
    """
    control = _control()
    coef = _coefficients(coefficients)
    u = float(surge_speed)

    def update(
        t: float, x: NDArray[np.float64], delta: NDArray[np.float64], params: Any
    ) -> NDArray[np.float64]:
        return _vector(
            plant_derivative(x[0], x[1], x[2], delta[0], delta[1], coef, u, 0.0, 0.0, 0.0, 0.0)
        )

    return control.nlsys(
        update,
        None,
        states=list(STATE_NAMES),
        inputs=["delta_s", "delta_b"],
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


def closed_loop_system(
    controller: SlidingModeController,
    ts: float,
    coefficients: CoefficientSource | PlantCoefficients = "printed",
    surge_speed: float = 3.0,
    n_sub: int = 1,
    name: str = "closed_loop",
) -> Any:
    """The sampled closed loop on the nominal plant as a discrete-time ``nlsys`` (``dt = ts``).

    One step: the controller step of the simulation (zero-order hold), then ``n_sub`` RK4
    steps of the plant. States: the plant state, the controller state ``c0, c1``, the held
    rudders and the sign memory of the singularity check; inputs: the reference and its
    derivatives (:data:`REFERENCE_INPUTS`); outputs ``y, psi, delta_s, delta_b``. A singular
    step gives NaN rudders (and NaN states after it).
    """
    control = _control()
    if controller.adaptation_mode != ADAPT_EULER:
        raise ValueError(
            "controller.adaptation: the discrete system integrates the controller "
            "state by forward Euler at ts; use adaptation='euler'"
        )
    if not (math.isfinite(ts) and ts > 0) or n_sub < 1:
        raise ValueError(f"ts: must be > 0 and n_sub >= 1, got {ts!r} and {n_sub!r}")
    coef = _coefficients(coefficients)
    u = float(surge_speed)
    law = controller.law_id if controller.law_id is not None else LAW_NONE
    stage_law = StageLaw(law, controller._params(), 0, *controller.lam)
    n_state = len(controller.state_names)
    no_limits = (math.inf, math.inf, math.inf, math.inf)
    h = ts / n_sub

    def f(x: NDArray[np.float64], ds: float, db: float) -> NDArray[np.float64]:
        return _vector(plant_derivative(x[0], x[1], x[2], ds, db, coef, u, 0.0, 0.0, 0.0, 0.0))

    def update(
        t: float, z: NDArray[np.float64], ref: NDArray[np.float64], p: Any
    ) -> NDArray[np.float64]:
        x = z[:5]
        code, _, _, ds, db, rate0, rate1, cos_m = controller_step(
            stage_law,
            coef,
            u,
            (x[0], x[1], x[2], x[4]),
            tuple(ref),
            z[5],
            z[6],
            (z[7], z[8]),
            no_limits,
            ts,
            1e-3,
            z[9],
        )
        if code != STATUS_OK:
            return np.full(10, np.nan)
        for _ in range(n_sub):
            k1 = f(x, ds, db)
            k2 = f(x + 0.5 * h * k1, ds, db)
            k3 = f(x + 0.5 * h * k2, ds, db)
            k4 = f(x + h * k3, ds, db)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        c0 = z[5] + ts * rate0 if n_state > 0 else 0.0
        c1 = z[6] + ts * rate1 if n_state > 1 else 0.0
        return np.array([*x, c0, c1, ds, db, cos_m])

    def output(
        t: float, z: NDArray[np.float64], ref: NDArray[np.float64], p: Any
    ) -> NDArray[np.float64]:
        return np.array([z[4], z[2], z[7], z[8]])

    if controller.has_own_law:
        raise ValueError(
            "controller: the discrete system runs built-in laws only (this one "
            "writes its own reach/rate)"
        )
    return control.nlsys(
        update,
        output,
        dt=ts,
        name=name,
        inputs=list(REFERENCE_INPUTS),
        outputs=["y", "psi", "delta_s", "delta_b"],
        states=[*STATE_NAMES, "c0", "c1", "delta_s_held", "delta_b_held", "cos_psi_prev"],
    )
