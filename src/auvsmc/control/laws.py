"""Reaching laws ``R(S)`` in acceleration space (SPEC §3), compiled kernels.

Every law is a pure function of plain numbers, ``law(s1, s2, c0, c1, p)``, of the sliding
variables ``s1, s2``, the controller state ``c0, c1`` (e.g. the adaptive gains; 0 for static
laws) and the parameters ``p`` (a tuple of :data:`N_PARAMS` floats, zero-padded), returning the
reaching term ``(R1, R2)`` (static laws) or ``(R1, R2, c0', c1')`` with the state's rate.

Plain numbers, not arrays: numba keeps them in registers, whereas every array passed to a
function in the inner loop costs two atomic reference-count operations (measured: they made
the loop five times slower). The loop calls the laws through :func:`law_terms`, which
dispatches on an integer law id (a compiled loop that took functions as arguments could not
be cached on disk) and returns the reaching term and the state rate together. The parameter layouts
are named once, here (the ``*_`` position constants and :data:`PARAMETER_LAYOUT`): the laws
read ``p[BLC_PHI]``, and the controller models of :mod:`auvsmc.control.controllers` pack their
fields by the same names through :func:`pack_parameters`, so the two cannot drift apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit, jit_inline
from auvsmc.errors import InputError

__all__ = [
    "ADAPT_CONTINUOUS",
    "ADAPT_EULER",
    "LAW_ASMC",
    "LAW_BARTOSZEWICZ",
    "LAW_BLC",
    "LAW_CONSTANT_PROPORTIONAL",
    "LAW_CONSTANT_RATE",
    "LAW_EXPONENTIAL",
    "LAW_NONE",
    "LAW_POWER_RATE",
    "LAW_SUPER_TWISTING",
    "NO_PARAMS",
    "N_PARAMS",
    "N_STATE",
    "PARAMETER_LAYOUT",
    "Params",
    "asmc_law",
    "asmc_rate",
    "asmc_reach",
    "bartoszewicz_reach",
    "blc_reach",
    "constant_proportional_reach",
    "constant_rate_reach",
    "exponential_reach",
    "law_terms",
    "pack_parameters",
    "power_rate_reach",
    "sat",
    "sgn",
    "super_twisting_law",
]

#: Controller state integrated by forward Euler at the sample time (SPEC §3 default).
ADAPT_EULER = 0
#: Controller state integrated with the plant, by RK4 at every stage.
ADAPT_CONTINUOUS = 1

LAW_ASMC = 0
LAW_BLC = 1
LAW_BARTOSZEWICZ = 2
LAW_CONSTANT_RATE = 3
LAW_CONSTANT_PROPORTIONAL = 4
LAW_POWER_RATE = 5
LAW_EXPONENTIAL = 6
LAW_SUPER_TWISTING = 7
#: No compiled law: a plain-Python plug-in (rebound in the interpreted loop), or no controller
#: at all (the plant alone, e.g. the Gymnasium environment); ``law_terms`` gives NaN.
LAW_NONE = -1

#: Length of every law's parameter tuple (zero-padded).
N_PARAMS = 12
#: Most controller-state entries a law can have (one per channel).
N_STATE = 2

Params = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
#: The parameters of no law (all zero), for a loop without a controller.
NO_PARAMS: Params = (0.0,) * N_PARAMS  # type: ignore[assignment]

# Parameter positions, one block per law (the index into ``p``). Numba freezes these module
# globals as compile-time constants, so a named position costs nothing in the loop.
ASMC_EPS, ASMC_OMEGA, ASMC_ALPHA_1, ASMC_ALPHA_2, ASMC_BETA_1, ASMC_BETA_2 = 0, 1, 2, 3, 4, 5
ASMC_NORM_MODE, ASMC_SIGMA, ASMC_DEAD_ZONE, ASMC_K_MAX = 6, 7, 8, 9
BLC_K_1, BLC_K_2, BLC_PHI = 0, 1, 2
BART_K1_1, BART_K1_2, BART_K2_1, BART_K2_2, BART_S0_1, BART_S0_2 = 0, 1, 2, 3, 4, 5
CR_K_1, CR_K_2 = 0, 1
CP_K_1, CP_K_2, CP_Q_1, CP_Q_2 = 0, 1, 2, 3
PR_K_1, PR_K_2, PR_A = 0, 1, 2
EXP_K_1, EXP_K_2, EXP_DELTA0, EXP_ALPHA, EXP_Q = 0, 1, 2, 3, 4
ST_K1_1, ST_K1_2, ST_K2_1, ST_K2_2 = 0, 1, 2, 3

#: Law id -> parameter name -> position in ``p``: the one layout table, read by
#: :func:`pack_parameters` (the controllers) and built from the constants the laws index with.
PARAMETER_LAYOUT: Mapping[int, Mapping[str, int]] = {
    LAW_ASMC: {
        "eps": ASMC_EPS,
        "omega": ASMC_OMEGA,
        "alpha_1": ASMC_ALPHA_1,
        "alpha_2": ASMC_ALPHA_2,
        "beta_1": ASMC_BETA_1,
        "beta_2": ASMC_BETA_2,
        "norm_mode": ASMC_NORM_MODE,
        "sigma": ASMC_SIGMA,
        "dead_zone": ASMC_DEAD_ZONE,
        "k_max": ASMC_K_MAX,
    },
    LAW_BLC: {"k_1": BLC_K_1, "k_2": BLC_K_2, "phi": BLC_PHI},
    LAW_BARTOSZEWICZ: {
        "k1_1": BART_K1_1,
        "k1_2": BART_K1_2,
        "k2_1": BART_K2_1,
        "k2_2": BART_K2_2,
        "s0_1": BART_S0_1,
        "s0_2": BART_S0_2,
    },
    LAW_CONSTANT_RATE: {"k_1": CR_K_1, "k_2": CR_K_2},
    LAW_CONSTANT_PROPORTIONAL: {"k_1": CP_K_1, "k_2": CP_K_2, "q_1": CP_Q_1, "q_2": CP_Q_2},
    LAW_POWER_RATE: {"k_1": PR_K_1, "k_2": PR_K_2, "a": PR_A},
    LAW_EXPONENTIAL: {
        "k_1": EXP_K_1,
        "k_2": EXP_K_2,
        "delta0": EXP_DELTA0,
        "alpha": EXP_ALPHA,
        "q": EXP_Q,
    },
    LAW_SUPER_TWISTING: {"k1_1": ST_K1_1, "k1_2": ST_K1_2, "k2_1": ST_K2_1, "k2_2": ST_K2_2},
}


def pack_parameters(law: int, **values: float) -> NDArray[np.float64]:
    """The parameter array of law ``law``, each value put at its named position.

    Every name of the law's :data:`PARAMETER_LAYOUT` must be given, and no other: a controller
    that packs a field the law does not read (or forgets one) fails here, not silently in the
    loop.

    Examples
    --------
    >>> pack_parameters(LAW_BLC, k_1=8.0, k_2=6.0, phi=0.1).tolist()
    [8.0, 6.0, 0.1]
    """
    layout = PARAMETER_LAYOUT[law]
    if set(values) != set(layout):
        missing = sorted(set(layout) - set(values))
        extra = sorted(set(values) - set(layout))
        raise InputError(f"law {law}: parameters missing {missing}, unknown {extra}")
    out = np.zeros(len(layout))
    for name, value in values.items():
        out[layout[name]] = value
    return out


@jit_inline
def sgn(z: float) -> float:
    """Sign function with ``sgn(0) = 0`` (SPEC §3)."""
    if z > 0.0:
        return 1.0
    if z < 0.0:
        return -1.0
    return 0.0


@jit_inline
def sat(z: float) -> float:
    """Saturation of eq. (24): ``z`` for ``|z| <= 1``, ``sgn(z)`` otherwise."""
    if z > 1.0:
        return 1.0
    if z < -1.0:
        return -1.0
    return z


@jit_inline
def _asmc_denominators(s1: float, s2: float, p: Params) -> tuple[float, float]:
    # norm_mode 0 = ||S||_2 (eqs. (26), (29)), 1 = the channel's own |s_i| (eqs. (27)-(28)).
    if p[ASMC_NORM_MODE] == 0.0:
        n1 = n2 = math.sqrt(s1 * s1 + s2 * s2)
    else:
        n1, n2 = abs(s1), abs(s2)
    return (
        p[ASMC_BETA_1] + math.exp(-p[ASMC_ALPHA_1] * n1),
        p[ASMC_BETA_2] + math.exp(-p[ASMC_ALPHA_2] * n2),
    )


@jit_inline
def asmc_law(
    s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float, float, float]:
    """Proposed adaptive law, eqs. (26), (28), (29): ``(R1, R2, Khat_1', Khat_2')``.

    ``R_i = -Khat_i (s_i + eps) / (beta_i + exp(-alpha_i ||S||))`` and
    ``Khat_i' = omega (s_i + eps)^2 / (beta_i + exp(-alpha_i ||S||))``, ``Khat = (c0, c1)``.
    No sign function: the equilibrium of ``S' = R(S)`` is ``S = -eps``; the rate is never
    negative, so Khat never decreases (with the paper's law; the options below change that).
    One function for both, so that the loop evaluates the exponentials once.

    Parameters: the ``ASMC_*`` positions (eps, omega, alpha, beta, norm mode, sigma, dead zone,
    k_max).
    Under measurement noise S never settles at -eps, so Khat grows without bound (drift);
    sigma-modification (Ioannou) adds a leakage ``-sigma Khat``, a dead zone stops adaptation
    while ``||S + eps|| <= dead_zone``, a projection stops growth at ``k_max``.
    """
    den1, den2 = _asmc_denominators(s1, s2, p)
    e1, e2 = s1 + p[ASMC_EPS], s2 + p[ASMC_EPS]
    k1 = p[ASMC_OMEGA] * e1**2 / den1
    k2 = p[ASMC_OMEGA] * e2**2 / den2
    # Options against drift of Khat under noise (all off by default, the paper's law):
    # dead zone: no adaptation while ||S + eps|| <= dead_zone;
    # sigma-modification (leakage): Khat' -= sigma Khat;
    # projection: no growth once Khat >= k_max.
    dead_zone = p[ASMC_DEAD_ZONE]
    if dead_zone > 0.0 and math.sqrt(e1 * e1 + e2 * e2) <= dead_zone:
        k1 = k2 = 0.0
    k1 -= p[ASMC_SIGMA] * c0
    k2 -= p[ASMC_SIGMA] * c1
    if c0 >= p[ASMC_K_MAX] and k1 > 0.0:
        k1 = 0.0
    if c1 >= p[ASMC_K_MAX] and k2 > 0.0:
        k2 = 0.0
    return -c0 * e1 / den1, -c1 * e2 / den2, k1, k2


@jit_inline
def asmc_reach(s1: float, s2: float, c0: float, c1: float, p: Params) -> tuple[float, float]:
    """The reaching term of :func:`asmc_law` (eqs. (26), (28))."""
    r1, r2, _, _ = asmc_law(s1, s2, c0, c1, p)
    return r1, r2


@jit_inline
def asmc_rate(s1: float, s2: float, c0: float, c1: float, p: Params) -> tuple[float, float]:
    """The adaptation law of :func:`asmc_law` (eq. (29)); never negative unless ``sigma > 0``."""
    _, _, k1, k2 = asmc_law(s1, s2, c0, c1, p)
    return k1, k2


@jit_inline
def blc_reach(s1: float, s2: float, c0: float, c1: float, p: Params) -> tuple[float, float]:
    """Boundary-layer law, eqs. (23)-(24): ``R_i = -k_i sat(s_i / Phi)`` (``BLC_*``)."""
    return -p[BLC_K_1] * sat(s1 / p[BLC_PHI]), -p[BLC_K_2] * sat(s2 / p[BLC_PHI])


@jit_inline
def bartoszewicz_reach(
    s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float]:
    """Bartoszewicz (2015) law, eq. (37): ``R_i = -k1 s0 / (s0 + |s_i|) s_i - k2 sgn(s_i)``.

    Parameters per channel (``BART_*``). ``|R_i| <= k1 s0 + k2``.
    """
    s0_1, s0_2 = p[BART_S0_1], p[BART_S0_2]
    r1 = -p[BART_K1_1] * s0_1 / (s0_1 + abs(s1)) * s1 - p[BART_K2_1] * sgn(s1)
    r2 = -p[BART_K1_2] * s0_2 / (s0_2 + abs(s2)) * s2 - p[BART_K2_2] * sgn(s2)
    return r1, r2


@jit_inline
def constant_rate_reach(
    s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float]:
    """Gao-Hung constant-rate law (Hung, Gao, Hung 1993): ``R_i = -k_i sgn(s_i)`` (``CR_*``)."""
    return -p[CR_K_1] * sgn(s1), -p[CR_K_2] * sgn(s2)


@jit_inline
def constant_proportional_reach(
    s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float]:
    """Gao-Hung constant-plus-proportional law: ``R_i = -k_i sgn(s_i) - q_i s_i``;
    parameters ``CP_*``."""
    return (
        -p[CP_K_1] * sgn(s1) - p[CP_Q_1] * s1,
        -p[CP_K_2] * sgn(s2) - p[CP_Q_2] * s2,
    )


@jit_inline
def power_rate_reach(s1: float, s2: float, c0: float, c1: float, p: Params) -> tuple[float, float]:
    """Gao-Hung power-rate law: ``R_i = -k_i |s_i|^a sgn(s_i)``, ``0 < a < 1``;
    parameters ``PR_*``."""
    a = p[PR_A]
    return -p[PR_K_1] * abs(s1) ** a * sgn(s1), -p[PR_K_2] * abs(s2) ** a * sgn(s2)


@jit_inline
def exponential_reach(s1: float, s2: float, c0: float, c1: float, p: Params) -> tuple[float, float]:
    """Exponential reaching law (Fallaha et al. 2011): ``R_i = -k_i / N(s_i) sgn(s_i)`` with
    ``N(s) = delta0 + (1 - delta0) exp(-alpha |s|^q)``: a gain that grows from ``k`` on the
    surface to ``k / delta0`` far from it. Parameters ``EXP_*``."""
    d0, alpha, q = p[EXP_DELTA0], p[EXP_ALPHA], p[EXP_Q]
    n1 = d0 + (1.0 - d0) * math.exp(-alpha * abs(s1) ** q)
    n2 = d0 + (1.0 - d0) * math.exp(-alpha * abs(s2) ** q)
    return -p[EXP_K_1] / n1 * sgn(s1), -p[EXP_K_2] / n2 * sgn(s2)


@jit_inline
def super_twisting_law(
    s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float, float, float]:
    """Super-twisting algorithm (Levant 1993), second-order sliding mode:
    ``R_i = -k1_i |s_i|^(1/2) sgn(s_i) + w_i`` with the integral state ``w_i' = -k2_i sgn(s_i)``
    (``(c0, c1) = (w_1, w_2)``); continuous R, the sign acts on w' only.
    Parameters ``ST_*``."""
    r1 = -p[ST_K1_1] * math.sqrt(abs(s1)) * sgn(s1) + c0
    r2 = -p[ST_K1_2] * math.sqrt(abs(s2)) * sgn(s2) + c1
    return r1, r2, -p[ST_K2_1] * sgn(s1), -p[ST_K2_2] * sgn(s2)


# Compiled once as a function of its own, not inlined: the loop calls it from three places
# (the sample step and both RK4 paths), and inlining every law three times was two thirds of a
# cold start's compile time (measured: 38 s of numba's inlining pass, 16 s in all with this;
# the runs are as fast, within the noise of a loaded machine).
@jit
def law_terms(
    law: int, s1: float, s2: float, c0: float, c1: float, p: Params
) -> tuple[float, float, float, float]:
    """``(R1, R2, c0', c1')`` of the law with id ``law`` (a ``LAW_*`` constant); NaN if unknown.

    The loop's single entry point to the laws; static laws have no state to move.
    """
    if law == LAW_ASMC:
        return asmc_law(s1, s2, c0, c1, p)
    if law == LAW_SUPER_TWISTING:
        return super_twisting_law(s1, s2, c0, c1, p)
    r1, r2 = _static_reach(law, s1, s2, p)
    return r1, r2, 0.0, 0.0


@jit_inline
def _static_reach(law: int, s1: float, s2: float, p: Params) -> tuple[float, float]:
    # The laws without state; NaN for an unknown id.
    if law == LAW_BLC:
        return blc_reach(s1, s2, 0.0, 0.0, p)
    if law == LAW_BARTOSZEWICZ:
        return bartoszewicz_reach(s1, s2, 0.0, 0.0, p)
    if law == LAW_CONSTANT_RATE:
        return constant_rate_reach(s1, s2, 0.0, 0.0, p)
    if law == LAW_CONSTANT_PROPORTIONAL:
        return constant_proportional_reach(s1, s2, 0.0, 0.0, p)
    if law == LAW_POWER_RATE:
        return power_rate_reach(s1, s2, 0.0, 0.0, p)
    if law == LAW_EXPONENTIAL:
        return exponential_reach(s1, s2, 0.0, 0.0, p)
    return math.nan, math.nan
