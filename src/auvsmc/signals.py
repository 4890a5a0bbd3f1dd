"""Time signals evaluated inside the simulation loop: desired outputs and disturbances.

Both are described by small tables of *terms* (one row a term) built by the scenario models,
so that the compiled loop can evaluate any combination without Python callbacks. The layouts
are fixed here and nowhere else.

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

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit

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
    "disturbance_accelerations",
    "reference_at",
    "reference_grid",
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


@jit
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
def reference_grid(terms: NDArray[np.float64], ts: float, out: NDArray[np.float64]) -> None:
    """Evaluate :func:`reference_at` at ``t_k = k ts`` into ``out[k]`` (shape (N+1, 6))."""
    for k in range(out.shape[0]):
        reference_at(k * ts, terms, out[k])


@jit
def disturbance_accelerations(
    t: float,
    terms: NDArray[np.float64],
    psi: float,
    coef: NDArray[np.float64],
    u: float,
    out: NDArray[np.float64],
) -> None:
    """Total disturbance as accelerations added to ``[v', r']`` at time ``t``.

    A rudder-entry disturbance ``d`` acts as ``u^2 B d`` (eqs. (3)-(4)); an output-entry
    disturbance ``[d_y, d_psi]`` on ``[y'', psi'']`` acts as ``v' += d_y / cos(psi)``,
    ``r' += d_psi`` (from eqs. (16)-(17)).

    Parameters
    ----------
    t : float
        Time.
    terms : ndarray, shape (n, 9)
        Disturbance terms (layout in the module docstring).
    psi : float
        Heading (rad), for the output entry.
    coef : ndarray, shape (8,)
        Current plant coefficients, for the rudder entry.
    u : float
        Surge speed.
    out : ndarray, shape (2,)
        Receives ``[d_v, d_r]``.
    """
    out[0] = 0.0
    out[1] = 0.0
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
            out[0] += d1
            out[1] += d2
        elif entry == ENTRY_RUDDER:
            out[0] += u * u * (coef[4] * d1 + coef[5] * d2)
            out[1] += u * u * (coef[6] * d1 + coef[7] * d2)
        else:
            out[0] += d1 / math.cos(psi)
            out[1] += d2
