"""The sliding surfaces and the equivalent control (SPEC §2) against the paper's equations.

Written here from eqs. (3)-(7) and (19)-(21): the surfaces ``s1 = (y' - y_d') + lam1 e_y``,
``s2 = (r - psi_d') + lam2 e_psi`` with ``y' = u sin psi + v cos psi``; and the defining
property of the equivalent control (eq. (13)): on the nominal plant, the rudders it returns
give ``[y'', psi''] = N_r'' + R`` with ``N_r'' = [y_d'' - lam1 (y' - y_d'), psi_d'' -
lam2 (r - psi_d')]`` (eq. (21)), where ``y''`` is differentiated by hand from eq. (7) and the
dynamics (3)-(4). The rudders are also compared with a numpy solve of the 2x2 system.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from auvsmc.control.surfaces import (
    Measured,
    NominalModel,
    control_from_reaching,
    sliding_variables,
)

value = st.floats(min_value=-5.0, max_value=5.0)
positive = st.floats(min_value=0.1, max_value=10.0)
coefficient = st.floats(min_value=-3.0, max_value=3.0)


def accelerations(v, r, psi, delta, coef, u):  # type: ignore[no-untyped-def]
    """``(y'', psi'')`` of the nominal plant, eqs. (3)-(4) and the derivative of eq. (7)."""
    a11, a12, a21, a22, b11, b12, b21, b22 = coef
    v_dot = a11 * u * v + a12 * u * r + u * u * (b11 * delta[0] + b12 * delta[1])
    r_dot = a21 * u * v + a22 * u * r + u * u * (b21 * delta[0] + b22 * delta[1])
    # y' = u sin psi + v cos psi  =>  y'' = u cos psi r + v' cos psi - v sin psi r
    y_ddot = u * math.cos(psi) * r + v_dot * math.cos(psi) - v * math.sin(psi) * r
    return y_ddot, r_dot


@given(
    v=value,
    r=value,
    psi=st.floats(-3.0, 3.0),
    y=value,
    ref=st.tuples(value, value, value, value, value, value),
    lam=st.tuples(positive, positive),
    u=positive,
)
def test_sliding_variables_are_eqs_19_20(v, r, psi, y, ref, lam, u) -> None:  # type: ignore[no-untyped-def]
    s1, s2, y_dot = sliding_variables(Measured(v, r, psi, y), ref, (lam[0], lam[1]), u)
    want_y_dot = u * math.sin(psi) + v * math.cos(psi)
    assert math.isclose(y_dot, want_y_dot, rel_tol=1e-12, abs_tol=1e-12)
    assert math.isclose(
        s1, (want_y_dot - ref[1]) + lam[0] * (y - ref[0]), rel_tol=1e-12, abs_tol=1e-11
    )
    assert math.isclose(s2, (r - ref[4]) + lam[1] * (psi - ref[3]), rel_tol=1e-12, abs_tol=1e-11)


@given(
    v=value,
    r=value,
    psi=st.floats(-1.4, 1.4),
    ref=st.tuples(value, value, value, value, value, value),
    lam=st.tuples(positive, positive),
    coef=st.tuples(*[coefficient] * 8),
    u=st.floats(0.5, 5.0),
    reach=st.tuples(value, value),
)
def test_equivalent_control_makes_the_outputs_follow_nr_plus_r(  # type: ignore[no-untyped-def]
    v, r, psi, ref, lam, coef, u, reach
) -> None:
    det_b = coef[4] * coef[7] - coef[5] * coef[6]
    assume(abs(det_b) > 0.05 and abs(math.cos(psi)) > 0.15)
    y_dot = u * math.sin(psi) + v * math.cos(psi)
    delta = control_from_reaching(
        Measured(v, r, psi, 0.0), y_dot, ref, (lam[0], lam[1]), NominalModel(coef, u), reach
    )
    nr = (ref[2] - lam[0] * (y_dot - ref[1]), ref[5] - lam[1] * (r - ref[4]))
    got = accelerations(v, r, psi, delta, coef, u)
    scale = 1.0 + max(abs(x) for x in (*nr, *reach))
    for i in (0, 1):
        assert abs(got[i] - (nr[i] + reach[i])) <= 1e-8 * scale * (1 + max(map(abs, delta)))

    # The same rudders from a linear solve of [y'', psi''] = f + G delta.
    zero = accelerations(v, r, psi, (0.0, 0.0), coef, u)
    g = np.column_stack(
        [np.subtract(accelerations(v, r, psi, e, coef, u), zero) for e in ((1, 0), (0, 1))]
    )
    want = np.linalg.solve(g, np.add(nr, reach) - np.asarray(zero))
    np.testing.assert_allclose(delta, want, rtol=1e-7, atol=1e-9 * scale)
