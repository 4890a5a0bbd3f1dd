"""The controller protocol: :class:`SlidingModeController`, the base of every controller.

A controller is an immutable, validated model of its parameters (the paper's values are the
defaults) plus, for stateful laws, the initial state. Every controller shares the surfaces and
equivalent control of SPEC §2 and differs only in its reaching term ``R(S)``
(:mod:`auvsmc.control.laws`).

Plug-in protocol (plain Python): subclass :class:`SlidingModeController`, set ``state_names``
(at most two entries; ``state_names = ("K1", "K2")``, annotated or not) and
:meth:`~SlidingModeController.initial_state`, and override
:meth:`~SlidingModeController.reach` (and :meth:`~SlidingModeController.rate` for a law with
state); both take ``s = (s1, s2)`` and ``state = (c0, c1)`` and return a pair. Such a controller
runs through the interpreted engine path.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, BeforeValidator, Field

from auvsmc.control.laws import (
    ADAPT_EULER,
    N_PARAMS,
    Params,
    law_terms,
)
from auvsmc.errors import InputError
from auvsmc.model.bounds import STRICT_NUMBERS, FromList

__all__ = [
    "NonNegativePair",
    "PositivePair",
    "SlidingModeController",
    "sampling_advice",
]


def _per_channel(value: Any) -> Any:
    """Accept a scalar for a per-channel parameter: the same value on both channels."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (value, value)
    return value


# A pair takes a list too (TOML has no tuples), with strict entries (``true`` is not a gain).
PositivePair = Annotated[
    tuple[Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)]],
    FromList,
    BeforeValidator(_per_channel),
]
NonNegativePair = Annotated[
    tuple[Annotated[float, Field(ge=0)], Annotated[float, Field(ge=0)]],
    FromList,
    BeforeValidator(_per_channel),
]


#: Class-level settings of a controller (ClassVars, never fields).
_CLASS_SETTINGS = ("name", "law_id", "state_names")


