"""A scenario packed for the compiled loop (SPEC §4): its time tables and arrays, built once.

Owns :class:`PackedScenario`, the only place besides the kernels that knows the layouts of
the arrays the loop reads (the time tables of :func:`auvsmc.model.inputs.time_tables`, the
parameter variation, the rudders' limits, the noise levels, the drag and the surge speed's
profile).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from auvsmc.model.inputs import SurgeProfile, time_tables
from auvsmc.model.parts import OceanCurrent
from auvsmc.model.plant import (
    NO_FOLD,
    STATE_NAMES,
    VARY_HYDRODYNAMIC,
    VARY_MATRICES,
    ThrusterFold,
    VariationTables,
)
from auvsmc.model.units import thruster_fold

if TYPE_CHECKING:
    from auvsmc.model.parts import ReferenceTerm
    from auvsmc.model.scenario import Scenario

__all__ = ["PackedScenario", "surge_terms"]


def surge_terms(profile: tuple[ReferenceTerm, ...]) -> NDArray[np.float64]:
    """The surge speed's profile as reference terms on channel 0, shape (n, 6) (SPEC §10c)."""
    return np.array([term.row(0) for term in profile], dtype=np.float64).reshape(-1, 6)


def _variation_tables(sc: Scenario, coef_nominal: NDArray[np.float64]) -> VariationTables:
    """The scenario's parameter variation as arrays (no sinusoid, no offset when it has none)."""
    if sc.variation is not None and sc.variation.target == "table1":
        base = sc.hydrodynamic_set.as_array()
        return VariationTables(VARY_HYDRODYNAMIC, base, *sc.variation.tables())
    if sc.variation:
        return VariationTables(VARY_MATRICES, coef_nominal, *sc.variation.tables())
    no_oscillator = np.full(8, -1, dtype=np.int64)
    empty = np.zeros(0)
    return VariationTables(
        VARY_MATRICES, coef_nominal, no_oscillator, np.zeros(8), np.zeros(8), empty, empty
    )


class PackedScenario:
    """A scenario as the arrays of the compiled loop (built once per scenario, read-only)."""

    def __init__(self, sc: Scenario) -> None:
        coeffs = sc.plant_coefficients
        self.coef_nominal = coeffs.as_array()
        self.u = float(sc.surge_speed)
        self.ts = float(sc.ts)
        self.n_sub = int(sc.n_sub)
        self.n_samples = sc.n_steps + 1
        self.ref_terms = sc.reference.terms()
        #: The surge speed's time profile u(t) - u as reference terms (none: constant u).
        self.u_terms = surge_terms(sc.surge_profile)
        #: Per input, the fold speed² of a thruster's column of B when the surge speed
        #: follows a profile (:func:`~auvsmc.model.plant.at_surge_speed`; a constant speed or
        #: two rudders: :data:`~auvsmc.model.plant.NO_FOLD`, the columns as they are).
        self.thruster_fold: ThrusterFold = (
            thruster_fold(sc.vehicle.thrusters, self.u) if sc.surge_profile else NO_FOLD
        )
        rows = [row for d in sc.disturbances for row in d.rows()]
        self.dist_terms = np.array(rows, dtype=np.float64).reshape(-1, 9)
        #: The variation of eq. (39) as :func:`~auvsmc.model.plant.effective_coefficients`
        #: reads it.
        self.variation_tables = _variation_tables(sc, self.coef_nominal)
        #: The ocean current's parameters (:meth:`OceanCurrent.as_array`; zero: none).
        self.current = (sc.current or OceanCurrent()).as_array()
        #: True-plant coefficients, disturbance and current (``table``) and the reference
        #: (``ref_table``) at every RK4 node (:func:`auvsmc.model.inputs.time_tables`).
        self.table, self.ref_table = time_tables(
            sc.n_steps,
            self.ts,
            self.n_sub,
            SurgeProfile(self.u, self.u_terms, self.thruster_fold),
            self.variation_tables,
            self.dist_terms,
            self.ref_terms,
            self.current,
        )
        #: The reference at every controller instant t_k, shape (N+1, 6).
        self.ref_grid = self.ref_table[:: 2 * self.n_sub]
        self.x0 = sc.initial_state.as_array()
        rudders = sc.rudders
        self.delta_max = np.array(rudders.max_angle, dtype=np.float64)
        self.rate_max = np.array(rudders.max_rate, dtype=np.float64)
        self.time_constant = np.array(rudders.time_constant, dtype=np.float64)
        self.delay = np.array(rudders.delay, dtype=np.int64)
        self.dead_band = np.array(rudders.dead_band, dtype=np.float64)
        self.quantum = np.array(rudders.quantum, dtype=np.float64)
        self.noise_std = np.zeros(5)
        noise = sc.noise
        for i, name in enumerate(STATE_NAMES):
            channel = getattr(noise, name) if noise is not None else None
            if channel is None:
                continue
            if channel.std is not None:
                self.noise_std[i] = channel.std
            else:
                mean_square = sc.reference_power[name]
                self.noise_std[i] = math.sqrt(mean_square / 10.0 ** (channel.snr_db / 10.0))
        self.singular_tol = float(sc.singular_tol)
        self.divergence_bound = float(sc.divergence_bound)
        #: The cross-flow drag (:meth:`CrossFlowDrag.packed`; None when off), solved
        #: through the mass matrix of the scenario's Table-1 set (Table 1 itself for
        #: matrices given directly); in SI the force carries its rho / 2 (SPEC §10b).
        force_scale = 0.5 * sc.vehicle.density if sc.vehicle.si else 1.0
        self.drag = sc.drag.packed(sc.hydrodynamic_set, force_scale)
        for array in vars(self).values():
            if isinstance(array, np.ndarray):
                array.setflags(write=False)
