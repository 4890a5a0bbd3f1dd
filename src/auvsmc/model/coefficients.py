"""Plant coefficients of the horizontal-plane AUV model (SPEC §1, paper eqs. (1)-(4), Table 1).

Two sources give the matrices ``A = [a_ij]`` and ``B = [b_ij]`` of eqs. (3)-(4):

* ``printed`` (default): the matrices printed under eq. (7) of the paper.
* ``table1``: derived from the normalized hydrodynamic coefficients of Table 1 through
  eqs. (1)-(2) with the drag terms d1 = d2 = 0 (Remark 1).

The derivation is one compiled function, :func:`matrices_from_hydrodynamic`, shared by the
static derivation here and by the time-varying plant (variation of the Table-1 coefficients).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field, model_validator

from auvsmc._jit import jit_inline
from auvsmc.errors import InputError
from auvsmc.model.bounds import STRICT_NUMBERS, FromList

__all__ = [
    "HYDRODYNAMIC_NAMES",
    "MATRIX_NAMES",
    "TABLE1",
    "CoefficientForm",
    "CoefficientTuple",
    "HydrodynamicCoefficients",
    "PlantCoefficients",
    "matrices_from_hydrodynamic",
    "plant_coefficients",
]

#: The eight plant coefficients as plain numbers, ``(a11, a12, a21, a22, b11, b12, b21, b22)``:
#: the form the compiled loop passes around (numba keeps tuples in registers).
CoefficientTuple = tuple[float, float, float, float, float, float, float, float]

#: Order of the eight plant coefficients in every packed array.
MATRIX_NAMES = ("a11", "a12", "a21", "a22", "b11", "b12", "b21", "b22")


def coefficient_scale(length: float) -> NDArray[np.float64]:
    """The factors that make ``a11 ... b22`` (in the order of :data:`MATRIX_NAMES`) dimensional
    for a hull of ``length`` L (m): ``(1/L, 1, 1/L², 1/L, 1/L, 1/L, 1/L², 1/L²)`` (SPEC §10b).

    ``length = 1`` gives ones (multiplying by 1 changes no bit).

    Examples
    --------
    >>> coefficient_scale(2.0).tolist()
    [0.5, 1.0, 0.25, 0.5, 0.5, 0.5, 0.25, 0.25]
    """
    inv = 1.0 / length
    inv2 = inv * inv
    return np.array([inv, 1.0, inv2, inv, inv, inv, inv2, inv2], dtype=np.float64)


#: Order of the fifteen Table-1 quantities in every packed array.
HYDRODYNAMIC_NAMES = (
    "m", "Iz", "xG", "Yvdot", "Yrdot", "Nvdot", "Nrdot",
    "Yv", "Yr", "Nv", "Nr", "Yds", "Ydb", "Nds", "Ndb",
)  # fmt: skip
#: The power k of L in each quantity's SI factor ½ rho L^k (``xG``: L itself).
_HYDRODYNAMIC_POWERS = (3, 5, 1, 3, 4, 4, 5, 2, 3, 3, 4, 2, 2, 3, 3)


@jit_inline
def matrices_from_hydrodynamic(h: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Solve eqs. (1)-(2) for the accelerations: ``A = M^-1 F``, ``B = M^-1 G``.

    Parameters
    ----------
    h : ndarray, shape (15,)
        Hydrodynamic quantities in the order of :data:`HYDRODYNAMIC_NAMES` (normalized).
    out : ndarray, shape (8,)
        Receives ``a11, a12, a21, a22, b11, b12, b21, b22``.

    Notes
    -----
    ``M = [[m - Yv', m xG - Yr'], [m xG - Nv', Iz - Nr']]``,
    ``F = [[Yv, Yr - m], [Nv, Nr - m xG]]``, ``G = [[Yds, Ydb], [Nds, Ndb]]``; the drag terms
    d1, d2 of (1)-(2) are dropped (Remark 1).
    """
    m, iz, xg = h[0], h[1], h[2]
    m11 = m - h[3]
    m12 = m * xg - h[4]
    m21 = m * xg - h[5]
    m22 = iz - h[6]
    det = m11 * m22 - m12 * m21
    i11 = m22 / det
    i12 = -m12 / det
    i21 = -m21 / det
    i22 = m11 / det
    f11, f12, f21, f22 = h[7], h[8] - m, h[9], h[10] - m * xg
    g11, g12, g21, g22 = h[11], h[12], h[13], h[14]
    out[0] = i11 * f11 + i12 * f21
    out[1] = i11 * f12 + i12 * f22
    out[2] = i21 * f11 + i22 * f21
    out[3] = i21 * f12 + i22 * f22
    out[4] = i11 * g11 + i12 * g21
    out[5] = i11 * g12 + i12 * g22
    out[6] = i21 * g11 + i22 * g21
    out[7] = i21 * g12 + i22 * g22


