"""The checks of a vehicle's coefficients (SPEC §10c): what makes eqs. (1)-(4) a vehicle.

Owns three numbers a user's own coefficients are judged by, each with the field to change:
the mass matrix ``M`` of eqs. (1)-(2) must be positive definite (kinetic energy > 0 for every
motion), the input matrix ``B`` of eqs. (3)-(4) invertible and its condition number stated
(the controller inverts it, eq. (23)), and the straight-line stability index ``C'`` reported
(Fossen 2021, §16: ``C' = Y_v' (N_r' - m' x_G') - N_v' (Y_r' - m')``, stable for ``C' > 0``).
A tunnel thruster must have a moment arm.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from auvsmc.errors import InputError
from auvsmc.model.coefficients import HydrodynamicCoefficients, PlantCoefficients

__all__ = ["CONDITION_WARNING", "VehicleCheck", "check_vehicle"]

#: Above this condition number of B (in prime units) the inversion of eq. (23) amplifies the
#: model's errors and the noise that much: a warning.
CONDITION_WARNING = 1e3


class VehicleCheck(NamedTuple):
    """What the coefficients of a scenario say of the vehicle."""

    #: Condition number of B in prime units (the units do not change what is invertible).
    b_condition: float
    #: The straight-line stability index C' (prime units), or None for matrices given
    #: directly (they carry no M, so the index is det(A) there, see :attr:`stable`).
    c_prime: float | None
    #: Straight-line stable: C' > 0 (or det(A) > 0 for matrices given directly).
    stable: bool

    def lines(self) -> list[str]:
        """One line each, for ``validate``."""
        index = (
            f"C' = {self.c_prime:.4g}" if self.c_prime is not None else "det(A) from the matrices"
        )
        verdict = "stable" if self.stable else "unstable (the controller must hold the course)"
        return [f"B condition number {self.b_condition:.3g}; straight line {verdict} ({index})"]

    def warnings(self) -> list[str]:
        """What the user should know before running."""
        if self.b_condition <= CONDITION_WARNING:
            return []
        return [
            f"coefficients: B (eqs. (3)-(4)) has condition number {self.b_condition:.3g} "
            f"(> {CONDITION_WARNING:g}): the two inputs act almost alike, and the equivalent "
            "control of eq. (23) amplifies model errors and noise that much"
        ]


def check_vehicle(
    plant: PlantCoefficients,
    hydrodynamic: HydrodynamicCoefficients | None,
    prime_rows: tuple[float, float] = (1.0, 1.0),
    thrusters: tuple[int, ...] = (),
    c_factor: float = 1.0,
) -> VehicleCheck:
    """Check a vehicle's coefficients.

    Parameters
    ----------
    plant : PlantCoefficients
        The matrices A, B the loop uses (any units).
    hydrodynamic : HydrodynamicCoefficients or None
        The Table-1-form set they come from (None: matrices given directly).
    prime_rows : (float, float)
        The factors that bring B's rows to prime units (``L``, ``L²`` in SI).
    thrusters : tuple of int
        The inputs that are tunnel thrusters.
    c_factor : float
        What C computed from ``hydrodynamic`` is divided by to be C' (``(½ rho)² L⁶`` for a set
        in SI form; 1 for primes).

    Raises
    ------
    InputError
        If M is not positive definite, B is singular, or a thruster has no moment arm; the
        message names the field.
    """
    if hydrodynamic is not None:
        _check_mass(hydrodynamic)
    for j in thrusters:
        _check_arm(plant, hydrodynamic, j)
    b = np.array(plant.B, dtype=np.float64) * np.array(prime_rows)[:, None]
    if plant.b_determinant == 0.0:
        raise InputError("coefficients: b11 b22 - b12 b21 = 0, the inputs cannot steer")
    condition = float(np.linalg.cond(b))
    if hydrodynamic is None:
        a = np.array(plant.A, dtype=np.float64)
        return VehicleCheck(condition, None, bool(np.linalg.det(a) > 0.0))
    h = hydrodynamic
    c_prime = (h.Yv * (h.Nr - h.m * h.xG) - h.Nv * (h.Yr - h.m)) / c_factor
    return VehicleCheck(condition, float(c_prime), bool(c_prime > 0.0))


def _check_mass(h: HydrodynamicCoefficients) -> None:
    mass = np.array([[h.m - h.Yvdot, h.m * h.xG - h.Yrdot], [h.m * h.xG - h.Nvdot, h.Iz - h.Nrdot]])
    # x' M x > 0 for every x: the symmetric part's eigenvalues are positive.
    eigenvalues = np.linalg.eigvalsh(0.5 * (mass + mass.T))
    if not (eigenvalues > 0.0).all():
        raise InputError(
            "coefficients: the mass matrix M = [[m - Yvdot, m xG - Yrdot], [m xG - Nvdot, "
            f"Iz - Nrdot]] of eqs. (1)-(2) must be positive definite; its symmetric part has "
            f"eigenvalues {eigenvalues[0]:.4g}, {eigenvalues[1]:.4g} (check the signs of the "
            "added masses: Yvdot and Nrdot are negative)"
        )


def _check_arm(plant: PlantCoefficients, h: HydrodynamicCoefficients | None, j: int) -> None:
    if h is None:  # matrices given directly: the thruster's column of B
        if plant.B[1][j] == 0.0:
            raise InputError(
                f"coefficients.B: the thruster's column {j + 1} has no yaw moment (b2{j + 1} = 0): "
                "a thruster at the origin cannot turn the vehicle"
            )
        return
    force, moment = ("Yds", "Nds") if j == 0 else ("Ydb", "Ndb")
    if getattr(h, force) == 0.0:
        raise InputError(f"coefficients.{force}: a thruster must push (got 0)")
    if getattr(h, moment) == 0.0:
        raise InputError(
            f"coefficients.{moment}: a thruster's moment is its force times its arm x_T "
            f"(m from the origin, != 0); got 0, a thruster at the origin that cannot turn"
        )