class SlidingModeController(BaseModel):
    """Base of every controller: the surfaces of eqs. (19)-(20) and the plug-in protocol.

    Parameters
    ----------
    lam : float or (float, float)
        Surface slopes ``lam1, lam2`` of eq. (19) (> 0). Default 5 on both channels.
    label : str
        Name shown in tables and plots; empty means the registry name.
    """

    # Strict numbers, as every model of a scenario file (auvsmc.model.bounds.STRICT_NUMBERS).
    model_config = STRICT_NUMBERS

    #: Registry name of the controller.
    name: ClassVar[str] = "custom"
    #: Compiled law id, or ``None`` for a plain-Python law.
    law_id: ClassVar[int | None] = None
    #: Names of the controller-state signals (logged as columns), e.g. the adaptive gains.
    state_names: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        # ``state_names: tuple[str, ...] = ("K1", "K2")`` (and ``name``, ``law_id``) in a
        # subclass is the natural spelling of a class setting, but pydantic would read the
        # annotation as a field that shadows this ClassVar (and warn). Dropping the annotation
        # before pydantic collects the fields keeps the value as the class setting it is.
        # The class's own annotation dict (inspect.get_annotations returns a copy).
        annotations = cls.__dict__.get("__annotations__", {})  # noqa: RUF063
        for key in _CLASS_SETTINGS:
            if key in annotations and "ClassVar" not in str(annotations[key]):
                del annotations[key]
        super().__init_subclass__(**kwargs)

    lam: PositivePair = Field((5.0, 5.0), description="surface slopes lam1, lam2 (> 0)")
    label: str = Field("", description="name shown in tables and plots (default: registry name)")

    @property
    def display_name(self) -> str:
        """``label`` if set, else the registry name."""
        return self.label or self.name

    def law_parameters(self) -> NDArray[np.float64]:
        """Packed parameters passed to the law kernels (layout: :mod:`auvsmc.control.laws`)."""
        return np.zeros(0)

    def initial_state(self) -> NDArray[np.float64]:
        """Controller state at t = 0 (one entry per name in ``state_names``)."""
        return np.zeros(len(self.state_names))

    @property
    def adaptation_mode(self) -> int:
        """How the controller state is integrated (kernel constant)."""
        return ADAPT_EULER

    def reach(self, s: tuple[float, float], state: tuple[float, float]) -> tuple[float, float]:
        """The reaching term ``R(S) = (R1, R2)`` (acceleration space).

        Parameters
        ----------
        s : (float, float)
            Sliding variables ``s1, s2``.
        state : (float, float)
            Controller state (the entries named by ``state_names``; 0 where there are fewer).
        """
        if self.law_id is None:
            raise NotImplementedError(f"{type(self).__name__} must implement reach()")
        r1, r2, _, _ = law_terms(self.law_id, s[0], s[1], state[0], state[1], self._params())
        return r1, r2

    def rate(self, s: tuple[float, float], state: tuple[float, float]) -> tuple[float, float]:
        """Time derivative of the controller state (``(0, 0)`` for a static law)."""
        if self.law_id is None:
            return 0.0, 0.0
        _, _, rate1, rate2 = law_terms(self.law_id, s[0], s[1], state[0], state[1], self._params())
        return rate1, rate2

    def padded_parameters(self) -> NDArray[np.float64]:
        """``law_parameters()`` zero-padded to the loop's :data:`~auvsmc.control.laws.N_PARAMS`."""
        params = np.asarray(self.law_parameters(), dtype=np.float64)
        if params.size > N_PARAMS:
            raise InputError(
                f"{type(self).__name__}.law_parameters: at most {N_PARAMS} values, "
                f"got {params.size}"
            )
        out = np.zeros(N_PARAMS)
        out[: params.size] = params
        return out

    @property
    def has_own_law(self) -> bool:
        """True if this class writes its own ``reach`` or ``rate`` in Python (a plug-in), even
        when it derives from a built-in law: it then runs through the interpreted loop."""
        cls = type(self)
        return (
            self.law_id is None
            or cls.reach is not SlidingModeController.reach
            or cls.rate is not SlidingModeController.rate
        )

    def plugin_law_terms(
        self, law: int, s1: float, s2: float, c0: float, c1: float, p: Any
    ) -> tuple[float, float, float, float]:
        """This controller's ``reach`` and ``rate`` in the signature of
        :func:`auvsmc.control.laws.law_terms`, to rebind it in an interpreted kernel."""
        r1, r2 = self.reach((s1, s2), (c0, c1))
        d0, d1 = self.rate((s1, s2), (c0, c1))
        return r1, r2, d0, d1

    def _params(self) -> Params:
        return tuple(float(x) for x in self.padded_parameters())  # type: ignore[return-value]

    def sampling_warnings(self, ts: float) -> list[str]:
        """Reasons why the sample time ``ts`` is too coarse for this law (empty: none known).

        Above these limits the sampled loop chatters or diverges for reasons of the
        discretisation, not of the law.
        """
        return []

    def settings(self) -> dict[str, Any]:
        """Name and every parameter, enough to rebuild the controller."""
        return {"controller": self.name, **self.model_dump(mode="json")}


#: Below this sample time no run is practical (the engine allows at most 1e6 RK4 steps), so a
#: sampling warning then advises changing the gain instead of Ts.
_SMALLEST_USEFUL_TS = 1e-9


def sampling_advice(ts_bound: float, gain_advice: str) -> str:
    """``use Ts < bound`` (or ``gain_advice``), or only ``gain_advice`` where the bound is too
    small to be a sample time (e.g. ``phi = 5e-324`` gives ``phi / k = 0``)."""
    if ts_bound >= _SMALLEST_USEFUL_TS:
        return f"use Ts < {ts_bound:.3g} (or {gain_advice})"
    return f"use {gain_advice}"
