"""Sliding surfaces and equivalent control, shared by every controller (SPEC §2).

With the measured state and the desired outputs ``N_d = [y_d, psi_d]``:

* ``s1 = (y' - y_d') + lam1 e1``, ``s2 = (r - psi_d') + lam2 e2`` (eqs. (19)-(20)),
  with ``y' = u sin psi + v cos psi`` (eq. (7));
* ``N_r'' = [y_d'' - lam1 (y' - y_d'), psi_d'' - lam2 (r - psi_d')]`` (eq. (21));
* ``delta = B_n^-1 (N_r'' - A_n [v, r] + R(S))`` (eqs. (13), (23)), with ``A_n``, ``B_n`` of
  eq. (18) built from the *nominal* coefficients, so that on the exact nominal plant
  ``S' = R(S)``: every controller of auvsmc differs only in its reaching term ``R``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from auvsmc._jit import jit_inline
from auvsmc.model.plant import CoefficientTuple

__all__ = [
    "Measured",
    "NominalModel",
    "ReferenceSample",
    "control_from_reaching",
    "sliding_variables",
]

#: The desired outputs and their derivatives at one instant:
#: ``(y_d, y_d', y_d'', psi_d, psi_d', psi_d'')``.
ReferenceSample = tuple[float, float, float, float, float, float]


class Measured(NamedTuple):
    """What the controller measures at one sample (state plus noise, SPEC §4)."""

    #: Sway velocity, yaw rate, heading (rad) and cross-track position.
    v: float
    r: float
    psi: float
    y: float


class NominalModel(NamedTuple):
    """The plant model the controller inverts (eq. (18)): never the varied plant."""

    #: Nominal ``a11 .. b22``.
    coef: CoefficientTuple
    #: Surge speed u.
    u: float


@jit_inline
def sliding_variables(
    measured: Measured, ref: ReferenceSample, lam: tuple[float, float], u: float
) -> tuple[float, float, float]:
    """Sliding variables ``s1, s2`` of eqs. (19)-(20).

    Parameters
    ----------
    measured : Measured
        Measured sway velocity, yaw rate, heading (rad) and cross-track position.
    ref : tuple of 6 float
        ``(y_d, y_d', y_d'', psi_d, psi_d', psi_d'')``.
    lam : (float, float)
        Surface slopes ``(lam1, lam2)`` (> 0).
    u : float
        Surge speed.

    Returns
    -------
    (s1, s2, y_dot) : tuple of float
        The sliding variables and the cross-track rate ``y' = u sin psi + v cos psi`` (eq. (7))
        used for ``s1``.
    """
    v, r, psi, y = measured
    lam1, lam2 = lam
    y_dot = u * math.sin(psi) + v * math.cos(psi)
    s1 = (y_dot - ref[1]) + lam1 * (y - ref[0])
    s2 = (r - ref[4]) + lam2 * (psi - ref[3])
    return s1, s2, y_dot


@jit_inline
def control_from_reaching(
    measured: Measured,
    y_dot: float,
    ref: ReferenceSample,
    lam: tuple[float, float],
    nominal: NominalModel,
    reach: tuple[float, float],
) -> tuple[float, float]:
    """Rudder angles ``delta = B_n^-1 (N_r'' - A_n [v, r] + R)`` (eqs. (13), (18), (21), (23)).

    Parameters
    ----------
    measured : Measured
        Measured sway velocity, yaw rate and heading (rad) (``y`` does not enter).
    y_dot : float
        ``u sin psi + v cos psi`` as returned by :func:`sliding_variables`.
    ref : tuple of 6 float
        Desired outputs and derivatives.
    lam : (float, float)
        Surface slopes.
    nominal : NominalModel
        Nominal ``a11 .. b22`` and the surge speed (the controller never sees the varied
        plant).
    reach : (float, float)
        Reaching term ``R(S)`` in acceleration space.

    Returns
    -------
    (delta_s, delta_b) : tuple of float
        Rudder angles (rad).

    Notes
    -----
    ``det B_n = u^4 cos(psi) (b11 b22 - b12 b21)``: the caller checks ``|cos psi|`` first.
    """
    v, r, psi, _ = measured
    lam1, lam2 = lam
    coef, u = nominal
    reach1, reach2 = reach
    sn, cs = math.sin(psi), math.cos(psi)
    uu = u * u
    # N_r'' (21)
    nr1 = ref[2] - lam1 * (y_dot - ref[1])
    nr2 = ref[5] - lam2 * (r - ref[4])
    # A_n [v, r] (18)
    an1 = (coef[0] * u * cs - r * sn) * v + (u * cs + coef[1] * u * cs) * r
    an2 = coef[2] * u * v + coef[3] * u * r
    w1 = nr1 - an1 + reach1
    w2 = nr2 - an2 + reach2
    # B_n^-1 w, B_n = [[b11 u^2 c, b12 u^2 c], [b21 u^2, b22 u^2]] (18)
    b11, b12 = coef[4] * uu * cs, coef[5] * uu * cs
    b21, b22 = coef[6] * uu, coef[7] * uu
    det = b11 * b22 - b12 * b21
    return (b22 * w1 - b12 * w2) / det, (-b21 * w1 + b11 * w2) / det