class HydrodynamicCoefficients(BaseModel):
    """Normalized mass and hydrodynamic coefficients of the vehicle (paper Table 1).

    The defaults are the values of Table 1. ``Yvdot`` stands for Y_v-dot (added mass), and
    so on; ``Yds``/``Ydb`` are the stern/bow rudder sway-force derivatives.

    ``form = "prime"`` (default): SNAME primes at ``L = 1``, as Table 1. ``form = "SI"`` (only
    for an SI vehicle, SPEC §10c): every quantity dimensional and given (kg, kg·m², m; the
    force and moment derivatives of eqs. (1)-(2) with ``u`` explicit: ``Yv`` in kg/m, ``Yr``,
    ``Nv`` in kg, ``Nr`` in kg·m, a rudder's ``Yd`` in kg/m and ``Nd`` in kg per rad; a
    thruster's ``Yd`` in N and ``Nd`` in N·m per unit command).
    """

    model_config = STRICT_NUMBERS

    form: Literal["prime", "SI"] = Field(
        "prime", description="'prime' (SNAME primes at L = 1, as Table 1) or 'SI' (dimensional)"
    )

    m: float = Field(0.0358, gt=0, description="mass (normalized)")
    Iz: float = Field(0.0022, gt=0, description="yaw moment of inertia (normalized)")
    xG: float = Field(-0.0014, description="x coordinate of the centre of gravity")
    Yvdot: float = Field(
        -0.0343, description="added mass Y_v-dot: sway force per sway acceleration (normalized)"
    )
    Yrdot: float = Field(
        -0.00178, description="added mass Y_r-dot: sway force per yaw acceleration (normalized)"
    )
    Nvdot: float = Field(
        -0.00178, description="added inertia N_v-dot: yaw moment per sway acceleration (normalized)"
    )
    Nrdot: float = Field(
        -0.0004, description="added inertia N_r-dot: yaw moment per yaw acceleration (normalized)"
    )
    Yv: float = Field(-0.107, description="sway force per sway velocity Y_v (normalized)")
    Yr: float = Field(0.01187, description="sway force per yaw rate Y_r (normalized)")
    Nv: float = Field(-0.00769, description="yaw moment per sway velocity N_v (normalized)")
    Nr: float = Field(-0.0039, description="yaw moment per yaw rate N_r (normalized)")
    Yds: float = Field(
        0.01241, description="sway force per stern rudder angle Y_delta_s (normalized, per rad)"
    )
    Ydb: float = Field(
        0.01241, description="sway force per bow rudder angle Y_delta_b (normalized, per rad)"
    )
    Nds: float = Field(
        -0.0047, description="yaw moment per stern rudder angle N_delta_s (normalized, per rad)"
    )
    Ndb: float = Field(
        0.0035, description="yaw moment per bow rudder angle N_delta_b (normalized, per rad)"
    )

    @model_validator(mode="after")
    def _complete(self) -> HydrodynamicCoefficients:
        missing = [n for n in HYDRODYNAMIC_NAMES if n not in self.model_fields_set]
        if self.form == "SI" and missing:
            raise InputError(
                f"coefficients.{missing[0]}: a set in SI form gives every quantity (Table 1's "
                f"are primes); missing: {', '.join(missing)}"
            )
        return self

    def as_array(self) -> NDArray[np.float64]:
        """The fifteen values in the order of :data:`HYDRODYNAMIC_NAMES`."""
        return np.array([getattr(self, name) for name in HYDRODYNAMIC_NAMES], dtype=np.float64)

    def dimensional(self, length: float, density: float) -> HydrodynamicCoefficients:
        """This prime set in SI for a hull of ``length`` L (m) in water of ``density`` rho
        (kg/m³), in the form of eqs. (3)-(4) with ``u`` explicit (SPEC §10b).

        Each quantity is multiplied by ``½ rho L^k`` (``xG`` by ``L``): ``k = 3`` for ``m`` and
        ``Yvdot``, 4 for ``Yrdot``, ``Nvdot``, 5 for ``Iz``, ``Nrdot``; 2 for ``Yv``, ``Yds``,
        ``Ydb``, 3 for ``Yr``, ``Nv``, ``Nds``, ``Ndb``, 4 for ``Nr``. The matrices it derives
        (:meth:`to_plant`) are the prime ones made dimensional by ``L``
        (:meth:`PlantCoefficients.dimensional`), to rounding.
        """
        q = 0.5 * density
        powers = dict(zip(HYDRODYNAMIC_NAMES, _HYDRODYNAMIC_POWERS, strict=True))
        values = {
            name: getattr(self, name) * (length if name == "xG" else q * length**k)
            for name, k in powers.items()
        }
        return HydrodynamicCoefficients(form="SI", **values)

    def to_plant(self) -> PlantCoefficients:
        """Derive ``A`` and ``B`` through eqs. (1)-(2) (d1 = d2 = 0)."""
        det = (self.m - self.Yvdot) * (self.Iz - self.Nrdot) - (self.m * self.xG - self.Yrdot) * (
            self.m * self.xG - self.Nvdot
        )
        if det == 0.0:
            raise InputError(
                "coefficients: the mass matrix M = [[m - Yvdot, m xG - Yrdot], "
                "[m xG - Nvdot, Iz - Nrdot]] of eqs. (1)-(2) is singular"
            )
        out = np.empty(8)
        matrices_from_hydrodynamic(self.as_array(), out)
        return PlantCoefficients(
            A=((out[0], out[1]), (out[2], out[3])), B=((out[4], out[5]), (out[6], out[7]))
        )


