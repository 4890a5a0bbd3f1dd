"""The paper runs against their reference values, within stated tolerances.

The reference values (``tests/data/golden.json``, made by ``tests/golden.py --update``) pin
the paper runs (seed 0) and ``reproduce``'s tables across refactors and across machines: every
signal (every 100th sample), every number of ``metrics.csv`` and every claim verdict. Floats
are compared value by value to a relative 1e-12 with a floor per kind of quantity
(``tests/golden.py``'s ``TOLERANCES``); verdicts, statuses and other discrete values exactly.
They are golden values of a refactor, not correctness references: the closed forms and the
paper's printed numbers are tested elsewhere (test_plant, test_law_formulas, test_reproduce).
Bit identity is tested only where it holds, on one machine (workers, resume, Dask).
"""

from __future__ import annotations

import copy
from typing import Any

import pytest

import golden  # tests/golden.py (pytest puts tests/ on sys.path)


@pytest.fixture(scope="module")
def reference() -> dict[str, Any]:
    return golden.load()


@pytest.fixture(scope="module")
def current() -> dict[str, Any]:
    return golden.compute()


def _failures(section: str, reference: dict[str, Any], current: dict[str, Any]) -> list[str]:
    return [
        str(d) for d in golden.differences(reference, current) if d.quantity.startswith(section)
    ]


@pytest.mark.parametrize("law", golden.LAWS)
def test_paper_run_signals_match_the_reference(law: str, reference, current) -> None:
    assert set(current["signals"][law]) == set(reference["signals"][law])
    assert _failures(f"signals/{law}/", reference, current) == []


def test_reproduce_metrics_match_the_reference(reference, current) -> None:
    assert [r["controller"] for r in current["metrics"]] == [
        r["controller"] for r in reference["metrics"]
    ]
    assert set(current["metrics"][0]) == set(reference["metrics"][0])
    assert _failures("metrics", reference, current) == []


def test_claim_verdicts_and_their_numbers_match_the_reference(reference, current) -> None:
    assert [c["verdict"] for c in current["claims"]] == [c["verdict"] for c in reference["claims"]]
    assert _failures("claims", reference, current) == []


def test_a_difference_beyond_the_tolerance_is_named_with_both_values(reference) -> None:
    changed = copy.deepcopy(reference)
    value = changed["signals"]["asmc"]["y"][50]
    changed["signals"]["asmc"]["y"][50] = value * (1 + 1e-10)
    row = next(r for r in changed["metrics"] if r["controller"] == "blc")
    row["chattering_b"] *= 1 + 1e-10
    changed["claims"][0]["verdict"] = "holds"
    found = [str(d) for d in golden.differences(reference, changed)]
    assert len(found) == 3
    assert found[0].startswith("signals/asmc/y[5000]: expected ")
    assert "relative difference 1e-10" in found[0]
    assert found[1].startswith("metrics/blc noise=True/chattering_b: expected ")
    assert found[2] == "claims/C1/verdict: expected 'partly', got 'holds' (relative difference inf)"


def test_rounding_below_the_tolerance_passes(reference) -> None:
    changed = copy.deepcopy(reference)
    changed["signals"]["asmc"]["y"][50] *= 1 + 1e-14
    changed["metrics"][0]["iae_y"] *= 1 - 1e-14
    changed["claims"][0]["evidence"][1] = changed["claims"][0]["evidence"][1].replace(
        "0.703", "0.704"
    )  # one unit in the last printed digit: a rounding of the printed number
    assert list(golden.differences(reference, changed)) == []
    changed["claims"][0]["evidence"][1] = changed["claims"][0]["evidence"][1].replace(
        "0.704", "0.803"
    )
    assert [d.quantity for d in golden.differences(reference, changed)] == ["claims/C1/evidence"]


def test_the_cpu_path_asked_for_is_the_one_in_use() -> None:
    # `make test-baseline` reruns this file with numpy's dispatch groups disabled and numba
    # compiling for a generic CPU: the run proves nothing unless both took effect.
    import os

    import numpy as np
    from numba import njit

    from cpu_dispatch import dispatched

    disabled = os.environ.get("NPY_DISABLE_CPU_FEATURES", "").replace(",", " ").split()
    assert not set(disabled) & set(dispatched())

    @njit(cache=False)
    def axpy(a: float, x: np.ndarray, y: np.ndarray) -> None:
        for i in range(x.size):
            y[i] += a * x[i]

    axpy(2.0, np.ones(64), np.ones(64))
    assembly = "".join(axpy.inspect_asm().values())
    assert "ret" in assembly
    if os.environ.get("NUMBA_CPU_NAME") == "generic":  # x86-64 baseline: SSE2, no AVX
        assert "ymm" not in assembly and "zmm" not in assembly
