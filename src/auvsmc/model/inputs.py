"""Time signals evaluated inside the simulation loop: desired outputs and disturbances.

Both are described by small tables of *terms* (one row a term) built by the scenario models;
:func:`time_tables` evaluates them (with the parameter variation) once per scenario at every
RK4 node time, and the compiled loop reads those tables. The layouts are fixed here and
nowhere else.

Reference term row ``[channel, kind, p0, p1, p2, p3]``, channel 0 = y_d, 1 = psi_d:

* ``REF_CONSTANT``: value p0.
* ``REF_SINUSOID``: ``p0 sin(p1 t + p2) + p3`` (amplitude, angular frequency, phase, offset).
* ``REF_SMOOTH_STEP``: a step of height p0 starting at p1 and rising over p2 with the quintic
  ``10 z^3 - 15 z^4 + 6 z^5`` (continuous value, first and second derivative).
* ``REF_SMOOTH_RAMP``: a ramp of slope p0 starting at p1 whose slope rises over p2 by the same
  quintic (the integral of the smooth step).

Disturbance term row ``[kind, entry, amplitude, t_on, t_off, omega, phase, w1, w2]``, active on
``t_on <= t < t_off``; the value ``w_i * shape(t)`` enters channel i of its entry point:

* kind ``DIST_STEP``: ``amplitude``; ``DIST_SINE``: ``amplitude sin(omega t + phase)``.
* entry ``ENTRY_ACCELERATION``: added to v', r' (eqs. (3)-(4));
  ``ENTRY_RUDDER``: added to delta_s, delta_b; ``ENTRY_OUTPUT``: added to y'', psi''.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.model.plant import VariationTables, effective_coefficients

__all__ = [
    "DIST_SINE",
    "DIST_STEP",
    "ENTRY_ACCELERATION",
    "ENTRY_OUTPUT",
    "ENTRY_RUDDER",
    "REF_CONSTANT",
    "REF_SINUSOID",
    "REF_SMOOTH_RAMP",
    "REF_SMOOTH_STEP",
    "TABLE_COEF",
    "TABLE_CURRENT",
    "TABLE_DIST",
    "TABLE_U",
    "TABLE_WIDTH",
    "SurgeProfile",
    "current_at",
    "disturbance_components",
    "disturbance_on_plant",
    "reference_at",
    "reference_mean_square",
    "time_tables",
]

REF_CONSTANT = 0
REF_SINUSOID = 1
REF_SMOOTH_STEP = 2
REF_SMOOTH_RAMP = 3

DIST_STEP = 0
DIST_SINE = 1

ENTRY_ACCELERATION = 0
ENTRY_RUDDER = 1
ENTRY_OUTPUT = 2


@jit_inline
def reference_at(t: float, terms: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Desired outputs and their first two derivatives at time ``t``.

    Parameters
    ----------
    t : float
        Time (normalized).
    terms : ndarray, shape (n, 6)
        Reference terms (layout in the module docstring).
    out : ndarray, shape (6,)
        Receives ``[y_d, y_d', y_d'', psi_d, psi_d', psi_d'']``.
    """
    for i in range(6):
        out[i] = 0.0
    for j in range(terms.shape[0]):
        base = 3 * int(terms[j, 0])
        kind = int(terms[j, 1])
        p0, p1, p2, p3 = terms[j, 2], terms[j, 3], terms[j, 4], terms[j, 5]
        if kind == REF_CONSTANT:
            out[base] += p0
        elif kind == REF_SINUSOID:
            arg = p1 * t + p2
            sn, cs = math.sin(arg), math.cos(arg)
            out[base] += p0 * sn + p3
            out[base + 1] += p0 * p1 * cs
            out[base + 2] -= p0 * p1 * p1 * sn
        else:
            # Smooth step / ramp: z in [0, 1] over the rise time p2.
            z = (t - p1) / p2
            if z <= 0.0:
                continue
            if kind == REF_SMOOTH_STEP:
                if z >= 1.0:
                    out[base] += p0
                else:
                    out[base] += p0 * z**3 * (10.0 - 15.0 * z + 6.0 * z * z)
                    out[base + 1] += p0 * 30.0 * z * z * (1.0 - z) ** 2 / p2
                    out[base + 2] += p0 * 60.0 * z * (1.0 - z) * (1.0 - 2.0 * z) / (p2 * p2)
            else:
                if z >= 1.0:
                    out[base] += p0 * (0.5 * p2 + (t - p1 - p2))
                    out[base + 1] += p0
                else:
                    out[base] += p0 * p2 * z**4 * (2.5 - 3.0 * z + z * z)
                    out[base + 1] += p0 * z**3 * (10.0 - 15.0 * z + 6.0 * z * z)
                    out[base + 2] += p0 * 30.0 * z * z * (1.0 - z) ** 2 / p2


