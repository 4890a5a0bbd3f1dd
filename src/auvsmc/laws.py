"""Reaching laws ``R(S)`` in acceleration space (SPEC §3), compiled kernels.

Every law is a pair of functions with one signature:

* ``reach(s, state, p, out)``: the reaching term ``R = [R1, R2]`` for sliding variables ``s``,
  controller state ``state`` (e.g. the adaptive gains) and packed parameters ``p``;
* ``rate(s, state, p, out)``: the time derivative of ``state`` (nothing for static laws).

The loop calls them through :func:`reaching_term` and :func:`state_rate`, which dispatch on an
integer law id (a compiled loop cannot take functions as arguments and still be cached on
disk). The packed parameter layouts are built by the controller models in
:mod:`auvsmc.controllers`, the only place that knows them.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit

__all__ = [
    "LAW_ASMC",
    "LAW_BARTOSZEWICZ",
    "LAW_BLC",
    "asmc_rate",
    "asmc_reach",
    "bartoszewicz_reach",
    "blc_reach",
    "reaching_term",
    "sat",
    "sgn",
    "state_rate",
]

LAW_ASMC = 0
LAW_BLC = 1
LAW_BARTOSZEWICZ = 2


@jit
def sgn(z: float) -> float:
    """Sign function with ``sgn(0) = 0`` (SPEC §3)."""
    if z > 0.0:
        return 1.0
    if z < 0.0:
        return -1.0
    return 0.0


@jit
def sat(z: float) -> float:
    """Saturation of eq. (24): ``z`` for ``|z| <= 1``, ``sgn(z)`` otherwise."""
    if z > 1.0:
        return 1.0
    if z < -1.0:
        return -1.0
    return z


@jit
def _asmc_denominators(s: NDArray[np.float64], p: NDArray[np.float64]) -> tuple[float, float]:
    # p = [eps, omega, alpha1, alpha2, beta1, beta2, norm_mode]; norm_mode 0 = ||S||_2 (26),
    # 1 = the channel's own |s_i| (27)-(28).
    if p[6] == 0.0:
        n1 = n2 = math.sqrt(s[0] * s[0] + s[1] * s[1])
    else:
        n1, n2 = abs(s[0]), abs(s[1])
    return p[4] + math.exp(-p[2] * n1), p[5] + math.exp(-p[3] * n2)


@jit
def asmc_reach(
    s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Proposed adaptive reaching law, eqs. (26), (28).

    ``R_i = -Khat_i (s_i + eps) / (beta_i + exp(-alpha_i ||S||))``; ``state`` = Khat.
    No sign function: the equilibrium of ``S' = R(S)`` is ``S = -eps``.
    """
    den1, den2 = _asmc_denominators(s, p)
    out[0] = -state[0] * (s[0] + p[0]) / den1
    out[1] = -state[1] * (s[1] + p[0]) / den2


@jit
def asmc_rate(
    s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Adaptation law, eq. (29): ``Khat_i' = omega (s_i + eps)^2 / (beta_i + exp(-alpha_i ||S||))``.

    The rate is never negative, so Khat never decreases.
    """
    den1, den2 = _asmc_denominators(s, p)
    out[0] = p[1] * (s[0] + p[0]) ** 2 / den1
    out[1] = p[1] * (s[1] + p[0]) ** 2 / den2


@jit
def blc_reach(
    s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Boundary-layer law, eqs. (23)-(24): ``R_i = -k_i sat(s_i / Phi)``; p = [k1, k2, Phi]."""
    out[0] = -p[0] * sat(s[0] / p[2])
    out[1] = -p[1] * sat(s[1] / p[2])


@jit
def bartoszewicz_reach(
    s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Bartoszewicz (2015) law, eq. (37): ``R_i = -k1 s0 / (s0 + |s_i|) s_i - k2 sgn(s_i)``.

    p = [k1_1, k1_2, k2_1, k2_2, s0_1, s0_2] (per channel). ``|R_i| <= k1 s0 + k2``.
    """
    for i in range(2):
        k1, k2, s0 = p[i], p[2 + i], p[4 + i]
        out[i] = -k1 * s0 / (s0 + abs(s[i])) * s[i] - k2 * sgn(s[i])


@jit
def reaching_term(
    law: int, s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Dispatch ``reach`` of the law with id ``law`` (one of the ``LAW_*`` constants)."""
    if law == LAW_ASMC:
        asmc_reach(s, state, p, out)
    elif law == LAW_BLC:
        blc_reach(s, state, p, out)
    elif law == LAW_BARTOSZEWICZ:
        bartoszewicz_reach(s, state, p, out)
    else:
        out[0] = math.nan
        out[1] = math.nan


@jit
def state_rate(
    law: int, s: NDArray[np.float64], state: NDArray[np.float64], p: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Dispatch ``rate`` of the law with id ``law``; static laws have no state to move."""
    if law == LAW_ASMC:
        asmc_rate(s, state, p, out)
