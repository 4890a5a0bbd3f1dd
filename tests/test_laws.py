"""Reaching laws R(S) (SPEC §3): sgn, sat, BLC, Bartoszewicz, the adaptive law."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvsmc import AdaptiveSMC, BartoszewiczSMC, BoundaryLayerSMC, controller
from auvsmc.control.laws import (
    LAW_ASMC,
    LAW_BARTOSZEWICZ,
    LAW_BLC,
    N_PARAMS,
    asmc_rate,
    asmc_reach,
    bartoszewicz_reach,
    blc_reach,
    law_terms,
    sat,
    sgn,
)

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
small = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-3, max_value=50.0)
FAST = settings(deadline=None, max_examples=200, database=None)


def _params(p) -> tuple[float, ...]:
    """Law parameters zero-padded to the kernels' fixed length."""
    values = [float(x) for x in p]
    return tuple(values + [0.0] * (N_PARAMS - len(values)))


def _reach(fn, s, state, p) -> np.ndarray:
    """Evaluate a law kernel ``fn(s1, s2, c0, c1, p) -> (a, b)``."""
    c = [*state, 0.0, 0.0][:2]
    return np.array(fn(float(s[0]), float(s[1]), float(c[0]), float(c[1]), _params(p)))


def test_sgn_values() -> None:
    assert sgn(0.0) == 0.0
    assert sgn(-0.0) == 0.0
    assert sgn(1e-300) == 1.0
    assert sgn(-1e-300) == -1.0
    assert sgn(7.0) == 1.0
    assert sgn(-7.0) == -1.0


@FAST
@given(finite)
def test_sat_bounded_and_identity_inside(z: float) -> None:
    value = sat(z)
    assert -1.0 <= value <= 1.0
    if abs(z) <= 1.0:
        assert value == z
    else:
        assert value == math.copysign(1.0, z)


def test_sat_edges() -> None:
    assert sat(1.0) == 1.0
    assert sat(-1.0) == -1.0
    assert sat(0.0) == 0.0
    assert sat(1.0000001) == 1.0


@FAST
@given(small, small, positive, positive, st.floats(min_value=1e-3, max_value=2.0))
def test_blc_inside_and_outside_the_layer(
    s1: float, s2: float, k1: float, k2: float, phi: float
) -> None:
    out = _reach(blc_reach, [s1, s2], [], [k1, k2, phi])
    for s, k, r in ((s1, k1, out[0]), (s2, k2, out[1])):
        if abs(s) <= phi:
            assert r == pytest.approx(-k * s / phi, rel=1e-12, abs=1e-300)
        else:
            assert r == -k * math.copysign(1.0, s)
        assert abs(r) <= k * (1 + 1e-15)


def test_blc_paper_values() -> None:
    p = BoundaryLayerSMC().law_parameters()
    assert p.tolist() == [8.0, 8.0, 0.1]
    out = _reach(blc_reach, [0.05, -3.0], [], p)
    assert out[0] == pytest.approx(-8.0 * 0.05 / 0.1, rel=1e-14)
    assert out[1] == 8.0


@FAST
@given(
    small,
    small,
    positive,
    positive,
    positive,
    positive,
    st.floats(min_value=1e-3, max_value=5.0),
    st.floats(min_value=1e-3, max_value=5.0),
)
def test_bartoszewicz_bound_and_sign(
    s1: float, s2: float, k11: float, k12: float, k21: float, k22: float, s01: float, s02: float
) -> None:
    p = [k11, k12, k21, k22, s01, s02]
    out = _reach(bartoszewicz_reach, [s1, s2], [], p)
    for s, k1, k2, s0, r in ((s1, k11, k21, s01, out[0]), (s2, k12, k22, s02, out[1])):
        assert abs(r) <= (k1 * s0 + k2) * (1 + 1e-12)
        if s != 0.0:
            assert math.copysign(1.0, r) == -math.copysign(1.0, s)
        else:
            assert r == 0.0
        expected = -k1 * s0 / (s0 + abs(s)) * s - k2 * (0.0 if s == 0 else math.copysign(1, s))
        assert r == pytest.approx(expected, rel=1e-12, abs=1e-300)


def test_bartoszewicz_cases() -> None:
    c1, c2 = controller("bartoszewicz-1"), controller("bartoszewicz-2")
    assert isinstance(c1, BartoszewiczSMC)
    assert c1.law_parameters().tolist() == [6, 6, 1, 1, 0.1, 0.1]
    assert c2.law_parameters().tolist() == [15, 15, 0.2, 0.2, 1, 1]
    # Case 1 at s = 0.5: -6*0.1/0.6*0.5 - 1 = -1.5.
    out = _reach(bartoszewicz_reach, [0.5, 0.0], [], c1.law_parameters())
    assert out[0] == pytest.approx(-1.5, rel=1e-14)
    assert out[1] == 0.0  # sgn(0) = 0 and the linear part vanishes


def _asmc_by_hand(s, khat, eps, omega, alpha, beta, norm):
    s = np.asarray(s, dtype=float)
    if norm == "euclidean":
        n = [math.hypot(s[0], s[1])] * 2
    else:
        n = [abs(s[0]), abs(s[1])]
    den = [beta[i] + math.exp(-alpha[i] * n[i]) for i in range(2)]
    reach = [-khat[i] * (s[i] + eps) / den[i] for i in range(2)]
    rate = [omega * (s[i] + eps) ** 2 / den[i] for i in range(2)]
    return np.array(reach), np.array(rate)