@jit
def reference_mean_square(
    terms: NDArray[np.float64], ts: float, n_samples: int
) -> tuple[float, float]:
    """Mean squares of ``y_d`` and ``psi_d`` over the sample grid ``t_k = k ts`` (N+1 samples),
    the signal power of an SNR (SPEC §4)."""
    ref = np.empty(6)
    sum_y = sum_psi = 0.0
    for k in range(n_samples):
        reference_at(k * ts, terms, ref)
        sum_y += ref[0] * ref[0]
        sum_psi += ref[3] * ref[3]
    return sum_y / n_samples, sum_psi / n_samples


@jit_inline
def disturbance_components(
    t: float, terms: NDArray[np.float64], coef: NDArray[np.float64], u: float
) -> tuple[float, float, float, float]:
    """Disturbance at time ``t``: accelerations on ``[v', r']`` and the output-entry part.

    A rudder-entry disturbance ``d`` acts as ``u^2 B d`` (eqs. (3)-(4)). An output-entry
    disturbance ``[d_y, d_psi]`` on ``[y'', psi'']`` depends on the state: it acts as
    ``v' += d_y / cos(psi)``, ``r' += d_psi`` (from eqs. (16)-(17)), which
    :func:`disturbance_on_plant` applies.

    Parameters
    ----------
    t : float
        Time.
    terms : ndarray, shape (n, 9)
        Disturbance terms (layout in the module docstring).
    coef : ndarray, shape (8,)
        Plant coefficients at ``t``, for the rudder entry.
    u : float
        Surge speed.

    Returns
    -------
    (acc_v, acc_r, out_y, out_psi) : tuple of float
    """
    acc_v = acc_r = out_y = out_psi = 0.0
    for j in range(terms.shape[0]):
        if t < terms[j, 3] or t >= terms[j, 4]:
            continue
        if int(terms[j, 0]) == DIST_STEP:
            value = terms[j, 2]
        else:
            value = terms[j, 2] * math.sin(terms[j, 5] * t + terms[j, 6])
        d1 = terms[j, 7] * value
        d2 = terms[j, 8] * value
        entry = int(terms[j, 1])
        if entry == ENTRY_ACCELERATION:
            acc_v += d1
            acc_r += d2
        elif entry == ENTRY_RUDDER:
            acc_v += u * u * (coef[4] * d1 + coef[5] * d2)
            acc_r += u * u * (coef[6] * d1 + coef[7] * d2)
        else:
            out_y += d1
            out_psi += d2
    return acc_v, acc_r, out_y, out_psi


@jit_inline
def disturbance_on_plant(
    acc_v: float, acc_r: float, out_y: float, out_psi: float, psi: float
) -> tuple[float, float]:
    """``(d_v, d_r)`` added to ``v', r'`` from :func:`disturbance_components` at heading psi."""
    if out_y != 0.0:
        acc_v += out_y / math.cos(psi)
    return acc_v, acc_r + out_psi


