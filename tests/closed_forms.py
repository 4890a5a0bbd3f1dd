"""Closed forms the tests compare the loop with, written out independently of the package."""

from __future__ import annotations

import math

import numpy as np


def blc_sliding(t: np.ndarray, s0: float, k: float, phi: float) -> np.ndarray:
    """S' = -k sat(S / Phi) from s0: linear approach at rate k, then exp(-k t / Phi)."""
    if abs(s0) <= phi:
        return s0 * np.exp(-k * t / phi)
    t1 = (abs(s0) - phi) / k
    sign = math.copysign(1.0, s0)
    return np.where(t < t1, s0 - sign * k * t, sign * phi * np.exp(-k * (t - t1) / phi))
