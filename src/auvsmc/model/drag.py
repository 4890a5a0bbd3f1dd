"""Cross-flow drag: the terms d1(v, r), d2(v, r) of eqs. (1)-(2) that Remark 1 drops (SPEC §10a).

Strip theory as in Healey & Lienard (1993) and MSS ``crossFlowDrag.m`` / ``npsauv.m`` (with
``w = q = 0``): each cross-section of the hull, at ``x`` from the origin, sees the local
cross-flow ``w(x) = v + x r`` and contributes a drag ``Cd h(x) w|w|`` per unit length, so

    Y_cf = -(rho/2) ∫ Cd h(x) (v + x r)|v + x r| dx,
    N_cf = -(rho/2) ∫ Cd h(x) x (v + x r)|v + x r| dx      over the hull [x_tail, x_nose].

**Normalization** [choice, stated once here]. Eqs. (1)-(2) are written in the paper's
normalized units (Table 1 is in the SNAME prime system with ``L = 1``, and the surge speed
``u = 3`` appears explicitly): every force is a force / (½ rho L²) in the model's speed unit
squared, e.g. ``Y_v u v``; masses are / (½ rho L³). The drag is written in the same units:

    Y_cf = -Cd ∫ h(x) (v + x r)|v + x r| dx,   N_cf = -Cd ∫ h(x) x (v + x r)|v + x r| dx,

``rho/2`` being absorbed by the normalization, ``x`` and ``h`` in vehicle lengths, ``v`` and
``r`` the model's (unscaled by ``u``). Both sides of (1)-(2) are then quadratic in speed, as
the prime system needs: dividing by ``u²`` gives the SNAME primes
``Y'_cf = -Cd ∫ h' (v' + x' r')|v' + x' r'| dx'`` with ``v' = v/u``, ``r' = r L/u``, exactly as
``Y_v u v = u² Y'_v v'``. In these units the limits are ``Y_cf = -Cd L h v|v|`` (``r = 0``,
constant ``h``) and ``N_cf = -Cd h (L⁴/32) r|r|`` (``v = 0``, hull ``[-L/2, L/2]``), ``L = 1``.

The forces enter the right-hand sides of (1)-(2), the sides the mass matrix
``M = [[m - Y_v', m x_G - Y_r'], [m x_G - N_v', I_z - N_r']]`` multiplies, and are solved with
them: ``[v', r'] = A u [v, r] + B u² delta + M^-1 [Y_cf, N_cf]`` (the linear part is eqs. (3)-(4)
unchanged). ``M`` is the nominal Table-1 matrix [choice]: the scenario's own
:class:`~auvsmc.model.coefficients.HydrodynamicCoefficients` when it gives them, else Table 1
(the printed matrices of eq. (7) carry no ``M``); the parameter variation of eq. (39) does not
vary it.

**Quadrature.** For constant ``h`` a closed form; for an ``h(x)`` table (linear between its
points) Gauss–Legendre on every table segment. ``w|w|`` has a kink at the root
``x* = -v/r`` of the cross-flow; both split the hull there, so that each piece has one sign of
``w`` and a polynomial integrand (degree 3 and 4 for a linear ``h``): the closed form is then
exact, and :data:`GAUSS_POINTS` = 3 Gauss–Legendre points (exact to degree 5) agree with it to
rounding. On a piece ``[p, q]`` of midpoint ``c``, length ``l`` and ``w_c = v + c r`` the closed
form is written about the midpoint, ``∫ w² dx = w_c² l + r² l³/12`` and
``∫ x w² dx = c (w_c² l + r² l³/12) + w_c r l³/6``: every term of the first is non-negative, and
nothing is divided by ``r``, so a small ``|r|`` (the root outside the hull, one piece) loses no
digits — this is the small-``|r|`` branch.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from numba import types
from numba.extending import overload
from numpy.typing import NDArray
from pydantic import Field, model_validator

from auvsmc._jit import interpreted, jit, jit_inline
from auvsmc.errors import InputError
from auvsmc.model.bounds import FromList, StrictModel
from auvsmc.model.coefficients import TABLE1, CoefficientForm, HydrodynamicCoefficients

__all__ = [
    "DRAG_CONTROLLER",
    "DRAG_SCALE",
    "DRAG_SIZE",
    "GAUSS_POINTS",
    "MAX_TABLE_POINTS",
    "NO_DRAG",
    "CrossFlowDrag",
    "DragTuple",
    "controller_drag",
    "cross_flow_drag",
    "drag_acceleration",
    "hull_integrals",
    "mass_matrix_inverse",
    "plant_drag",
]

# Layout of the packed drag (:meth:`CrossFlowDrag.packed`), read by the compiled loop. It is a
# tuple of floats, not an array: every RK4 stage receives it, and an array there costs two
# atomic reference counts per stage (an array beside the time tables slowed the paper's runs
# without drag by 25 %, measured); a tuple is plain values. Without drag it is None, a type of
# its own: the kernel is then compiled without any drag code (see plant_drag).
#: Multiplier of the plant's drag (0: the plant has none).
DRAG_SCALE = 0
#: Multiplier of the drag in the controller's equivalent control (0: unmodelled, eq. (18)).
DRAG_CONTROLLER = 1
_CD = 2
#: ``M^-1`` row by row (4 entries).
_MINV = 3
_X_TAIL, _X_NOSE, _H, _N_SEG = 7, 8, 9, 10
_HEADER = 11

#: Gauss–Legendre points per piece of an ``h(x)`` table: exact for the integrands (degree <= 4
#: on a piece where ``h`` is linear and ``w`` has one sign).
GAUSS_POINTS = 3
#: Most points of an ``h(x)`` table (the packed drag has a fixed size).
MAX_TABLE_POINTS = 16
_NODES = _HEADER
_WEIGHTS = _NODES + GAUSS_POINTS
_XS = _WEIGHTS + GAUSS_POINTS
_HS = _XS + MAX_TABLE_POINTS
#: Length of the packed drag.
DRAG_SIZE = _HS + MAX_TABLE_POINTS

#: The packed drag: :data:`DRAG_SIZE` floats.
DragTuple = tuple[float, ...]

#: No drag anywhere (the paper's model, Remark 1): the default of the kernel's inputs.
NO_DRAG = None

#: Bound of a drag multiplier, of ``Cd`` and of a hull height (normalized).
MAX_DRAG = 1e3

HullPoint = Annotated[tuple[float, float], FromList]


class CrossFlowDrag(StrictModel):
    """The hull's cross-flow drag (SPEC §10a; the d1, d2 of eqs. (1)-(2)); off by default.

    The default hull [choice] is NPS AUV II's proportions in MSS ``npsauv.m`` scaled to the
    paper's ``L = 1``: constant height ``h = 0.1``, ``Cd = 0.5``, ``x`` in ``[-0.5, 0.5]``.
    ``scale`` multiplies the drag (0, the default, is the paper's model: no drag, and the runs
    are bit-identical to a scenario without this section). Normalization and quadrature: see
    :mod:`auvsmc.model.drag`.
    """

    scale: float = Field(
        0.0,
        ge=0,
        le=MAX_DRAG,
        description="multiplier of the drag (1; 0..1000); 0: off, the paper's model (Remark 1)",
    )
    cd: float = Field(
        0.5, ge=0, le=MAX_DRAG, description="cross-flow drag coefficient Cd (1; 0..1000)"
    )
    h: float = Field(
        0.1,
        ge=0,
        le=MAX_DRAG,
        description="constant hull height h (vehicle lengths; 0..1000); not with h_table",
    )
    x_tail: float = Field(
        -0.5, ge=-MAX_DRAG, le=MAX_DRAG, description="tail end of the hull (vehicle lengths)"
    )
    x_nose: float = Field(
        0.5,
        ge=-MAX_DRAG,
        le=MAX_DRAG,
        description="nose end of the hull (vehicle lengths; > x_tail)",
    )
    h_table: Annotated[tuple[HullPoint, ...], FromList] | None = Field(
        None,
        description=(
            "hull height profile as [x, h] points (vehicle lengths; x increasing from x_tail "
            "to x_nose, h in 0..1000), linear in between; not set: the constant h"
        ),
    )
    controller: Literal["unmodelled", "nominal"] = Field(
        "unmodelled",
        description=(
            "the controller's view: 'unmodelled' keeps the linear model of eq. (18); "
            "'nominal' adds this drag (scaled) to its equivalent control"
        ),
    )

    @model_validator(mode="after")
    def _hull(self) -> CrossFlowDrag:
        if not self.x_tail < self.x_nose:
            raise InputError(
                f"x_nose: must be greater than x_tail = {self.x_tail}, got {self.x_nose}"
            )
        if self.h_table is None:
            return self
        if "h" in self.model_fields_set:
            raise InputError("h: give the constant h or h_table, not both")
        xs = [p[0] for p in self.h_table]
        if not 2 <= len(xs) <= MAX_TABLE_POINTS:
            raise InputError(f"h_table: needs 2 to {MAX_TABLE_POINTS} points [x, h], got {len(xs)}")
        for i, (x, h) in enumerate(self.h_table):
            if not (0.0 <= h <= MAX_DRAG):
                raise InputError(f"h_table.{i}: h must be in 0..{MAX_DRAG:g}, got {h}")
            if not (self.x_tail <= x <= self.x_nose):
                raise InputError(
                    f"h_table.{i}: x must be on the hull [x_tail, x_nose] = "
                    f"[{self.x_tail}, {self.x_nose}], got {x}"
                )
            if i > 0 and not x > xs[i - 1]:
                raise InputError(
                    f"h_table.{i}: x must increase (after {xs[i - 1]}), got {x}: the table is "
                    "out of order"
                )
        if xs[0] != self.x_tail or xs[-1] != self.x_nose:
            raise InputError(
                f"h_table: must run from x_tail = {self.x_tail} to x_nose = {self.x_nose}, "
                f"got {xs[0]} .. {xs[-1]}"
            )
        return self

    @property
    def on(self) -> bool:
        """Whether the plant has drag (``scale > 0`` and a hull that produces any)."""
        return self.scale > 0.0

    def packed(
        self,
        coefficients: CoefficientForm | None = None,
        force_scale: float = 1.0,
    ) -> DragTuple | None:
        """The drag as the compiled loop reads it (:data:`NO_DRAG` when off).

        Parameters
        ----------
        coefficients : HydrodynamicCoefficients or any coefficient form, optional
            The plant's coefficients: the drag is solved through the mass matrix ``M`` of a
            :class:`HydrodynamicCoefficients` set, else (matrices, a named source, None) through
            Table 1's, which the matrices carry none of.
        force_scale : float
            The factor of the force ``Cd ∫ h w|w| dx``: 1 in the prime system, ``rho / 2``
            (kg/m³) in SI (SPEC §10b).
        """
        if not self.on:
            return None
        out = np.zeros(DRAG_SIZE)
        out[DRAG_SCALE] = self.scale
        out[DRAG_CONTROLLER] = self.scale if self.controller == "nominal" else 0.0
        out[_CD] = self.cd
        hydro = coefficients if isinstance(coefficients, HydrodynamicCoefficients) else TABLE1
        out[_MINV : _MINV + 4] = force_scale * mass_matrix_inverse(hydro).ravel()
        out[_X_TAIL], out[_X_NOSE], out[_H] = self.x_tail, self.x_nose, self.h
        if self.h_table is not None:
            table = np.array(self.h_table, dtype=np.float64)
            n = table.shape[0]
            out[_N_SEG] = n - 1
            nodes, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
            out[_NODES : _NODES + GAUSS_POINTS] = nodes
            out[_WEIGHTS : _WEIGHTS + GAUSS_POINTS] = weights
            out[_XS : _XS + n] = table[:, 0]
            out[_HS : _HS + n] = table[:, 1]
        return tuple(float(x) for x in out)


def mass_matrix_inverse(hydrodynamic: HydrodynamicCoefficients) -> NDArray[np.float64]:
    """``M^-1`` of eqs. (1)-(2), ``M = [[m - Y_v', m x_G - Y_r'], [m x_G - N_v', I_z - N_r']]``.

    Examples
    --------
    >>> from auvsmc.model.coefficients import TABLE1
    >>> mass_matrix_inverse(TABLE1).round(2).tolist()
    [[14.5, -9.65], [-9.65, 391.04]]
    """
    h = hydrodynamic
    mass = np.array([[h.m - h.Yvdot, h.m * h.xG - h.Yrdot], [h.m * h.xG - h.Nvdot, h.Iz - h.Nrdot]])
    return np.linalg.inv(mass)


@jit_inline
def _piece(v: float, r: float, p: float, q: float) -> tuple[float, float]:
    # ∫ w|w| dx and ∫ x w|w| dx on [p, q], where w = v + x r has one sign: about the midpoint.
    c = 0.5 * (p + q)
    ln = q - p
    wc = v + c * r
    l3 = ln * ln * ln
    i0 = wc * wc * ln + r * r * l3 / 12.0
    i1 = c * i0 + wc * r * l3 / 6.0
    sign = 1.0 if wc > 0.0 else (-1.0 if wc < 0.0 else 0.0)
    return sign * i0, sign * i1


@jit_inline
def _gauss_piece(
    v: float, r: float, p: float, q: float, seg: tuple[float, float, float, float], drag: DragTuple
) -> tuple[float, float]:
    # ∫ h w|w| dx and ∫ h x w|w| dx on [p, q] (inside one table segment, w of one sign), with h
    # linear through the segment's ends seg = (x_a, h_a, x_b, h_b).
    x_a, h_a, x_b, h_b = seg
    half = 0.5 * (q - p)
    mid = 0.5 * (p + q)
    slope = (h_b - h_a) / (x_b - x_a)
    iy = inn = 0.0
    for k in range(GAUSS_POINTS):
        x = mid + half * drag[_NODES + k]
        weight = half * drag[_WEIGHTS + k]
        w = v + x * r
        f = (h_a + slope * (x - x_a)) * w * abs(w)
        iy += weight * f
        inn += weight * f * x
    return iy, inn


@jit_inline
def hull_integrals(v: float, r: float, drag: DragTuple) -> tuple[float, float]:
    """``∫ h(x) w|w| dx`` and ``∫ h(x) x w|w| dx`` over the hull, ``w = v + x r``.

    Parameters
    ----------
    v, r : float
        Sway velocity and yaw rate (normalized, as in eqs. (1)-(2)).
    drag : tuple of float
        The packed drag (:meth:`CrossFlowDrag.packed`).

    Returns
    -------
    (float, float)
        The two integrals (normalized: vehicle lengths and the model's speed unit); the hull
        is split at the cross-flow's root ``x* = -v/r``.
    """
    x_tail, x_nose = drag[_X_TAIL], drag[_X_NOSE]
    root = -v / r if r != 0.0 else math.inf
    n_seg = int(drag[_N_SEG])
    if n_seg == 0:
        h = drag[_H]
        if x_tail < root < x_nose:
            ya, na = _piece(v, r, x_tail, root)
            yb, nb = _piece(v, r, root, x_nose)
            return h * (ya + yb), h * (na + nb)
        y0, n0 = _piece(v, r, x_tail, x_nose)
        return h * y0, h * n0
    iy = inn = 0.0
    for i in range(n_seg):
        seg = (drag[_XS + i], drag[_HS + i], drag[_XS + i + 1], drag[_HS + i + 1])
        a, b = seg[0], seg[2]
        if a < root < b:
            ya, na = _gauss_piece(v, r, a, root, seg, drag)
            yb, nb = _gauss_piece(v, r, root, b, seg, drag)
            iy += ya + yb
            inn += na + nb
        else:
            y0, n0 = _gauss_piece(v, r, a, b, seg, drag)
            iy += y0
            inn += n0
    return iy, inn


# Compiled once as its own function, not inlined: inlined into the RK4 loop and the controller
# it made the first (cold) compilation of a kernel with drag 4 times longer (measured: 43 s
# against 11 s), for 25 % of speed.
@jit
def drag_acceleration(v: float, r: float, drag: DragTuple, scale: float) -> tuple[float, float]:
    """The drag's contribution to ``(v', r')``: ``scale M^-1 [Y_cf, N_cf]`` (eqs. (1)-(2)).

    ``Y_cf = -Cd ∫ h w|w| dx``, ``N_cf = -Cd ∫ h x w|w| dx`` (normalized; see the module), on
    the right-hand sides of (1)-(2), solved through the mass matrix packed with the drag.
    """
    iy, inn = hull_integrals(v, r, drag)
    cd = drag[_CD]
    y_cf = -scale * cd * iy
    n_cf = -scale * cd * inn
    m = _MINV
    return drag[m] * y_cf + drag[m + 1] * n_cf, drag[m + 2] * y_cf + drag[m + 3] * n_cf


# What the plain-Python forms below call: the interpreted engine (auvsmc._jit.interpreted)
# runs them as they are, so they must not reach compiled code.
_drag_acceleration_py = interpreted(drag_acceleration)


def plant_drag(v: float, r: float, drag: DragTuple | None) -> tuple[bool, float, float]:
    """The plant's drag acceleration ``(on, dv, dr)`` (:func:`drag_acceleration` times the
    plant's multiplier); ``on`` is False, and nothing is computed, without drag.

    Compiled by type (:func:`numba.extending.overload`): for ``drag = None`` (no drag, the
    paper's model) to the constant ``(False, 0.0, 0.0)``, so that a kernel without drag has no
    drag code at all; inlined beside the paper's RK4 stages behind a run-time test, its
    never-run code slowed them by 15 % (measured). A run with drag compiles its own kernel.
    """
    if drag is None or drag[DRAG_SCALE] == 0.0:
        return False, 0.0, 0.0
    dv, dr = _drag_acceleration_py(v, r, drag, drag[DRAG_SCALE])
    return True, dv, dr


def controller_drag(v: float, r: float, drag: DragTuple | None) -> tuple[bool, float, float]:
    """The drag acceleration in the controller's model, ``(on, dv, dr)`` (the controller's
    multiplier, 0 when it keeps eq. (18)); compiled by type as :func:`plant_drag`."""
    if drag is None or drag[DRAG_CONTROLLER] == 0.0:
        return False, 0.0, 0.0
    dv, dr = _drag_acceleration_py(v, r, drag, drag[DRAG_CONTROLLER])
    return True, dv, dr


def _by_type(index: int) -> Any:
    # The compiled forms of plant_drag and controller_drag: nothing for drag = None. (numba
    # wants the forms' parameters, annotations included, to be the typer's.)
    def typer(v: Any, r: Any, drag: Any) -> Any:
        if isinstance(drag, types.NoneType):

            def none(v: Any, r: Any, drag: Any) -> Any:
                return False, 0.0, 0.0

            return none

        def some(v: Any, r: Any, drag: Any) -> Any:
            scale = drag[index]
            if scale == 0.0:
                return False, 0.0, 0.0
            dv, dr = drag_acceleration(v, r, drag, scale)
            return True, dv, dr

        return some

    return typer


overload(plant_drag, inline="always")(_by_type(DRAG_SCALE))
overload(controller_drag, inline="always")(_by_type(DRAG_CONTROLLER))


def cross_flow_drag(v: float, r: float, drag: CrossFlowDrag) -> tuple[float, float]:
    """The cross-flow drag ``(Y_cf, N_cf)`` of a hull at ``(v, r)``, times its ``scale``
    (normalized force and moment of eqs. (1)-(2); see :mod:`auvsmc.model.drag`).

    Examples
    --------
    >>> y, n = cross_flow_drag(0.2, 0.0, CrossFlowDrag(scale=1.0))
    >>> round(y, 12)  # -Cd L h v|v| = -0.5 * 1 * 0.1 * 0.04
    -0.002
    >>> y, n = cross_flow_drag(0.0, 2.0, CrossFlowDrag(scale=1.0))
    >>> round(n, 12)  # -Cd h (L^4/32) r|r| = -0.5 * 0.1 * 4 / 32
    -0.00625
    """
    packed = drag.packed()
    if packed is None:
        return 0.0, 0.0
    iy, inn = hull_integrals(float(v), float(r), packed)
    return -drag.scale * drag.cd * iy, -drag.scale * drag.cd * inn
