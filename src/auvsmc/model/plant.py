"""The plant: horizontal-plane AUV dynamics (SPEC §1, paper eqs. (3)-(7)) and parameter variation.

State ``x = [v, r, psi, x_n, y]``: sway velocity, yaw rate, heading (rad), along-track and
cross-track position; input ``delta = [delta_s, delta_b]``: stern and bow rudder (rad); surge
speed ``u`` constant. All quantities are normalized (time in vehicle lengths travelled).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit_inline
from auvsmc.model.coefficients import CoefficientTuple, matrices_from_hydrodynamic
from auvsmc.model.spec import ModelSpec, register_spec

__all__ = [
    "NO_FOLD",
    "NO_FORCING",
    "PAPER_SPEC",
    "PSI",
    "STATE_NAMES",
    "VARY_HYDRODYNAMIC",
    "VARY_MATRICES",
    "X_N",
    "CoefficientTuple",
    "Forcing",
    "R",
    "ThrusterFold",
    "V",
    "VariationTables",
    "Y",
    "at_surge_speed",
    "effective_coefficients",
    "plant_derivative",
]


#: A float64 array (the variation's nominal values, amplitudes, offsets, frequencies, phases).
FloatArray = NDArray[np.float64]

#: The paper's model (SPEC §1) as a vehicle family: its names, units, labels and checks.
PAPER_SPEC = register_spec(
    ModelSpec(
        family="paper",
        title="the paper's normalized sway-yaw model with stern and bow rudders (eqs. (3)-(7))",
        states=("v", "r", "psi", "x_n", "y"),
        inputs=("delta_s", "delta_b"),
        input_keys=("s", "b"),
        outputs=("y", "psi"),
        surfaces=("s_1", "s_2"),
        disturbances=("d_v", "d_r"),
        units={
            "t": "normalized",
            "v": "normalized",
            "r": "rad/t",
            "psi": "rad",
            "x_n": "normalized",
            "y": "normalized",
            "s_1": "normalized",
            "s_2": "rad/t",
            "delta_s": "rad",
            "delta_b": "rad",
            "d_v": "normalized",
            "d_r": "rad/t²",
        },
        labels={
            "psi": "ψ (rad)",
            "y": "y (normalized)",
            "delta_b": "δ_b (rad)",
            "delta_s": "δ_s (rad)",
            "s_1": "$s_1$ (normalized)",
            "s_2": "$s_2$ (rad per unit time)",
            "x_n": "x_n (normalized)",
        },
        symbols={"y": "y", "psi": "ψ", "delta_s": "δs", "delta_b": "δb"},
        descriptions={
            "t": "time (vehicle lengths travelled)",
            "v": "sway velocity v",
            "r": "yaw rate r",
            "psi": "heading ψ",
            "x_n": "along-track position x_n",
            "y": "cross-track position y",
            "y_m": "measured cross-track position y_m",
            "psi_m": "measured heading ψ_m",
            "y_d": "desired cross-track position y_d",
            "psi_d": "desired heading ψ_d",
            "e_y": "cross-track error e_y",
            "e_psi": "heading error e_ψ",
            "s_1": "sliding variable s_1",
            "s_2": "sliding variable s_2",
            "delta_s": "stern rudder command δs",
            "delta_b": "bow rudder command δb",
            "d_v": "disturbance on v'",
            "d_r": "disturbance on r'",
            "delta_s_act": "stern rudder position δs (applied)",
            "delta_b_act": "bow rudder position δb (applied)",
            "saturated_s": "stern rudder at a limit (0/1)",
            "saturated_b": "bow rudder at a limit (0/1)",
        },
        titles={"delta_s": "Stern rudder δ_s", "delta_b": "Bow rudder δ_b"},
        # SPEC §10b: an SI run (``[vehicle] units = "SI"``) in s, m, rad; prime -> SI factors.
        si_units={
            "t": "s",
            "v": "m/s",
            "r": "rad/s",
            "psi": "rad",
            "x_n": "m",
            "y": "m",
            "s_1": "m/s",
            "s_2": "rad/s",
            "delta_s": "rad",
            "delta_b": "rad",
            "d_v": "m/s²",
            "d_r": "rad/s²",
        },
        si_labels={
            "psi": "ψ (rad)",
            "y": "y (m)",
            "delta_b": "δ_b (rad)",
            "delta_s": "δ_s (rad)",
            "s_1": "$s_1$ (m/s)",
            "s_2": "$s_2$ (rad/s)",
            "x_n": "x_n (m)",
        },
        dimensions={
            "t": (1, -1),
            "v": (0, 1),
            "r": (-1, 1),
            "x_n": (1, 0),
            "y": (1, 0),
            "s_1": (0, 1),
            "s_2": (-1, 1),
            "d_v": (-1, 2),
            "d_r": (-2, 2),
        },
        path=("x_n", "y"),
        time_label="t (normalized)",
        divergence_bound=1e6,
        singular_checks=(
            "|cos psi_m| below the singularity tolerance: B_n of eq. (18) is not invertible",
            "cos psi_m changed sign since the previous sample (psi_m crossed +-pi/2)",
        ),
    )
)

#: Names of the plant state components, in order.
STATE_NAMES = PAPER_SPEC.states
#: Positions of the state components (the kernel's ``x[Y]``).
V, R, PSI, X_N, Y = (PAPER_SPEC.index(name) for name in STATE_NAMES)


class Forcing(NamedTuple):
    """What acts on the plant besides the rudders at one instant (SPEC §1)."""

    #: Disturbance accelerations added to v' and r'.
    d_v: float
    d_r: float
    #: Ocean current velocity in the earth frame, added to the kinematics (6)-(7).
    current_x: float
    current_y: float


#: No disturbance, no current.
NO_FORCING = Forcing(0.0, 0.0, 0.0, 0.0)

#: Variation applies to the eight matrix coefficients a_ij, b_ij.
VARY_MATRICES = 0
#: Variation applies to the fifteen Table-1 quantities; A and B are re-derived by eqs. (1)-(2).
VARY_HYDRODYNAMIC = 1


class VariationTables(NamedTuple):
    """The parameter variation of eq. (39) as arrays: what :func:`effective_coefficients`
    evaluates (built by :class:`auvsmc.model.scenario.PackedScenario`).

    Attributes
    ----------
    mode : int
        :data:`VARY_MATRICES` (``base`` holds a_ij, b_ij) or :data:`VARY_HYDRODYNAMIC`
        (``base`` holds the Table-1 quantities, re-derived through eqs. (1)-(2)).
    base : ndarray, shape (8,) or (15,)
        Nominal values.
    osc_index, amplitude, offset : ndarray, shape like ``base``
        Per-quantity oscillator (``-1``: no sinusoid), relative amplitude a/p and relative
        offset.
    omega, phase : ndarray, shape (n_osc,)
        Angular frequency (rad per time unit) and phase (rad) of each oscillator.
    """

    mode: int
    base: FloatArray
    osc_index: NDArray[np.int64]
    amplitude: FloatArray
    offset: FloatArray
    omega: FloatArray
    phase: FloatArray


@jit_inline
def plant_derivative(
    v: float,
    r: float,
    psi: float,
    rudders: tuple[float, float],
    coef: CoefficientTuple,
    u: float,
    forcing: Forcing,
) -> tuple[float, float, float, float, float]:
    """Right-hand side of eqs. (3)-(7), with additive accelerations and an ocean current.

    Parameters
    ----------
    v, r, psi : float
        Sway velocity, yaw rate and heading (rad); ``x_n`` and ``y`` do not enter.
    rudders : (float, float)
        Stern and bow rudder angles ``(delta_s, delta_b)`` (rad).
    coef : tuple of 8 float
        ``a11, a12, a21, a22, b11, b12, b21, b22`` at this instant.
    u : float
        Surge speed (normalized, 3 in the paper).
    forcing : Forcing
        Disturbance accelerations ``d_v, d_r`` added to v' and r' (SPEC §1) and the ocean
        current in the earth frame, added to the kinematics (6)-(7) (v and r are relative to
        the water, so the dynamics (3)-(4) do not see it).

    Returns
    -------
    tuple of float
        ``(v', r', psi', x_n', y')``.
    """
    delta_s, delta_b = rudders
    d_v, d_r, current_x, current_y = forcing
    uu = u * u
    v_dot = coef[0] * u * v + coef[1] * u * r + coef[4] * uu * delta_s + coef[5] * uu * delta_b
    r_dot = coef[2] * u * v + coef[3] * u * r + coef[6] * uu * delta_s + coef[7] * uu * delta_b
    sn, cs = math.sin(psi), math.cos(psi)
    return (v_dot + d_v, r_dot + d_r, r, u * cs - v * sn + current_x, u * sn + v * cs + current_y)


#: Per input, the fold speed squared ``U²`` of a thruster's column of B (SPEC §10c), 0 for a
#: rudder's: what :func:`at_surge_speed` needs to move the column to another surge speed.
ThrusterFold = tuple[float, float]

#: Two rudders (or a constant surge speed): nothing to move.
NO_FOLD: ThrusterFold = (0.0, 0.0)


@jit_inline
def at_surge_speed(coef: CoefficientTuple, fold: ThrusterFold, u: float) -> CoefficientTuple:
    """The coefficients with each thruster's column of B moved from its fold speed to ``u``.

    Eqs. (3)-(4) multiply B by ``u²``, which a rudder's force follows and a tunnel thruster's
    does not; a thruster's column is therefore stored over the square of the speed it was
    folded at, ``b_j / U²`` (:func:`auvsmc.model.units.fold_thrusters`). When the surge speed
    follows a profile, ``b_j / u²`` at the current ``u`` keeps ``u² (b_j / u²) = b_j``: the
    thruster's force stays independent of the speed (SPEC §10c).

    Parameters
    ----------
    coef : tuple of 8 float
        ``a11 .. b22`` with the thrusters' columns over ``U²``.
    fold : (float, float)
        ``U²`` for a thruster, 0 for a rudder (:data:`NO_FOLD`: the coefficients as they are).
    u : float
        The surge speed now (or an array of speeds, in the interpreted form).
    """
    fold_s, fold_b = fold
    if fold_s == 0.0 and fold_b == 0.0:
        return coef
    g_s = fold_s / (u * u) if fold_s > 0.0 else 1.0
    g_b = fold_b / (u * u) if fold_b > 0.0 else 1.0
    return (
        coef[0],
        coef[1],
        coef[2],
        coef[3],
        coef[4] * g_s,
        coef[5] * g_b,
        coef[6] * g_s,
        coef[7] * g_b,
    )


@jit_inline
def effective_coefficients(
    t: float,
    variation: VariationTables,
    work: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Plant coefficients at time ``t`` under the variation of eq. (39).

    Each varied quantity is ``p_j(t) = p_j (1 + offset_j + amplitude_j sin(omega t + phase))``
    (relative amplitude a/p and offset), its sinusoid being oscillator ``osc_index[j]``
    (``-1``: no sinusoid). Quantities sharing an oscillator share one ``sin`` evaluation.

    Parameters
    ----------
    t : float
        Time.
    variation : VariationTables
        The nominal values, the per-quantity oscillator, amplitude and offset, and the
        oscillators' frequencies and phases.
    work : ndarray, shape (>= n_osc + 15,)
        Scratch space.
    out : ndarray, shape (8,)
        Receives the eight matrix coefficients.
    """
    mode, base, osc_index, amplitude, offset, omega, phase = variation
    n_osc = omega.shape[0]
    for i in range(n_osc):
        work[i] = math.sin(omega[i] * t + phase[i])
    n = base.shape[0]
    target = out if mode == VARY_MATRICES else work[n_osc : n_osc + n]
    for j in range(n):
        factor = 1.0 + offset[j]
        if osc_index[j] >= 0:
            factor += amplitude[j] * work[osc_index[j]]
        target[j] = base[j] * factor
    if mode == VARY_HYDRODYNAMIC:
        matrices_from_hydrodynamic(target, out)
