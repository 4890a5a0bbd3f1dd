"""The built-in controllers (SPEC §3 and the reaching-law library) and their registry.

Each class is a validated model of one reaching law's parameters, the paper's values as
defaults; :func:`controller` builds one by its registered name.

Examples
--------
>>> ctrl = controller("blc", phi=0.05)
>>> ctrl.k, ctrl.phi
((8.0, 8.0), 0.05)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from auvsmc.control.base import (
    NonNegativePair,
    PositivePair,
    SlidingModeController,
    sampling_advice,
)
from auvsmc.control.laws import (
    ADAPT_CONTINUOUS,
    ADAPT_EULER,
    LAW_ASMC,
    LAW_BARTOSZEWICZ,
    LAW_BLC,
    LAW_CONSTANT_PROPORTIONAL,
    LAW_CONSTANT_RATE,
    LAW_EXPONENTIAL,
    LAW_POWER_RATE,
    LAW_SUPER_TWISTING,
    pack_parameters,
)
from auvsmc.control.plugins import import_law, is_import_path, load_plugins
from auvsmc.errors import InputError

__all__ = [
    "CONTROLLERS",
    "PAPER_CONTROLLERS",
    "AdaptiveSMC",
    "BartoszewiczSMC",
    "BoundaryLayerSMC",
    "ConstantProportionalSMC",
    "ConstantRateSMC",
    "ExponentialSMC",
    "PowerRateSMC",
    "SlidingModeController",
    "SuperTwistingSMC",
    "controller",
    "controller_names",
    "law_class",
    "register_plugins",
]


class AdaptiveSMC(SlidingModeController):
    """The paper's adaptive SMC with its continuous reaching law, eqs. (26), (28), (29).

    ``R_i = -Khat_i (s_i + eps) / (beta_i + exp(-alpha_i ||S||))`` and
    ``Khat_i' = omega (s_i + eps)^2 / (beta_i + exp(-alpha_i ||S||))``.

    There is no sign function. The equilibrium of ``S' = R(S)`` is ``S = -eps``, not 0, so the
    tracking errors settle near ``-eps / lam`` (about -0.01 with the defaults); Khat never
    decreases.

    Parameters
    ----------
    eps : float
        Offset epsilon (> 0), default 0.05.
    omega : float
        Adaptation gain omega (> 0), default 3.
    alpha : (float, float)
        alpha1, alpha2 (> 0), default (0.05, 1.0) (the paper prints the second as "alpha1").
    beta : (float, float)
        beta1, beta2 (> 0), default (0.1, 0.2).
    k_hat0 : (float, float)
        Khat(0) (>= 0), default (0, 0) [choice].
    norm : {"euclidean", "channel"}
        ``||S||`` in the exponent: the Euclidean norm of S (eqs. (26), (29)) [choice], or the
        channel's own ``|s_i|`` (eqs. (27)-(28)).
    adaptation : {"euler", "continuous"}
        Khat by forward Euler at the sample time, ``Khat_{k+1} = Khat_k + Ts Khat'(S_k)``
        [choice]; or integrated with the plant by RK4 (S from each stage state).
    sigma, dead_zone, k_max : float
        Options against the drift of Khat under noise (S never settles at -eps, so the paper's
        Khat grows for ever): leakage ``Khat' -= sigma Khat``, no adaptation while
        ``||S + eps|| <= dead_zone``, no growth beyond ``k_max``. Off by default (0, 0, inf):
        the paper's law.
    """

    name: ClassVar[str] = "asmc"
    law_id: ClassVar[int | None] = LAW_ASMC
    state_names: ClassVar[tuple[str, ...]] = ("k_hat_1", "k_hat_2")

    eps: float = Field(0.05, gt=0, description="offset epsilon (> 0)")
    omega: float = Field(3.0, gt=0, description="adaptation gain (> 0)")
    alpha: PositivePair = Field((0.05, 1.0), description="alpha1, alpha2 (> 0)")
    beta: PositivePair = Field((0.1, 0.2), description="beta1, beta2 (> 0)")
    k_hat0: NonNegativePair = Field((0.0, 0.0), description="initial adaptive gains (>= 0)")
    norm: Literal["euclidean", "channel"] = Field(
        "euclidean", description="||S|| in the exponent: Euclidean norm of S, or each |s_i|"
    )
    adaptation: Literal["euler", "continuous"] = Field(
        "euler", description="Khat by forward Euler at Ts, or by RK4 with the plant"
    )
    sigma: float = Field(0.0, ge=0, description="sigma-modification leakage (>= 0; 0: off)")
    dead_zone: float = Field(0.0, ge=0, description="no adaptation while ||S + eps|| <= this")
    k_max: float = Field(
        math.inf, gt=0, allow_inf_nan=True, description="projection bound on Khat (> 0; inf: off)"
    )

    @model_validator(mode="after")
    def _k_max_is_a_number(self) -> AdaptiveSMC:
        if math.isnan(self.k_max):
            raise InputError("k_max: must be a number > 0 or inf, not NaN")
        return self

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(
            LAW_ASMC,
            eps=self.eps,
            omega=self.omega,
            alpha_1=self.alpha[0],
            alpha_2=self.alpha[1],
            beta_1=self.beta[0],
            beta_2=self.beta[1],
            norm_mode=0.0 if self.norm == "euclidean" else 1.0,
            sigma=self.sigma,
            dead_zone=self.dead_zone,
            k_max=self.k_max,
        )

    def initial_state(self) -> NDArray[np.float64]:
        return np.array(self.k_hat0, dtype=np.float64)

    @property
    def adaptation_mode(self) -> int:
        return ADAPT_EULER if self.adaptation == "euler" else ADAPT_CONTINUOUS

    def sampling_warnings(self, ts: float) -> list[str]:
        # The leakage by forward Euler: Khat_{k+1} = (1 - sigma Ts) Khat_k + ...; for
        # sigma Ts >= 1 Khat changes sign (and diverges beyond 2).
        if self.adaptation == "euler" and self.sigma * ts >= 1.0:
            return [
                f"{self.display_name}: sigma Ts = {self.sigma * ts:.3g} >= 1 (Ts = {ts:g}): "
                f"the Euler step of the leakage makes Khat change sign; use sigma < "
                f"{1.0 / ts:.3g}"
            ]
        return []


class BoundaryLayerSMC(SlidingModeController):
    """Boundary-layer SMC, eqs. (23)-(24): ``R_i = -k_i sat(s_i / Phi)``.

    Parameters
    ----------
    k : (float, float)
        Gains k1, k2 (>= 0), default (8, 8).
    phi : float
        Boundary-layer thickness Phi (> 0), default 0.1.
    """

    name: ClassVar[str] = "blc"
    law_id: ClassVar[int | None] = LAW_BLC

    k: NonNegativePair = Field((8.0, 8.0), description="gains k1, k2 (>= 0)")
    phi: float = Field(0.1, gt=0, description="boundary-layer thickness (> 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(LAW_BLC, k_1=self.k[0], k_2=self.k[1], phi=self.phi)

    def sampling_warnings(self, ts: float) -> list[str]:
        # Inside the layer R = -k s / Phi: the sampled loop s_{k+1} = (1 - k Ts / Phi) s_k
        # oscillates for k Ts / Phi >= 1 (and diverges for >= 2).
        gain = max(self.k) * ts / self.phi
        if gain < 1.0:
            return []
        return [
            f"{self.display_name}: discrete loop gain k Ts / Phi = {gain:.3g} >= 1 "
            f"(Ts = {ts:g}): chattering inside the boundary layer is then an artefact of "
            "the sampling; "
            + sampling_advice(self.phi / max(self.k), f"phi > k Ts = {max(self.k) * ts:.3g}")
        ]


class BartoszewiczSMC(SlidingModeController):
    """Bartoszewicz (2015) reaching law, eqs. (37)-(38).

    ``R_i = -k1 s0 / (s0 + |s_i|) s_i - k2 sgn(s_i)``, with ``sgn(0) = 0``; ``|R_i| <= k1 s0 + k2``.
    Defaults are the paper's case 1 (registry name ``bartoszewicz-1``); the registry's
    ``bartoszewicz-2`` is the same model with case 2's values and that label.

    Parameters
    ----------
    k1 : float or (float, float)
        Proportional gain (>= 0), case 1: 6, case 2: 15.
    k2 : float or (float, float)
        Sign-term gain (>= 0), case 1: 1, case 2: 0.2.
    s0 : float or (float, float)
        Scale s0 (> 0), case 1: 0.1, case 2: 1.
    """

    name: ClassVar[str] = "bartoszewicz-1"
    law_id: ClassVar[int | None] = LAW_BARTOSZEWICZ

    k1: NonNegativePair = Field((6.0, 6.0), description="proportional gain (>= 0)")
    k2: NonNegativePair = Field((1.0, 1.0), description="sign-term gain (>= 0)")
    s0: PositivePair = Field((0.1, 0.1), description="scale s0 (> 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(
            LAW_BARTOSZEWICZ,
            k1_1=self.k1[0],
            k1_2=self.k1[1],
            k2_1=self.k2[0],
            k2_2=self.k2[1],
            s0_1=self.s0[0],
            s0_2=self.s0[1],
        )

    def sampling_warnings(self, ts: float) -> list[str]:
        # Near s = 0 the proportional term is R = -k1 s: the sampled loop oscillates for
        # k1 Ts >= 1.
        gain = max(self.k1) * ts
        if gain < 1.0:
            return []
        return [
            f"{self.display_name}: discrete loop gain k1 Ts = {gain:.3g} >= 1 (Ts = {ts:g})"
            ": chattering is then an artefact of the sampling; "
            + sampling_advice(1.0 / max(self.k1), f"k1 < 1 / Ts = {1.0 / ts:.3g}")
        ]


class ConstantRateSMC(SlidingModeController):
    """Gao-Hung constant-rate reaching law (Hung, Gao & Hung 1993): ``R_i = -k_i sgn(s_i)``.

    Parameters
    ----------
    k : float or (float, float)
        Reaching rate (>= 0), default 5.
    """

    name: ClassVar[str] = "constant-rate"
    law_id: ClassVar[int | None] = LAW_CONSTANT_RATE

    k: NonNegativePair = Field((5.0, 5.0), description="reaching rate (>= 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(LAW_CONSTANT_RATE, k_1=self.k[0], k_2=self.k[1])


class ConstantProportionalSMC(SlidingModeController):
    """Gao-Hung constant-plus-proportional reaching law: ``R_i = -k_i sgn(s_i) - q_i s_i``.

    Parameters
    ----------
    k : float or (float, float)
        Constant rate (>= 0), default 1.
    q : float or (float, float)
        Proportional rate (>= 0), default 10.
    """

    name: ClassVar[str] = "constant-proportional"
    law_id: ClassVar[int | None] = LAW_CONSTANT_PROPORTIONAL

    k: NonNegativePair = Field((1.0, 1.0), description="constant rate (>= 0)")
    q: NonNegativePair = Field((10.0, 10.0), description="proportional rate (>= 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(
            LAW_CONSTANT_PROPORTIONAL, k_1=self.k[0], k_2=self.k[1], q_1=self.q[0], q_2=self.q[1]
        )

    def sampling_warnings(self, ts: float) -> list[str]:
        gain = max(self.q) * ts
        if gain < 1.0:
            return []
        return [f"{self.display_name}: discrete loop gain q Ts = {gain:.3g} >= 1 (Ts = {ts:g})"]


class PowerRateSMC(SlidingModeController):
    """Gao-Hung power-rate reaching law: ``R_i = -k_i |s_i|^a sgn(s_i)`` with ``0 < a < 1``.

    Parameters
    ----------
    k : float or (float, float)
        Gain (>= 0), default 5.
    a : float
        Power (0 < a < 1), default 0.5.
    """

    name: ClassVar[str] = "power-rate"
    law_id: ClassVar[int | None] = LAW_POWER_RATE

    k: NonNegativePair = Field((5.0, 5.0), description="gain (>= 0)")
    a: float = Field(0.5, gt=0, lt=1, description="power (0 < a < 1)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(LAW_POWER_RATE, k_1=self.k[0], k_2=self.k[1], a=self.a)


class ExponentialSMC(SlidingModeController):
    """Exponential reaching law (Fallaha, Saad, Kanaan & Al-Haddad 2011).

    ``R_i = -k_i / N(s_i) sgn(s_i)``, ``N(s) = delta0 + (1 - delta0) exp(-alpha |s|^q)``: the
    gain is ``k`` on the surface (small chattering) and rises to ``k / delta0`` far from it
    (fast reaching).

    Parameters
    ----------
    k : float or (float, float)
        Gain on the surface (>= 0), default 1.
    delta0 : float
        ``0 < delta0 < 1``, default 0.2.
    alpha : float
        Rate of the exponential (> 0), default 5.
    q : float
        Power of ``|s|`` (> 0), default 1.
    """

    name: ClassVar[str] = "exponential"
    law_id: ClassVar[int | None] = LAW_EXPONENTIAL

    k: NonNegativePair = Field((1.0, 1.0), description="gain on the surface (>= 0)")
    delta0: float = Field(0.2, gt=0, lt=1, description="0 < delta0 < 1")
    alpha: float = Field(5.0, gt=0, description="rate of the exponential (> 0)")
    q: float = Field(1.0, gt=0, description="power of |s| (> 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(
            LAW_EXPONENTIAL,
            k_1=self.k[0],
            k_2=self.k[1],
            delta0=self.delta0,
            alpha=self.alpha,
            q=self.q,
        )


class SuperTwistingSMC(SlidingModeController):
    """Super-twisting algorithm (Levant 1993), a second-order sliding mode.

    ``R_i = -k1_i |s_i|^(1/2) sgn(s_i) + w_i``, ``w_i' = -k2_i sgn(s_i)``: R is continuous (the
    sign acts on the integral state w only), and s and s' reach 0 in finite time for a
    disturbance of bounded rate. The integral states are logged as ``w_1``, ``w_2``.

    Parameters
    ----------
    k1 : float or (float, float)
        Gain of the square-root term (> 0), default 3.
    k2 : float or (float, float)
        Gain of the integral term (> 0), default 4.
    """

    name: ClassVar[str] = "super-twisting"
    law_id: ClassVar[int | None] = LAW_SUPER_TWISTING
    state_names: ClassVar[tuple[str, ...]] = ("w_1", "w_2")

    k1: PositivePair = Field((3.0, 3.0), description="square-root gain (> 0)")
    k2: PositivePair = Field((4.0, 4.0), description="integral gain (> 0)")

    def law_parameters(self) -> NDArray[np.float64]:
        return pack_parameters(
            LAW_SUPER_TWISTING, k1_1=self.k1[0], k1_2=self.k1[1], k2_1=self.k2[0], k2_2=self.k2[1]
        )


# The registry itself; read it through CONTROLLERS (read-only) or controller_names().
_REGISTRY: dict[str, tuple[type[SlidingModeController], dict[str, Any]]] = {
    "asmc": (AdaptiveSMC, {}),
    "blc": (BoundaryLayerSMC, {}),
    "bartoszewicz-1": (BartoszewiczSMC, {}),
    "bartoszewicz-2": (
        BartoszewiczSMC,
        {"k1": 15.0, "k2": 0.2, "s0": 1.0, "label": "bartoszewicz-2"},
    ),
    "constant-rate": (ConstantRateSMC, {}),
    "constant-proportional": (ConstantProportionalSMC, {}),
    "power-rate": (PowerRateSMC, {}),
    "exponential": (ExponentialSMC, {}),
    "super-twisting": (SuperTwistingSMC, {}),
}
#: Registered controllers, read-only: name -> (model class, defaults that differ from the
#: class's). A mapping proxy, so that no caller can change the registry by accident.
CONTROLLERS: Mapping[str, tuple[type[SlidingModeController], dict[str, Any]]] = MappingProxyType(
    _REGISTRY
)


def register_plugins() -> list[str]:
    """Register the laws of the installed packages' ``auvsmc.laws`` entry points (done once
    at import; call again after installing one in a running process). Returns the names added;
    :data:`auvsmc.control.plugins.PLUGIN_ERRORS` says why a plug-in was left out."""
    return load_plugins(_REGISTRY)


register_plugins()


#: The four controllers of the paper, in the order of its figures.
PAPER_CONTROLLERS = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")


def controller_names() -> list[str]:
    """Names accepted by :func:`controller`."""
    return list(CONTROLLERS)


def law_class(name: str) -> type[SlidingModeController]:
    """The model class of a registered name, or of a ``module:Class`` path (imported only
    inside :func:`auvsmc.control.plugins.allowing_imports`)."""
    if name in CONTROLLERS:
        return CONTROLLERS[name][0]
    if is_import_path(name):
        return import_law(name)
    raise InputError(f"controller: unknown name {name!r}; allowed: {', '.join(CONTROLLERS)}")


def controller(name: str, /, **params: Any) -> SlidingModeController:
    """Build a registered controller with the paper's parameters, overriding some.

    Parameters
    ----------
    name : str
        One of :func:`controller_names`: the paper's ``asmc``, ``blc``, ``bartoszewicz-1``,
        ``bartoszewicz-2``, and ``constant-rate``, ``constant-proportional``, ``power-rate``,
        ``exponential``, ``super-twisting``, then installed plug-ins; or a ``module:Class`` path
        inside :func:`auvsmc.control.plugins.allowing_imports`.
    **params
        Parameters of the controller model; unknown names are an error (``name`` too: it is
        positional only, so that ``name = 1`` in a file is an unknown parameter).

    Raises
    ------
    ValueError
        For an unknown name or an invalid parameter (the message names it and its range).
    """
    defaults = CONTROLLERS[name][1] if name in CONTROLLERS else {}
    return law_class(name)(**{**defaults, **params})
