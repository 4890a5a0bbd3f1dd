"""Feasibility of a scenario's reference for its rudders, before anything runs.

On the reference itself (the desired state: ``psi = psi_d``, ``r = psi_d'``, the sway speed
``v`` that makes ``y' = y_d'`` by eq. (7)) the sliding variables are zero and every law's
reaching term vanishes, so the rudder angles the controller asks for are the equivalent
control of eqs. (18)-(21), ``delta_eq = B_n^-1 (N_d'' - A_n [v, r])`` with the *nominal*
model. :func:`reference_feasibility` evaluates it on the sample grid (the same
:func:`~auvsmc.control.surfaces.control_from_reaching` the laws use, interpreted on arrays)
and compares its largest angle and rate with ``[rudders] max_angle`` and ``max_rate``: a
reference that needs more than the rudders allow will saturate, whatever the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted
from auvsmc.control.surfaces import Measured, NominalModel, control_from_reaching
from auvsmc.model.inputs import TABLE_U, reference_at
from auvsmc.model.plant import PAPER_SPEC, at_surge_speed
from auvsmc.model.scenario import Scenario
from auvsmc.model.units import spec_view

__all__ = ["Demand", "actuators_modelled", "equivalent_control", "reference_feasibility"]

_RUDDERS = ("stern", "bow")


def actuators_modelled(scenario: Scenario | None) -> bool:
    """``True`` where the applied rudder may differ from the law's command: a finite
    ``max_angle`` or ``max_rate``, a servo, a delay, a dead band or a quantum (SPEC §9)."""
    if scenario is None:
        return False
    if not isinstance(scenario, Scenario):  # another family: its own actuator, always limited
        return True
    rudders = scenario.rudders
    limited = any(math.isfinite(x) for x in (*rudders.max_angle, *rudders.max_rate))
    return limited or not rudders.ideal


def equivalent_control(scenario: Scenario) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The equivalent control along the reference at ``t_k = k Ts``, ``k = 0 .. N``.

    Returns
    -------
    t : ndarray, shape (N+1,)
        Sample times (normalized).
    delta : ndarray, shape (N+1, 2)
        Stern and bow rudder angles (rad) that keep the nominal plant on the reference; NaN
        where ``|cos psi_d| < 1e-9`` (``B_n`` singular, eq. (18)).
    """
    n = scenario.n_steps + 1
    t = np.arange(n, dtype=np.float64) * scenario.ts
    terms = scenario.reference.terms()
    ref = np.empty((n, 6))
    row = np.empty(6)
    for k in range(n):  # the compiled function, called from Python: about 1 us a sample
        reference_at(float(t[k]), terms, row)
        ref[k] = row
    # The surge speed at each sample, as the loop reads it (u(t), SPEC §10c; the constant u
    # without a profile).
    u = scenario.packed.table[:: 2 * scenario.n_sub, TABLE_U][:n]
    psi, psi_dot = ref[:, 3], ref[:, 4]
    cos = np.cos(psi)
    singular = np.abs(cos) < 1e-9
    # y' = u sin psi + v cos psi = y_d' (eq. (7)) gives the sway speed on the reference.
    v = (ref[:, 1] - u * np.sin(psi)) / np.where(singular, 1.0, cos)
    # A thruster's column of B at each sample's u, as the loop's controller has it (SPEC §10c).
    coef = interpreted(at_surge_speed)(
        scenario.plant_coefficients.as_tuple(), scenario.packed.thruster_fold, u
    )
    # The laws' own function, on whole arrays: numpy's sin and cos for math's.
    on_arrays = interpreted(control_from_reaching, math=cast(Any, np))
    refs = tuple(ref[:, i] for i in range(6))
    # On the reference: r = psi_d', y' = y_d', no reaching term (the slopes then do not enter).
    # (whole signals where the compiled loop has numbers: the interpreted source takes both)
    measured = Measured(*cast(Any, (v, psi_dot, psi, ref[:, 0])))
    nominal = NominalModel(coef, cast(Any, u))
    d_s, d_b = on_arrays(measured, ref[:, 1], refs, (1.0, 1.0), nominal, (0.0, 0.0))
    delta = np.column_stack([d_s, d_b]).astype(np.float64)
    delta[singular] = np.nan
    return t, delta


@dataclass(frozen=True)
class Demand:
    """What the reference needs of one rudder, and what it is allowed (one finding)."""

    #: ``max_angle`` or ``max_rate``.
    field: str
    #: 0 (stern) or 1 (bow).
    rudder: int
    #: The largest magnitude the equivalent control needs (rad, or rad per normalized time).
    needed: float
    #: The rudders' limit.
    allowed: float
    #: When it is first needed (the scenario's time unit).
    t: float
    #: What the input is (``rudder`` or ``thruster``, SPEC §10c), its unit and the time unit.
    kind: str = "rudder"
    unit_of_input: str = "rad"
    time_unit: str = "t"

    def message(self) -> str:
        """One line: needed vs allowed, when, and the field to change."""
        base = self.unit_of_input
        unit = base if self.field == "max_angle" else f"{base}/{self.time_unit}"
        name = _RUDDERS[self.rudder]
        size = "angle" if self.kind == "rudder" else "force"
        what = size if self.field == "max_angle" else "rate"
        return (
            f"the reference needs a {name} {self.kind} {what} of {self.needed:.3g} {unit} at "
            f"t = {self.t:g} (equivalent control on the nominal model), more than "
            f"rudders.{self.field}.{self.rudder} = {self.allowed:g} {unit} allows: every law "
            f"will saturate there; raise rudders.{self.field}.{self.rudder} to at least "
            f"{self.needed:.3g} or soften the reference"
        )


def reference_feasibility(scenario: Scenario) -> list[Demand]:
    """The rudder angles and rates the reference needs beyond ``[rudders] max_angle`` and
    ``max_rate`` (an empty list: the equivalent control is within both everywhere).

    The rate is the change between two samples over ``Ts``, as an ideal rudder's per-sample
    limit reads ``max_rate``. Only the paper family's reference is a time function to check
    beforehand (another family's, e.g. a guidance law's, depends on the run): empty there.
    """
    if not isinstance(scenario, Scenario):
        return []
    rudders = scenario.rudders
    if not any(math.isfinite(x) for x in (*rudders.max_angle, *rudders.max_rate)):
        return []  # nothing to exceed: no need to evaluate anything
    t, delta = equivalent_control(scenario)
    rate = np.abs(np.diff(delta, axis=0)) / scenario.ts
    spec = spec_view(PAPER_SPEC, scenario.vehicle)
    time_unit = "s" if scenario.vehicle.si else "t"
    found = []
    for i in range(2):
        for field, values, times, limit in (
            ("max_angle", np.abs(delta[:, i]), t, rudders.max_angle[i]),
            ("max_rate", rate[:, i], t[1:], rudders.max_rate[i]),
        ):
            if not math.isfinite(limit) or values.size == 0:
                continue
            over = np.flatnonzero(values > limit * (1 + 1e-9))
            if over.size:
                peak = float(np.nanmax(values))
                kind, unit = scenario.vehicle.inputs[i], spec.unit(spec.inputs[i])
                when = float(times[over[0]])
                found.append(Demand(field, i, peak, float(limit), when, kind, unit, time_unit))
    return found
