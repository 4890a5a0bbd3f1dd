"""The validation vocabulary shared by the scenario parts (SPEC §4): bounds and field types.

The numeric bounds of every amplitude, frequency and SNR, the frozen :class:`StrictModel`
base that rejects NaN and infinity and validates in pydantic's strict mode (a bool or a string
is not a number), :data:`FromList` for the tuple fields that a file spells as lists, the
may-be-infinite float types, and :data:`Off` (``false`` in a file switches a part off).
:mod:`auvsmc.model.parts`, :mod:`auvsmc.model.disturbances` and :mod:`auvsmc.model.actuators`
build on it.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict

from auvsmc.errors import InputError

__all__ = [
    "BIG",
    "MAX_FREQUENCY",
    "MAX_RELATIVE",
    "MAX_SNR_DB",
    "MIN_SNR_DB",
    "STRICT_NUMBERS",
    "AngularFrequency",
    "Finite",
    "FromList",
    "MaybeInfinite",
    "Off",
    "Phase",
    "PositiveOrInfinite",
    "StrictModel",
    "Weight",
]


#: Bound of every amplitude, offset, initial state and time (normalized units): far beyond any
#: physical value, small enough that the tables and the RK4 steps stay finite.
BIG = 1e9
#: Bound of every angular frequency (rad per time unit).
MAX_FREQUENCY = 1e6
#: Bound of a relative amplitude or offset of a coefficient variation.
MAX_RELATIVE = 1e3
#: Range of a signal-to-noise ratio (dB): beyond it, 10^(SNR/10) under- or overflows.
MIN_SNR_DB, MAX_SNR_DB = -100.0, 300.0
#: A float of magnitude at most :data:`BIG` (amplitudes, offsets, positions, times): give its
#: default and description with ``= Field(default, description=...)``.
Finite = Annotated[float, Field(ge=-BIG, le=BIG)]
#: Bounded float: a channel weight of a disturbance.
Weight = Finite


#: The configuration of every model a file is validated with: frozen, no unknown key, no NaN or
#: infinity (unless a field says so), and pydantic's strict mode: ``true`` or ``"0.2"`` is not
#: a number (an int is still a float), and ``1.0`` is not an int.
STRICT_NUMBERS = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, strict=True)
#: Marks a tuple field (a pair, a list of parts) of a strict model: it also takes a list, as
#: TOML and JSON have no tuples. Its entries stay strict.
FromList = Strict(False)


class StrictModel(BaseModel):
    # NaN and infinity are rejected except where a field says so (limits and end times).
    model_config = STRICT_NUMBERS


def _not_nan(value: float) -> float:
    if math.isnan(value):
        raise InputError("must be a number, not NaN")
    return value


def _false_is_off(value: Any) -> Any:
    # In a scenario file (TOML has no null), `false` switches a part off.
    return None if value is False else value


#: A float that may be infinite (no limit, never ends) but not NaN.
MaybeInfinite = Annotated[float, Field(allow_inf_nan=True), AfterValidator(_not_nan)]
#: A positive float that may be infinite.
PositiveOrInfinite = Annotated[float, Field(gt=0, allow_inf_nan=True), AfterValidator(_not_nan)]
#: Marks an optional part that ``false`` switches off.
Off = BeforeValidator(_false_is_off)
#: A signed angular frequency (rad per time unit), within +-MAX_FREQUENCY.
AngularFrequency = Annotated[
    float,
    Field(
        ge=-MAX_FREQUENCY,
        le=MAX_FREQUENCY,
        description="angular frequency (rad per time unit)",
    ),
]
#: A phase (rad).
Phase = Annotated[float, Field(ge=-BIG, le=BIG, description="phase (rad)")]