@jit_inline
def current_at(t: float, current: NDArray[np.float64]) -> tuple[float, float]:
    """Ocean current ``(c_x, c_y)`` at ``t``: ``[x, y] + [a_x, a_y] sin(omega t + phase)``.

    ``current`` holds ``[x, y, a_x, a_y, omega, phase]``; ``omega = 0``: constant.
    """
    wave = math.sin(current[4] * t + current[5])
    return current[0] + current[2] * wave, current[1] + current[3] * wave


class SurgeProfile(NamedTuple):
    """The surge speed over time: ``u + Σ terms(t)`` (SPEC §10c)."""

    #: The constant part (the scenario's ``surge_speed``).
    u: float
    #: Reference terms on channel 0 (the layout of the module docstring), shape (n, 6).
    terms: NDArray[np.float64]
    #: Per input, a thruster's fold speed² ``u²`` (0 for a rudder): its column of B is moved
    #: to u(t) at every node (:func:`auvsmc.model.plant.at_surge_speed`).
    fold: tuple[float, float]


#: Columns of the plant time table: coefficients, disturbance components, ocean current and
#: the surge speed u(t) (SPEC §10c).
TABLE_COEF = 0
TABLE_DIST = 8
TABLE_CURRENT = 12
TABLE_U = 14
TABLE_WIDTH = 15


@jit
def time_tables(
    n_steps: int,
    ts: float,
    n_sub: int,
    speed: SurgeProfile,
    variation: VariationTables,
    dist_terms: NDArray[np.float64],
    ref_terms: NDArray[np.float64],
    current: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Every time-dependent input of the loop, evaluated at every RK4 node time.

    The surge speed is ``speed.u + Σ speed.terms(t)`` (:class:`SurgeProfile`; no terms: the
    constant ``u``, stored as it is); with terms, a thruster's column of B is moved to it.

    Row ``k (2 n_sub) + q`` holds time ``t_k + q h / 2`` (``h = Ts / n_sub``,
    ``q = 0 .. 2 n_sub - 1``); the last row holds ``t_N``. None of these inputs depends on the
    state, so the loop reads them instead of evaluating them at every stage of every run.

    Returns
    -------
    plant : ndarray, shape (2 n_sub N + 1, TABLE_WIDTH)
        The eight plant coefficients under variation
        (:func:`auvsmc.model.plant.effective_coefficients`), the four disturbance components
        (:func:`disturbance_components`), the ocean current (:func:`current_at`) and the surge
        speed.
    reference : ndarray, shape (2 n_sub N + 1, 6)
        The reference with its derivatives (:func:`reference_at`); kept apart because the
        loop reads it at the samples only (and at every node only for continuous adaptation).
    """
    per_step = 2 * n_sub
    half = 0.5 * ts / n_sub
    rows = n_steps * per_step + 1
    plant = np.empty((rows, TABLE_WIDTH))
    reference = np.empty((rows, 6))
    scratch = np.empty(variation.omega.shape[0] + 15)
    coef = np.empty(8)
    u, u_terms, fold = speed
    u_now = np.empty(6)
    profile = u_terms.shape[0] > 0
    for row in range(rows):
        k, q = divmod(row, per_step)
        t = k * ts + q * half
        effective_coefficients(t, variation, scratch, coef)
        reference_at(t, ref_terms, reference[row])
        u_t = u
        if profile:
            reference_at(t, u_terms, u_now)
            u_t = u + u_now[0]
            for j in range(2):  # a thruster's b_j / u² at this u (SPEC §10c), before the
                if fold[j] > 0.0:  # disturbance reads B
                    coef[4 + j] *= fold[j] / (u_t * u_t)
                    coef[6 + j] *= fold[j] / (u_t * u_t)
        plant[row, TABLE_U] = u_t
        d = disturbance_components(t, dist_terms, coef, u_t)
        for i in range(8):
            plant[row, TABLE_COEF + i] = coef[i]
        for i in range(4):
            plant[row, TABLE_DIST + i] = d[i]
        plant[row, TABLE_CURRENT], plant[row, TABLE_CURRENT + 1] = current_at(t, current)
    return plant, reference
