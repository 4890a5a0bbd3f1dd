"""Plant coefficients (SPEC §1): the two sources and the Table-1 derivation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from auvsmc import HydrodynamicCoefficients, PlantCoefficients, Scenario, plant_coefficients
from auvsmc.model.coefficients import HYDRODYNAMIC_NAMES, MATRIX_NAMES, TABLE1

# The SPEC's printed numbers (§1).
PRINTED_A = np.array([[-1.4776, -0.3083], [-1.8673, -1.2682]])
PRINTED_B = np.array([[0.2271, 0.1454], [-1.9159, 1.2112]])
TABLE1_A = np.array([[-1.4777, -0.3099], [-1.9745, -1.2745]])
TABLE1_B = np.array([[0.2253, 0.1462], [-1.9576, 1.2489]])

# Table 1 of the paper, typed in again here (normalized).
T1 = {
    "m": 0.0358, "Iz": 0.0022, "xG": -0.0014,
    "Yvdot": -0.0343, "Yrdot": -0.00178, "Nvdot": -0.00178, "Nrdot": -0.0004,
    "Yv": -0.107, "Yr": 0.01187, "Nv": -0.00769, "Nr": -0.0039,
    "Yds": 0.01241, "Ydb": 0.01241, "Nds": -0.0047, "Ndb": 0.0035,
}  # fmt: skip


def numpy_derivation(h: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """A = M^-1 F, B = M^-1 G of eqs. (1)-(2) with d1 = d2 = 0, by np.linalg.solve."""
    m, iz, xg = h["m"], h["Iz"], h["xG"]
    M = np.array([[m - h["Yvdot"], m * xg - h["Yrdot"]], [m * xg - h["Nvdot"], iz - h["Nrdot"]]])
    F = np.array([[h["Yv"], h["Yr"] - m], [h["Nv"], h["Nr"] - m * xg]])
    G = np.array([[h["Yds"], h["Ydb"]], [h["Nds"], h["Ndb"]]])
    return np.linalg.solve(M, F), np.linalg.solve(M, G)


def as_matrices(pc: PlantCoefficients) -> tuple[np.ndarray, np.ndarray]:
    return np.array(pc.A, dtype=float), np.array(pc.B, dtype=float)


def test_table1_defaults_are_the_paper_table() -> None:
    assert dict(zip(HYDRODYNAMIC_NAMES, TABLE1.as_array(), strict=True)) == T1
    assert HydrodynamicCoefficients().as_array().tolist() == list(T1.values())


def test_table1_derivation_matches_spec_printed_digits() -> None:
    A, B = as_matrices(plant_coefficients("table1"))
    np.testing.assert_allclose(A, TABLE1_A, rtol=0, atol=5e-5)
    np.testing.assert_allclose(B, TABLE1_B, rtol=0, atol=5e-5)


def test_table1_derivation_matches_independent_numpy_solve() -> None:
    A_ref, B_ref = numpy_derivation(T1)
    A, B = as_matrices(plant_coefficients("table1"))
    np.testing.assert_allclose(A, A_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(B, B_ref, rtol=0, atol=1e-12)
    # The independent computation also reproduces the SPEC's digits.
    np.testing.assert_allclose(A_ref, TABLE1_A, rtol=0, atol=5e-5)
    np.testing.assert_allclose(B_ref, TABLE1_B, rtol=0, atol=5e-5)


def test_derivation_of_modified_coefficients_matches_numpy() -> None:
    rng = np.random.default_rng(7)
    h = {k: v * (1.0 + 0.3 * rng.uniform(-1, 1)) for k, v in T1.items()}
    A_ref, B_ref = numpy_derivation(h)
    A, B = as_matrices(HydrodynamicCoefficients(**h).to_plant())
    np.testing.assert_allclose(A, A_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(B, B_ref, rtol=1e-12, atol=1e-14)


def test_printed_source_is_the_paper_matrices() -> None:
    A, B = as_matrices(plant_coefficients("printed"))
    assert A.tolist() == PRINTED_A.tolist()
    assert B.tolist() == PRINTED_B.tolist()
    assert as_matrices(plant_coefficients())[0].tolist() == PRINTED_A.tolist()
    assert PlantCoefficients().as_array().tolist() == [*PRINTED_A.ravel(), *PRINTED_B.ravel()]
    assert MATRIX_NAMES == ("a11", "a12", "a21", "a22", "b11", "b12", "b21", "b22")


def test_sources_within_six_percent_and_a21_differs_most() -> None:
    A, B = as_matrices(plant_coefficients("table1"))
    rel = np.abs(
        np.concatenate([A.ravel(), B.ravel()])
        / np.concatenate([PRINTED_A.ravel(), PRINTED_B.ravel()])
        - 1.0
    )
    assert rel.max() < 0.06
    assert int(np.argmax(rel)) == MATRIX_NAMES.index("a21")
    # a21 really differs (about 5.7 %), so the two sources are distinct.
    assert rel[2] > 0.05


def test_b_determinant() -> None:
    pc = plant_coefficients()
    assert pc.b_determinant == pytest.approx(0.2271 * 1.2112 - 0.1454 * (-1.9159), rel=1e-14)


def test_unknown_source_rejected() -> None:
    with pytest.raises(ValueError, match="printed"):
        plant_coefficients("nope")  # type: ignore[arg-type]


def test_scenario_uses_chosen_source() -> None:
    A_ref, B_ref = numpy_derivation(T1)
    sc = Scenario(coefficients="table1")
    np.testing.assert_allclose(
        sc.packed.coef_nominal, [*A_ref.ravel(), *B_ref.ravel()], rtol=0, atol=1e-12
    )
    assert Scenario().packed.coef_nominal.tolist() == [*PRINTED_A.ravel(), *PRINTED_B.ravel()]


# A mass matrix built to be exactly singular (binary fractions, so every product is exact):
# M = [[m - Yvdot, m xG - Yrdot], [m xG - Nvdot, Iz - Nrdot]] = [[1, 1], [1, 1]], det M = 0.
SINGULAR_M = {"m": 0.5, "Yvdot": -0.5, "Iz": 0.25, "Nrdot": -0.75, "xG": 0.5}


def test_singular_mass_matrix_is_rejected_with_the_equation() -> None:
    h = {**T1, **SINGULAR_M, "Yrdot": -0.75, "Nvdot": -0.75}
    with pytest.raises(ValueError, match=r"mass matrix M = .* of eqs\. \(1\)-\(2\) is singular"):
        HydrodynamicCoefficients(**h).to_plant()


def test_negative_mass_matrix_determinant_is_still_solved() -> None:
    # M = [[1, 2], [1, 1]]: det M = -1, invertible; the derivation must not reject it.
    h = {**T1, **SINGULAR_M, "Yrdot": -1.75, "Nvdot": -0.75}
    A_ref, B_ref = numpy_derivation(h)
    A, B = as_matrices(HydrodynamicCoefficients(**h).to_plant())
    np.testing.assert_allclose(A, A_ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B, B_ref, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_non_finite_coefficients_are_rejected_naming_the_field(value: float) -> None:
    finite = "Input should be a finite number"
    with pytest.raises(ValidationError, match=rf"\nYv\n  {finite}"):
        HydrodynamicCoefficients(Yv=value)
    with pytest.raises(ValidationError, match=rf"\nxG\n  {finite}"):
        HydrodynamicCoefficients(xG=value)
    with pytest.raises(ValidationError, match=rf"\nB\.0\.1\n  {finite}"):
        PlantCoefficients(B=((0.2, value), (-1.9, 1.2)))
    with pytest.raises(ValidationError, match=rf"\nA\.0\.0\n  {finite}"):
        PlantCoefficients(A=((value, -0.3), (-1.9, -1.3)))