@pytest.mark.parametrize("norm", ["euclidean", "channel"])
@pytest.mark.parametrize(
    ("s", "khat"),
    [
        ([0.5, -3.6], [0.0, 0.0]),
        ([-0.3, 1.2], [2.0, 0.7]),
        ([-0.05, -0.05], [1.0, 1.0]),
        ([4.0, 0.0], [0.3, 5.0]),
    ],
)
def test_asmc_against_hand_computation(norm: str, s: list[float], khat: list[float]) -> None:
    ctrl = AdaptiveSMC(norm=norm)
    p = ctrl.law_parameters()
    reach_ref, rate_ref = _asmc_by_hand(s, khat, 0.05, 3.0, (0.05, 1.0), (0.1, 0.2), norm)
    np.testing.assert_allclose(_reach(asmc_reach, s, khat, p), reach_ref, rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(_reach(asmc_rate, s, khat, p), rate_ref, rtol=1e-13, atol=1e-300)
    # The dispatcher and the controller's own methods give the same.
    got = law_terms(LAW_ASMC, s[0], s[1], khat[0], khat[1], _params(p))
    np.testing.assert_allclose(got[:2], reach_ref, rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(got[2:], rate_ref, rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(
        ctrl.reach(tuple(s), tuple(khat)), reach_ref, rtol=1e-13, atol=1e-300
    )
    np.testing.assert_allclose(ctrl.rate(tuple(s), tuple(khat)), rate_ref, rtol=1e-13, atol=1e-300)


def test_asmc_norm_options_differ() -> None:
    s, khat = [0.5, -3.6], [1.0, 1.0]
    e = _reach(asmc_reach, s, khat, AdaptiveSMC(norm="euclidean").law_parameters())
    c = _reach(asmc_reach, s, khat, AdaptiveSMC(norm="channel").law_parameters())
    assert not np.allclose(e, c)


def test_asmc_equilibrium_is_minus_eps() -> None:
    p = AdaptiveSMC().law_parameters()
    s = [-0.05, -0.05]
    assert _reach(asmc_reach, s, [3.0, 4.0], p).tolist() == [0.0, 0.0]
    assert _reach(asmc_rate, s, [3.0, 4.0], p).tolist() == [0.0, 0.0]
    # At S = 0 the law still pushes (no sign function, no equilibrium at 0).
    assert np.all(_reach(asmc_reach, [0.0, 0.0], [3.0, 4.0], p) < 0)


@FAST
@given(
    small,
    small,
    st.floats(min_value=0.0, max_value=100.0),
    st.floats(min_value=0.0, max_value=100.0),
    st.sampled_from(["euclidean", "channel"]),
)
def test_asmc_rate_nonnegative_and_reach_opposes_s_plus_eps(
    s1: float, s2: float, k1: float, k2: float, norm: str
) -> None:
    p = AdaptiveSMC(norm=norm).law_parameters()
    rate = _reach(asmc_rate, [s1, s2], [k1, k2], p)
    assert np.all(rate >= 0.0)
    reach = _reach(asmc_reach, [s1, s2], [k1, k2], p)
    for s, k, r in ((s1, k1, reach[0]), (s2, k2, reach[1])):
        assert r * (s + 0.05) <= 0.0
        if k > 1e-100 and abs(s + 0.05) > 1e-100:  # away from underflow
            assert r != 0.0


def test_static_laws_have_no_state_rate() -> None:
    p = _params([8.0, 8.0, 0.1])
    assert law_terms(LAW_BLC, 1.0, -1.0, 0.0, 0.0, p)[2:] == (0.0, 0.0)
    assert law_terms(LAW_BARTOSZEWICZ, 1.0, -1.0, 0.0, 0.0, _params(np.ones(6)))[2:] == (0.0, 0.0)
    assert BoundaryLayerSMC().rate((1.0, -1.0), (0.0, 0.0)) == (0.0, 0.0)
    # The dispatcher gives the law's own reaching term.
    np.testing.assert_array_equal(
        law_terms(LAW_BLC, 0.05, -3.0, 0.0, 0.0, p)[:2],
        _reach(blc_reach, [0.05, -3.0], [], [8.0, 8.0, 0.1]),
    )


def test_unknown_law_id_gives_nan() -> None:
    assert np.isnan(law_terms(99, 0.0, 0.0, 0.0, 0.0, _params([]))[:2]).all()


def test_interpreted_and_compiled_laws_agree() -> None:
    rng = np.random.default_rng(3)
    cases = [
        (asmc_reach, AdaptiveSMC().law_parameters()),
        (asmc_rate, AdaptiveSMC(norm="channel").law_parameters()),
        (blc_reach, BoundaryLayerSMC().law_parameters()),
        (bartoszewicz_reach, controller("bartoszewicz-2").law_parameters()),
    ]
    for fn, p in cases:
        for _ in range(20):
            s = rng.normal(size=2) * 0.5
            c = rng.uniform(0, 5, size=2)
            args = (float(s[0]), float(s[1]), float(c[0]), float(c[1]), _params(p))
            np.testing.assert_allclose(fn(*args), fn.py_func(*args), rtol=1e-15, atol=0)
