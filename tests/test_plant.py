"""Plant right-hand side, eqs. (3)-(7), and parameter variation, eq. (39) (SPEC §1, §4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import HydrodynamicCoefficients, ParameterVariation, plant_coefficients
from auvsmc.model.coefficients import HYDRODYNAMIC_NAMES, MATRIX_NAMES, TABLE1
from auvsmc.model.parts import CoefficientVariation
from auvsmc.model.plant import (
    VARY_HYDRODYNAMIC,
    VARY_MATRICES,
    Forcing,
    VariationTables,
    effective_coefficients,
    plant_derivative,
)

NOMINAL = plant_coefficients().as_array()


def _rhs(x, ds, db, coef, u, d_v, d_r, cx, cy) -> np.ndarray:
    """plant_derivative on a state array, as an array."""
    forcing = Forcing(d_v, d_r, cx, cy)
    return np.array(plant_derivative(x[0], x[1], x[2], (ds, db), coef, u, forcing))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_plant_derivative_matches_equations_3_to_7(seed: int) -> None:
    rng = np.random.default_rng(seed)
    v, r, psi, x_n, y = rng.normal(size=5) * np.array([0.5, 0.5, 1.0, 3.0, 2.0])
    ds, db = rng.normal(size=2) * 0.3
    d_v, d_r = rng.normal(size=2)
    cx, cy = rng.normal(size=2) * 0.1
    u = 3.0
    (a11, a12), (a21, a22) = plant_coefficients().A
    (b11, b12), (b21, b22) = plant_coefficients().B
    expected = [
        a11 * u * v + a12 * u * r + b11 * u**2 * ds + b12 * u**2 * db + d_v,  # (3)
        a21 * u * v + a22 * u * r + b21 * u**2 * ds + b22 * u**2 * db + d_r,  # (4)
        r,  # (5)
        u * math.cos(psi) - v * math.sin(psi) + cx,  # (6) + current
        u * math.sin(psi) + v * math.cos(psi) + cy,  # (7) + current
    ]
    out = _rhs([v, r, psi, x_n, y], ds, db, NOMINAL, u, d_v, d_r, cx, cy)
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-14)
    # Without disturbance and current: the plain eqs. (3)-(7); the position never enters.
    out2 = _rhs([v, r, psi, x_n + 10.0, y - 5.0], ds, db, NOMINAL, u, 0.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(
        out2, np.array(expected) - [d_v, d_r, 0, cx, cy], rtol=1e-13, atol=1e-14
    )


def _coefficients_at(
    t: float, variation: ParameterVariation, mode: int, base: np.ndarray
) -> np.ndarray:
    tables = variation.tables()
    work = np.empty(tables[3].shape[0] + 15)
    out = np.empty(8)
    effective_coefficients(t, VariationTables(mode, base, *tables), work, out)
    return out


@pytest.mark.parametrize("t", [0.0, 0.7, 3.14159, 5.0, 12.3, 19.99])
def test_paper_variation_of_matrices(t: float) -> None:
    # Eq. (39): every a_ij, b_ij times 1 + 0.5 sin(0.5 t).
    got = _coefficients_at(t, ParameterVariation(), VARY_MATRICES, NOMINAL)
    np.testing.assert_allclose(got, NOMINAL * (1.0 + 0.5 * math.sin(0.5 * t)), rtol=1e-14, atol=0)


def test_variation_subset_phase_and_offset() -> None:
    var = ParameterVariation(
        amplitude=0.2, omega=1.5, phase=0.3, offset=0.1, coefficients=("a21", "b12")
    )
    t = 2.2
    expected = NOMINAL.copy()
    for name in ("a21", "b12"):
        j = MATRIX_NAMES.index(name)
        expected[j] *= 1.0 + 0.1 + 0.2 * math.sin(1.5 * t + 0.3)
    got = _coefficients_at(t, var, VARY_MATRICES, NOMINAL)
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=0)


@pytest.mark.parametrize("t", [0.3, 2.2, 7.9])
def test_variation_with_several_oscillators(t: float) -> None:
    # Eq. (39) per coefficient, p_j (1 + offset_j + a_j sin(omega_j t + phase_j)), with three
    # distinct oscillators (b12 shares a11's), a default-varied a12 and three nominal ones.
    own = {  # name: (amplitude, omega, phase, offset)
        "a11": (0.2, 1.5, 0.3, 0.1),
        "a22": (0.4, 0.7, -1.0, 0.0),
        "b21": (0.1, 3.0, 2.0, -0.2),
        "b12": (0.3, 1.5, 0.3, 0.0),
    }
    var = ParameterVariation(
        amplitude=0.25,
        omega=0.9,
        phase=0.5,
        coefficients=("a12",),
        per_coefficient={
            name: CoefficientVariation(amplitude=a, omega=w, phase=ph, offset=off)
            for name, (a, w, ph, off) in own.items()
        },
    )
    expected = NOMINAL.copy()
    for name, (a, w, ph, off) in [*own.items(), ("a12", (0.25, 0.9, 0.5, 0.0))]:
        expected[MATRIX_NAMES.index(name)] *= 1.0 + off + a * math.sin(w * t + ph)
    got = _coefficients_at(t, var, VARY_MATRICES, NOMINAL)
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=0)
    for name in ("a21", "b11", "b22"):  # not varied
        assert got[MATRIX_NAMES.index(name)] == NOMINAL[MATRIX_NAMES.index(name)]


@pytest.mark.parametrize("t", [0.0, 1.0, 4.5, 17.0])
def test_table1_variation_rederives_matrices(t: float) -> None:
    factor = 1.0 + 0.5 * math.sin(0.5 * t)
    var = ParameterVariation(target="table1")
    got = _coefficients_at(t, var, VARY_HYDRODYNAMIC, TABLE1.as_array())
    scaled = HydrodynamicCoefficients(
        **{name: getattr(TABLE1, name) * factor for name in HYDRODYNAMIC_NAMES}
    )
    np.testing.assert_allclose(got, scaled.to_plant().as_array(), rtol=1e-13, atol=1e-15)
    # Independent: eqs. (1)-(2) solved by numpy for the scaled Table 1.
    h = {name: getattr(TABLE1, name) * factor for name in HYDRODYNAMIC_NAMES}
    m, iz, xg = h["m"], h["Iz"], h["xG"]
    M = np.array([[m - h["Yvdot"], m * xg - h["Yrdot"]], [m * xg - h["Nvdot"], iz - h["Nrdot"]]])
    F = np.array([[h["Yv"], h["Yr"] - m], [h["Nv"], h["Nr"] - m * xg]])
    G = np.array([[h["Yds"], h["Ydb"]], [h["Nds"], h["Ndb"]]])
    ref = np.concatenate([np.linalg.solve(M, F).ravel(), np.linalg.solve(M, G).ravel()])
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)


def test_table1_variation_at_zero_phase_is_nominal_table1() -> None:
    got = _coefficients_at(
        0.0, ParameterVariation(target="table1"), VARY_HYDRODYNAMIC, TABLE1.as_array()
    )
    np.testing.assert_allclose(got, plant_coefficients("table1").as_array(), rtol=1e-14)


def test_unknown_variation_name_rejected() -> None:
    with pytest.raises(ValueError, match="a11"):
        ParameterVariation(coefficients=("a13",))
