"""The verdict logic of the paper's claims C1-C7 (SPEC §7), from hand-built metric rows.

Each claim's criterion is restated here from SPEC §7 and the thresholds of
:mod:`auvsmc.paper.claims` (chattering above 0.05 rad, "high" at 5x the proposed controller's,
the registry's fixed gains 8, 6 and 15). A base set of rows makes every claim hold; each case
changes the few numbers that decide one claim to flip its verdict to ``partly`` or
``does not hold``, at and around each threshold. Only the public entry point
``evaluate_claims(noisy, clean)`` is used.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import pytest

from auvsmc.paper.claims import evaluate_claims

HOLDS, PARTLY, FAILS, NOT_MEASURED = "holds", "partly", "does not hold", "not measured"
NAMES = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")

Rows = dict[str, dict[str, Any]]


def _row(ct_y: float, ct_psi: float, amp: float, sensitivity: float, **extra: Any) -> dict:
    return {
        "status": "ok",
        "convergence_time_y": ct_y,
        "convergence_time_psi": ct_psi,
        "hf_amplitude_s": amp,
        "hf_amplitude_b": amp,
        "noise_sensitivity_s": sensitivity,
        "noise_sensitivity_b": sensitivity,
        "chattering_s": 10.0 * sensitivity,
        "chattering_b": 10.0 * sensitivity,
        **extra,
    }


def base_rows() -> tuple[Rows, Rows]:
    """Noisy and clean rows for which every claim holds."""
    noisy = {
        # C1: asmc faster than case 1; C3: asmc smooth; C6: Khat below 6; C7: least sensitive.
        "asmc": _row(1.0, 1.0, 0.01, 1.0, k_hat_1_max=2.0, k_hat_2_max=3.0),
        # C2: BLC's y fastest; C3: BLC chatters (0.3 > 0.05 and >= 5 x 0.01).
        "blc": _row(0.5, 2.0, 0.3, 3.0),
        # C4: case 1 chatters; C7: case 1 below BLC.
        "bartoszewicz-1": _row(2.0, 2.0, 0.2, 2.0),
        # C5: case 2 faster than case 1, lower amplitude.
        "bartoszewicz-2": _row(1.5, 1.5, 0.1, 2.5),
    }
    clean = copy.deepcopy(noisy)
    return noisy, clean


def verdicts(noisy: Rows, clean: Rows) -> dict[str, str]:
    return {c.id: c.verdict for c in evaluate_claims(noisy, clean)}


def test_base_rows_make_every_claim_hold() -> None:
    got = verdicts(*base_rows())
    assert got == {f"C{i}": HOLDS for i in range(1, 8)}


def _set(*changes: tuple[str, str, str, float]) -> Callable[[Rows, Rows], None]:
    """Changes ``(which, controller, metric, value)``, ``which`` "noisy", "clean" or "both"."""

    def apply(noisy: Rows, clean: Rows) -> None:
        for which, name, metric, value in changes:
            for rows in {"noisy": (noisy,), "clean": (clean,), "both": (noisy, clean)}[which]:
                rows[name][metric] = value

    return apply


A, B, C1, C2 = NAMES
CASES = [
    # C1: convergence time of asmc < case 1's, per channel (strict).
    ("C1", _set(("noisy", A, "convergence_time_y", 3.0)), PARTLY),
    ("C1", _set(("noisy", A, "convergence_time_psi", 2.0)), PARTLY),  # equal is not faster
    (
        "C1",
        _set(("noisy", A, "convergence_time_y", 3.0), ("noisy", A, "convergence_time_psi", 3.0)),
        FAILS,
    ),
    ("C1", _set(("noisy", C1, "convergence_time_y", math.inf)), HOLDS),  # never converged
    ("C1", _set(("noisy", A, "convergence_time_y", math.inf)), PARTLY),
    # C2: BLC's y faster than asmc's and case 1's (strict).
    ("C2", _set(("noisy", B, "convergence_time_y", 1.5)), PARTLY),  # between asmc and case 1
    ("C2", _set(("noisy", B, "convergence_time_y", 1.0)), PARTLY),  # equal to asmc
    ("C2", _set(("noisy", B, "convergence_time_y", 2.0)), FAILS),
    ("C2", _set(("noisy", B, "convergence_time_psi", 99.0)), HOLDS),  # psi does not decide
    # C3: BLC chatters with high amplitude on both rudders, asmc on neither.
    ("C3", _set(("noisy", A, "hf_amplitude_s", 0.051)), PARTLY),  # asmc chatters on one
    ("C3", _set(("noisy", A, "hf_amplitude_b", 0.05)), HOLDS),  # at the threshold: smooth
    ("C3", _set(("noisy", B, "hf_amplitude_b", 0.05)), PARTLY),  # BLC not above 0.05
    (
        "C3",
        _set(("noisy", B, "hf_amplitude_s", 0.05), ("noisy", A, "hf_amplitude_s", 0.01)),
        PARTLY,
    ),
    # High amplitude means at least 5x asmc's (values exact in binary): 0.3125 is exactly 5x
    # 0.0625 (high), but asmc is then above 0.05, so half of the claim holds.
    (
        "C3",
        _set(("noisy", A, "hf_amplitude_s", 0.0625), ("noisy", B, "hf_amplitude_s", 0.3125)),
        PARTLY,
    ),
    (
        "C3",
        _set(("noisy", A, "hf_amplitude_b", 0.03125), ("noisy", B, "hf_amplitude_b", 0.15625)),
        HOLDS,
    ),
    (
        "C3",
        _set(("noisy", A, "hf_amplitude_b", 0.03125), ("noisy", B, "hf_amplitude_b", 0.156)),
        PARTLY,
    ),
    ("C3", _set(("noisy", A, "hf_amplitude_s", 0.1), ("noisy", B, "hf_amplitude_s", 0.04)), FAILS),
    ("C3", _set(("clean", B, "hf_amplitude_s", 0.0)), HOLDS),  # decided with noise only
    # C4: case 1 chatters (> 0.05) on both rudders, with and without noise.
    ("C4", _set(("clean", C1, "hf_amplitude_s", 0.05)), PARTLY),
    ("C4", _set(("noisy", C1, "hf_amplitude_b", 0.01)), PARTLY),
    (
        "C4",
        _set(
            ("both", C1, "hf_amplitude_s", 0.01),
            ("both", C1, "hf_amplitude_b", 0.01),
        ),
        FAILS,
    ),
    ("C4", _set(("both", C1, "hf_amplitude_s", 0.0501)), HOLDS),
    # C5: case 2 converges faster than case 1 (both channels) with lower amplitude (both).
    ("C5", _set(("noisy", C2, "convergence_time_psi", 2.0)), PARTLY),  # equal: not faster
    ("C5", _set(("noisy", C2, "hf_amplitude_b", 0.2)), PARTLY),  # equal: not lower
    (
        "C5",
        _set(
            ("noisy", C2, "convergence_time_y", 3.0),
            ("noisy", C2, "convergence_time_psi", 3.0),
            ("noisy", C2, "hf_amplitude_s", 0.3),
            ("noisy", C2, "hf_amplitude_b", 0.3),
        ),
        FAILS,
    ),
    ("C5", _set(("clean", C2, "hf_amplitude_s", 9.0)), HOLDS),  # decided with noise only
    # C6: max Khat below BLC's k = 8, case 1's k1 = 6 and case 2's k1 = 15, both channels.
    ("C6", _set(("noisy", A, "k_hat_1_max", 5.999)), HOLDS),
    ("C6", _set(("noisy", A, "k_hat_1_max", 6.0)), PARTLY),  # not below case 1's 6
    ("C6", _set(("noisy", A, "k_hat_2_max", 10.0)), PARTLY),  # below 15 only
    ("C6", _set(("noisy", A, "k_hat_1_max", 15.0), ("noisy", A, "k_hat_2_max", 20.0)), FAILS),
    # C7: noise sensitivity of delta_b: asmc below BLC and case 1; case 1 below BLC.
    ("C7", _set(("noisy", A, "noise_sensitivity_b", 2.5)), PARTLY),  # above case 1
    ("C7", _set(("noisy", C1, "noise_sensitivity_b", 3.5)), PARTLY),  # case 1 above BLC
    (
        "C7",
        _set(("noisy", A, "noise_sensitivity_b", 4.0), ("noisy", C1, "noise_sensitivity_b", 3.5)),
        FAILS,
    ),
    ("C7", _set(("noisy", B, "noise_sensitivity_b", 0.5)), FAILS),  # BLC least affected
    ("C7", _set(("noisy", A, "noise_sensitivity_s", 99.0)), HOLDS),  # delta_s does not decide
    ("C7", _set(("noisy", A, "chattering_b", 1e3)), HOLDS),  # the ratio decides, not the index
]


@pytest.mark.parametrize(
    ("claim", "change", "expected"), CASES, ids=[f"{c}-{i}" for i, (c, _, _) in enumerate(CASES)]
)
def test_verdict_flips_with_the_numbers_that_decide_it(
    claim: str, change: Callable[[Rows, Rows], None], expected: str
) -> None:
    noisy, clean = base_rows()
    change(noisy, clean)
    assert verdicts(noisy, clean)[claim] == expected


#: The runs that decide each claim (SPEC §7).
DECIDED_BY = {
    "C1": {A, C1},
    "C2": {B, A, C1},
    "C3": {B, A},
    "C4": {C1},
    "C5": {C1, C2},
    "C6": {A},
    "C7": {A, B, C1},
}


@pytest.mark.parametrize("which", ["noisy", "clean"])
@pytest.mark.parametrize("failed", NAMES)
def test_a_run_that_stopped_early_leaves_its_claims_not_measured(failed: str, which: str) -> None:
    noisy, clean = base_rows()
    (noisy if which == "noisy" else clean)[failed]["status"] = "diverged"
    claims = {c.id: c for c in evaluate_claims(noisy, clean)}
    for claim, deciders in DECIDED_BY.items():
        if failed in deciders:
            assert claims[claim].verdict == NOT_MEASURED, claim
            assert failed in claims[claim].evidence[0] and "diverged" in claims[claim].evidence[0]
        else:
            assert claims[claim].verdict == HOLDS, claim


def test_every_claim_shows_its_numbers() -> None:
    noisy, clean = base_rows()
    noisy[A]["k_hat_1_max"] = 4.321
    claims = {c.id: c for c in evaluate_claims(noisy, clean)}
    assert "4.321" in " ".join(claims["C6"].evidence)
    assert all(c.evidence for c in claims.values())
