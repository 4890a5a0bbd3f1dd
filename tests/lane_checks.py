"""The checks of a lane engine's row against the scalar engine's run, for the lane tests of
every family (tests/test_lanes.py, tests/test_torpedo_lanes.py).

The reference is an independent computation on the same machine: the scalar kernel's full
signals reduced by :func:`auvsmc.sim.metrics.summary`. A metric must agree to 1e-10 relative
(with an absolute floor for values near 0: a sum of squares of errors of 1e-9 differs in its
last bits by 1e-25), the final state to 1e-12; statuses, failure times and messages exactly.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from auvsmc import SimulationResult
from auvsmc.sim.lanes import MetricRow
from auvsmc.sim.metrics import summary

METRIC_RTOL, METRIC_ATOL = 1e-10, 1e-14


def assert_same_row(lane: MetricRow, res: SimulationResult, settings: Any) -> None:
    """The lane's row equals the scalar run's summary, status, message and final state (in
    the family's ``spec.states`` order)."""
    expected = summary(res) if settings is None else settings.summary(res)
    assert list(lane.metrics) == list(expected), "the same columns in the same order"
    assert lane.message == res.message
    assert lane.failure_time == res.failure_time
    for key, value in expected.items():
        got = lane.metrics[key]
        if isinstance(value, str):
            assert got == value, key
        elif math.isnan(value) or math.isinf(value):
            assert got == value or (math.isnan(got) and math.isnan(value)), (key, got, value)
        else:
            assert got == pytest.approx(value, rel=METRIC_RTOL, abs=METRIC_ATOL), key
    final = [float(res[name][-1]) for name in res.spec.states]
    np.testing.assert_allclose(lane.final_state, final, rtol=1e-12, atol=1e-300)


def nan_safe(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """``a`` with its NaNs replaced by ``b``'s NaNs where both are NaN (NaN != NaN), for a
    bit-exact comparison of two rows."""
    return {
        k: b[k] if isinstance(v, float) and math.isnan(v) and math.isnan(b[k]) else v
        for k, v in a.items()
    }
