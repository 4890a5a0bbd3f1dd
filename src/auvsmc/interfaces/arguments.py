"""Checks of the arguments of the interfaces (real-time controller, Gymnasium environment).

Each check raises one ``ValueError`` naming the argument (or its entry) and the allowed range,
so that a caller's mistake is refused where it is made, not found later as NaN rudders.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import TypeGuard

from auvsmc.errors import InputError

__all__ = ["check_finite", "check_pair", "check_positive", "check_slopes", "is_number"]


def is_number(value: object) -> TypeGuard[float]:
    """True for a real number (Python's or numpy's) that is not a bool.

    ``ts=True`` is a mistake, not a sample time of 1.
    """
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def check_positive(name: str, value: object) -> None:
    """Raise ValueError unless ``value`` is a finite number > 0."""
    if not (is_number(value) and math.isfinite(value) and value > 0):
        raise InputError(f"{name}: must be a finite number > 0, got {value!r}")


def check_finite(name: str, values: Sequence[float], fields: tuple[str, ...]) -> None:
    """Raise ValueError naming the entry of ``values`` that is missing or not finite."""
    try:
        count = len(values)
    except TypeError:
        count = -1
    if count != len(fields):
        got = f"{count}" if count >= 0 else repr(values)
        raise InputError(
            f"{name}: needs {len(fields)} entries ({', '.join(fields) or 'none'}), got {got}"
        )
    for field, value in zip(fields, values, strict=True):
        if not (is_number(value) and math.isfinite(value)):
            raise InputError(f"{name}: {field} must be a finite number, got {value!r}")


def check_pair(name: str, pair: object, *, finite: bool = False) -> None:
    """Raise ValueError unless ``pair`` is two numbers > 0 (``inf`` allowed unless ``finite``)."""
    ok = (
        isinstance(pair, Sequence)
        and len(pair) == 2
        and all(is_number(v) and v > 0 and (math.isfinite(v) or not finite) for v in pair)
    )
    if not ok:
        what = "two finite numbers > 0" if finite else "two numbers > 0 (inf: no limit)"
        raise InputError(f"{name}: must be {what}, got {pair!r}")


def check_slopes(lam: object, n: int) -> None:
    """Raise ValueError unless ``lam`` is ``n`` finite numbers > 0 (one slope per surface)."""
    if n == 2:
        check_pair("lam", lam, finite=True)
        return
    ok = (
        isinstance(lam, Sequence)
        and len(lam) == n
        and all(is_number(v) and v > 0 and math.isfinite(v) for v in lam)
    )
    if not ok:
        raise InputError(f"lam: must be {n} finite numbers > 0 (one per surface), got {lam!r}")
