"""Every registered reaching law against its cited equation, written here in plain math.

Each ``formula_*`` function below is the equation of the paper or reference the law cites,
transcribed independently of :mod:`auvsmc.control.laws` (no package function is used): it
returns ``(R1, R2, rate1, rate2)`` for sliding variables ``s``, controller state ``c`` and the
controller's parameters. The tests compare it with the controller's ``reach`` and ``rate``
(the compiled law reached through the controller object) over Hypothesis-drawn values, and
with the closed loop's first sample. :func:`test_every_registered_law_has_a_formula` fails as
soon as a law is registered without a formula here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from auvsmc import controller, controller_names, paper_scenario, simulate
from auvsmc.control.laws import law_terms


def sign(z: float) -> float:
    """sgn with sgn(0) = 0 (SPEC §3)."""
    return (z > 0) - (z < 0)


def formula_asmc(s: tuple[float, float], c: tuple[float, float], m: Any) -> tuple[float, ...]:
    # Eqs. (26), (28), (29): R_i = -Khat_i (s_i + eps) / (beta_i + exp(-alpha_i ||S||)),
    # Khat_i' = omega (s_i + eps)^2 / (beta_i + exp(-alpha_i ||S||)); ||S|| the Euclidean norm
    # (eq. 26, 29) or the channel's |s_i| (eqs. 27-28). Options against drift: leakage
    # -sigma Khat_i; no adaptation term while ||S + eps|| <= dead_zone; no growth at k_max.
    eps, omega = m.eps, m.omega
    norm = [math.hypot(s[0], s[1])] * 2 if m.norm == "euclidean" else [abs(s[0]), abs(s[1])]
    out_r, out_k = [], []
    e = [s[0] + eps, s[1] + eps]
    in_dead_zone = m.dead_zone > 0 and math.hypot(e[0], e[1]) <= m.dead_zone
    for i in range(2):
        den = m.beta[i] + math.exp(-m.alpha[i] * norm[i])
        out_r.append(-c[i] * e[i] / den)
        rate = 0.0 if in_dead_zone else omega * e[i] ** 2 / den
        rate -= m.sigma * c[i]
        if c[i] >= m.k_max and rate > 0:
            rate = 0.0
        out_k.append(rate)
    return (*out_r, *out_k)


def formula_blc(s: tuple[float, float], c: tuple[float, float], m: Any) -> tuple[float, ...]:
    # Eqs. (23)-(24): R_i = -k_i sat(s_i / Phi), sat(z) = z for |z| <= 1, sgn(z) otherwise.
    def sat(z: float) -> float:
        return z if abs(z) <= 1 else float(sign(z))

    return (-m.k[0] * sat(s[0] / m.phi), -m.k[1] * sat(s[1] / m.phi), 0.0, 0.0)


def formula_bartoszewicz(
    s: tuple[float, float], c: tuple[float, float], m: Any
) -> tuple[float, ...]:
    # Bartoszewicz (2015), eq. (37): R_i = -k1 s0 / (s0 + |s_i|) s_i - k2 sgn(s_i).
    return (
        *(-m.k1[i] * m.s0[i] / (m.s0[i] + abs(s[i])) * s[i] - m.k2[i] * sign(s[i]) for i in (0, 1)),
        0.0,
        0.0,
    )


def formula_constant_rate(
    s: tuple[float, float], c: tuple[float, float], m: Any
) -> tuple[float, ...]:
    # Hung, Gao & Hung (1993), constant rate: s' = -k sgn(s).
    return (-m.k[0] * sign(s[0]), -m.k[1] * sign(s[1]), 0.0, 0.0)


def formula_constant_proportional(
    s: tuple[float, float], c: tuple[float, float], m: Any
) -> tuple[float, ...]:
    # Hung, Gao & Hung (1993), constant plus proportional rate: s' = -k sgn(s) - q s.
    return (*(-m.k[i] * sign(s[i]) - m.q[i] * s[i] for i in (0, 1)), 0.0, 0.0)


def formula_power_rate(s: tuple[float, float], c: tuple[float, float], m: Any) -> tuple[float, ...]:
    # Hung, Gao & Hung (1993), power rate: s' = -k |s|^a sgn(s), 0 < a < 1.
    return (*(-m.k[i] * abs(s[i]) ** m.a * sign(s[i]) for i in (0, 1)), 0.0, 0.0)


def formula_exponential(
    s: tuple[float, float], c: tuple[float, float], m: Any
) -> tuple[float, ...]:
    # Fallaha, Saad, Kanaan & Al-Haddad (2011): s' = -k / N(s) sgn(s),
    # N(s) = delta0 + (1 - delta0) exp(-alpha |s|^p) (p is called q here).
    def big_n(z: float) -> float:
        return m.delta0 + (1 - m.delta0) * math.exp(-m.alpha * abs(z) ** m.q)

    return (*(-m.k[i] / big_n(s[i]) * sign(s[i]) for i in (0, 1)), 0.0, 0.0)


def formula_super_twisting(
    s: tuple[float, float], c: tuple[float, float], m: Any
) -> tuple[float, ...]:
    # Levant (1993): s' = -k1 |s|^(1/2) sgn(s) + w, w' = -k2 sgn(s).
    return (
        *(-m.k1[i] * abs(s[i]) ** 0.5 * sign(s[i]) + c[i] for i in (0, 1)),
        *(-m.k2[i] * sign(s[i]) for i in (0, 1)),
    )


Formula = Callable[[tuple[float, float], tuple[float, float], Any], tuple[float, ...]]

#: Registry name -> its independent formula.
FORMULAS: dict[str, Formula] = {
    "asmc": formula_asmc,
    "blc": formula_blc,
    "bartoszewicz-1": formula_bartoszewicz,
    "bartoszewicz-2": formula_bartoszewicz,
    "constant-rate": formula_constant_rate,
    "constant-proportional": formula_constant_proportional,
    "power-rate": formula_power_rate,
    "exponential": formula_exponential,
    "super-twisting": formula_super_twisting,
}

# --- strategies -------------------------------------------------------------------------------

gain = st.floats(min_value=0.0, max_value=50.0)
positive = st.floats(min_value=1e-3, max_value=50.0)
unit = st.floats(min_value=0.01, max_value=0.99)
pair = st.tuples(gain, gain)
positive_pair = st.tuples(positive, positive)
# Sliding variables: exact zeros, tiny and large values, both signs.
sliding = st.one_of(
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 0.05, -0.05]),
    st.floats(min_value=-20.0, max_value=20.0, allow_nan=False),
)
state_value = st.floats(min_value=-50.0, max_value=50.0)

#: Registry name -> strategy of keyword parameters ({} keeps the registry's values).
PARAMETERS: dict[str, st.SearchStrategy[dict[str, Any]]] = {
    "asmc": st.fixed_dictionaries(
        {
            "eps": positive,
            "omega": positive,
            "alpha": positive_pair,
            "beta": positive_pair,
            "norm": st.sampled_from(["euclidean", "channel"]),
        },
        optional={
            "sigma": st.floats(min_value=0.0, max_value=5.0),
            "dead_zone": st.floats(min_value=0.0, max_value=2.0),
            "k_max": st.one_of(st.just(math.inf), positive),
        },
    ),
    "blc": st.fixed_dictionaries({"k": pair, "phi": positive}),
    "bartoszewicz-1": st.one_of(
        st.just({}), st.fixed_dictionaries({"k1": pair, "k2": pair, "s0": positive_pair})
    ),
    "bartoszewicz-2": st.one_of(
        st.just({}), st.fixed_dictionaries({"k1": pair, "k2": pair, "s0": positive_pair})
    ),
    "constant-rate": st.fixed_dictionaries({"k": pair}),
    "constant-proportional": st.fixed_dictionaries({"k": pair, "q": pair}),
    "power-rate": st.fixed_dictionaries({"k": pair, "a": unit}),
    "exponential": st.fixed_dictionaries(
        {"k": pair, "delta0": unit, "alpha": positive, "q": st.floats(0.1, 3.0)}
    ),
    "super-twisting": st.fixed_dictionaries({"k1": positive_pair, "k2": positive_pair}),
}


def assert_close(got: tuple[float, ...], want: tuple[float, ...], what: str) -> None:
    for i, (g, w) in enumerate(zip(got, want, strict=True)):
        assert math.isclose(g, w, rel_tol=1e-9, abs_tol=1e-12), f"{what}[{i}]: {g!r} != {w!r}"


def test_every_registered_law_has_a_formula() -> None:
    assert set(FORMULAS) == set(controller_names())
    assert set(PARAMETERS) == set(controller_names())


def test_bartoszewicz_registry_cases_are_the_papers() -> None:
    # Section 5 of the paper: case 1 k1 = 6, k2 = 1, s0 = 0.1; case 2 k1 = 15, k2 = 0.2, s0 = 1.
    one, two = controller("bartoszewicz-1"), controller("bartoszewicz-2")
    assert (one.k1, one.k2, one.s0) == ((6.0, 6.0), (1.0, 1.0), (0.1, 0.1))
    assert (two.k1, two.k2, two.s0) == ((15.0, 15.0), (0.2, 0.2), (1.0, 1.0))


@pytest.mark.parametrize("name", sorted(FORMULAS))
@given(data=st.data())
def test_reach_and_rate_follow_the_cited_equation(name: str, data: st.DataObject) -> None:
    ctrl = controller(name, **data.draw(PARAMETERS[name], label="parameters"))
    s = data.draw(st.tuples(sliding, sliding), label="s")
    if ctrl.state_names:
        c = data.draw(st.tuples(state_value, state_value), label="state")
        if name == "asmc":  # Khat >= 0 (eq. 29 never lowers it from Khat(0) >= 0)
            c = (abs(c[0]), abs(c[1]))
    else:
        c = (0.0, 0.0)
    want = FORMULAS[name](s, c, ctrl)
    assert_close(ctrl.reach(s, c), want[:2], f"{name}.reach")
    assert_close(ctrl.rate(s, c), want[2:], f"{name}.rate")


# --- the closed loop's first sample -------------------------------------------------------------

TS = 1e-5
#: Nonzero initial states, so that every term of the stateful laws acts at t = 0.
INITIAL_STATE = {"asmc": {"k_hat0": (2.0, 3.0)}, "super-twisting": {}}


@pytest.mark.parametrize("engine", ["compiled", "python"])
@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_first_closed_loop_sample_follows_the_equation(name: str, engine: str) -> None:
    # On the exact nominal plant (no noise, variation or disturbance) the equivalent control
    # makes S' = R(S_0) on the first sample, so the forward difference of S over one small
    # sample is R(S_0) up to O(Ts); a stateful law's state moves by exactly Ts c'(S_0)
    # (forward Euler, SPEC §3).
    ctrl = controller(name, **INITIAL_STATE.get(name, {}))
    sc = paper_scenario(noise=False, disturbance=False, variation=False, duration=4 * TS, ts=TS)
    res = simulate(sc, ctrl, seed=0, engine=engine)
    assert res.ok, res.message
    s0 = (float(res.s_1[0]), float(res.s_2[0]))
    c0 = tuple(float(res[n][0]) for n in ctrl.state_names) + (0.0,) * (2 - len(ctrl.state_names))
    want = FORMULAS[name](s0, c0, ctrl)  # type: ignore[arg-type]
    slope = ((res.s_1[1] - res.s_1[0]) / TS, (res.s_2[1] - res.s_2[0]) / TS)
    for i in (0, 1):
        assert abs(slope[i] - want[i]) <= 1e-3 * (1.0 + abs(want[i])), (i, slope[i], want[i])
    for i, state in enumerate(ctrl.state_names):
        np.testing.assert_allclose(res[state][1], c0[i] + TS * want[2 + i], rtol=1e-12)


# --- cases the random draws can miss (found by mutation testing, tests/MUTANTS.md) -------------


@pytest.mark.parametrize("law", [-1, 8, 99])
def test_unknown_law_ids_give_nan_and_no_state_rate(law: int) -> None:
    p = (1.0,) * 12
    r1, r2, rate1, rate2 = law_terms(law, 0.3, -0.2, 0.0, 0.0, p)
    assert math.isnan(r1) and math.isnan(r2)
    assert (rate1, rate2) == (0.0, 0.0)


@pytest.mark.parametrize(
    ("s", "dead_zone"),
    [
        # |e1| inside the dead zone but ||e|| outside: adaptation goes on (the norm decides).
        ((0.05, 0.75), 0.5),
        ((0.75, 0.05), 0.5),
        # both channels inside, norm outside: 0.4^2 + 0.4^2 > 0.5^2.
        ((0.35, 0.35), 0.5),
        # norm inside: no adaptation on either channel.
        ((0.2, -0.3), 0.5),
        ((-0.05, -0.05), 0.5),
    ],
)
def test_asmc_dead_zone_is_on_the_norm_of_s_plus_eps(
    s: tuple[float, float], dead_zone: float
) -> None:
    ctrl = controller("asmc", dead_zone=dead_zone, sigma=0.25)
    c = (1.0, 2.0)
    want = formula_asmc(s, c, ctrl)
    assert_close(ctrl.rate(s, c), want[2:], "asmc.rate")
    e = math.hypot(s[0] + ctrl.eps, s[1] + ctrl.eps)
    if e <= dead_zone:  # only the leakage is left
        assert_close(ctrl.rate(s, c), (-0.25 * c[0], -0.25 * c[1]), "asmc.rate in dead zone")
    else:
        assert all(r > -0.25 * ci for r, ci in zip(ctrl.rate(s, c), c, strict=True))


@pytest.mark.parametrize("at_bound", [(3.0, 3.0), (3.0, 1.0), (1.0, 3.0)])
def test_asmc_projection_stops_growth_at_k_max_exactly(at_bound: tuple[float, float]) -> None:
    # "No growth once Khat >= k_max": a gain sitting exactly at k_max does not grow.
    ctrl = controller("asmc", k_max=3.0)
    s = (0.4, -0.6)
    rate = ctrl.rate(s, at_bound)
    assert_close(rate, formula_asmc(s, at_bound, ctrl)[2:], "asmc.rate")
    for r, c in zip(rate, at_bound, strict=True):
        assert (r == 0.0) if c >= 3.0 else (r > 0.0)