#: Table 1 of the paper.
TABLE1 = HydrodynamicCoefficients()

Row2 = Annotated[tuple[float, float], FromList]
Matrix2 = Annotated[tuple[Row2, Row2], FromList]


class PlantCoefficients(BaseModel):
    """The matrices of eqs. (3)-(4): ``[v', r'] = u A [v, r] + u^2 B [delta_s, delta_b]``.

    Defaults are the matrices printed in the paper (SPEC §1, source ``printed``).
    """

    model_config = STRICT_NUMBERS

    A: Matrix2 = Field(
        ((-1.4776, -0.3083), (-1.8673, -1.2682)),
        description="state matrix [[a11, a12], [a21, a22]] of eqs. (3)-(4) (per time unit)",
    )
    B: Matrix2 = Field(
        ((0.2271, 0.1454), (-1.9159, 1.2112)),
        description="input matrix [[b11, b12], [b21, b22]] of eqs. (3)-(4) (per rad)",
    )

    def as_array(self) -> NDArray[np.float64]:
        """The eight values in the order of :data:`MATRIX_NAMES`."""
        return np.array([*self.A[0], *self.A[1], *self.B[0], *self.B[1]], dtype=np.float64)

    def as_tuple(self) -> CoefficientTuple:
        """The eight values in the order of :data:`MATRIX_NAMES`, as plain floats (the form the
        compiled functions take)."""
        (a11, a12), (a21, a22) = self.A
        (b11, b12), (b21, b22) = self.B
        return (
            float(a11), float(a12), float(a21), float(a22),
            float(b11), float(b12), float(b21), float(b22),
        )  # fmt: skip

    def dimensional(self, length: float) -> PlantCoefficients:
        """These prime matrices for a hull of ``length`` L (m): ``a11, a22, b1j`` over L,
        ``a21, b2j`` over L², ``a12`` as it is (SPEC §10b; :mod:`auvsmc.model.units`).

        Examples
        --------
        >>> PlantCoefficients().dimensional(2.0).A[1][0]
        -0.466825
        """
        a = self.as_array() * coefficient_scale(length)
        return PlantCoefficients(A=((a[0], a[1]), (a[2], a[3])), B=((a[4], a[5]), (a[6], a[7])))

    @property
    def b_determinant(self) -> float:
        """``b11 b22 - b12 b21``; the control matrix B_n of eq. (18) is singular if it is 0."""
        return self.B[0][0] * self.B[1][1] - self.B[0][1] * self.B[1][0]


CoefficientSource = Literal["printed", "table1"]
#: Every form a scenario takes its coefficients in (a named source or a set of values).
CoefficientForm = CoefficientSource | PlantCoefficients | HydrodynamicCoefficients


def plant_coefficients(
    source: CoefficientSource | PlantCoefficients | HydrodynamicCoefficients = "printed",
) -> PlantCoefficients:
    """The plant coefficients (A, B) of one of the two sources of SPEC §1, or of a set of
    coefficients in either form (the forms :class:`~auvsmc.model.scenario.Scenario` takes).

    Parameters
    ----------
    source : {"printed", "table1"} or PlantCoefficients or HydrodynamicCoefficients
        ``printed`` (default): the matrices printed in the paper; ``table1``: derived from
        Table 1 through eqs. (1)-(2); a :class:`PlantCoefficients` is returned as it is, a
        :class:`HydrodynamicCoefficients` set is derived through eqs. (1)-(2)
        (:meth:`HydrodynamicCoefficients.to_plant`).

    Examples
    --------
    >>> round(plant_coefficients("table1").A[1][0], 4)
    -1.9745
    >>> plant_coefficients(TABLE1) == plant_coefficients("table1")
    True
    """
    if isinstance(source, PlantCoefficients):
        return source
    if isinstance(source, HydrodynamicCoefficients):
        return source.to_plant()
    if source == "printed":
        return PlantCoefficients()
    if source == "table1":
        return TABLE1.to_plant()
    raise InputError(
        "coefficients: must be 'printed', 'table1', PlantCoefficients or "
        f"HydrodynamicCoefficients, got {source!r}"
    )
