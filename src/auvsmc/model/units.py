"""The vehicle's unit system (SPEC §10b): the paper's prime system or SI with a length and speed.

Owns the ``[vehicle]`` part of a scenario and the scaling between the two systems. The paper's
numbers are in the SNAME prime system with the length ``L = 1`` (force / (½ rho U² L²),
moment / (½ rho U² L³), ``v / U``, ``r L / U``, ``t U / L``). A vehicle of length ``L`` (m)
in SI obeys eqs. (3)-(4) with the prime coefficients made dimensional by ``L`` alone:

    v' = (a11 / L) u v + a12 u r + (b11 / L) u² δs + (b12 / L) u² δb
    r' = (a21 / L²) u v + (a22 / L) u r + (b21 / L²) u² δs + (b22 / L²) u² δb

(substitute ``v = U v'``, ``r = U r' / L``, ``t = L t' / U``, ``u = U u'`` into the prime form:
the reference speed ``U`` cancels, so the physics depends on ``L`` only;
:meth:`auvsmc.model.coefficients.PlantCoefficients.dimensional`). Signals map by the factors
``L^a U^b`` of the family's spec (:meth:`auvsmc.model.spec.ModelSpec.scale`). Every other number of
an SI scenario (times, positions, speeds, gains, noise) is read in SI as it stands: the loop
itself does not know units. With ``L = 1 m`` the paper's numbers read as SI are the paper's run
(``u = 3`` is 3 body lengths per second).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from auvsmc.errors import InputError
from auvsmc.model.bounds import FromList, StrictModel
from auvsmc.model.coefficients import HydrodynamicCoefficients, PlantCoefficients
from auvsmc.model.drag import CrossFlowDrag
from auvsmc.model.spec import ModelSpec

__all__ = [
    "UNIT_SYSTEMS",
    "InputKind",
    "UnitSystem",
    "Vehicle",
    "fold_thruster_derivatives",
    "fold_thrusters",
    "si_defaults",
    "spec_view",
    "thruster_fold",
]

UnitSystem = Literal["normalized", "SI"]
UNIT_SYSTEMS: tuple[UnitSystem, ...] = ("normalized", "SI")
#: What a lateral input is: a rudder (its force grows with u², eqs. (3)-(4)) or a tunnel
#: thruster (its force and moment do not depend on u).
InputKind = Literal["rudder", "thruster"]


class Vehicle(StrictModel):
    """The vehicle's size and unit system (the ``[vehicle]`` section of a scenario file).

    Parameters
    ----------
    units : {"normalized", "SI"}
        ``normalized`` (default): the paper's prime system with ``L = 1``, today's files
        unchanged. ``SI``: every field and output in s, m, rad, m/s, rad/s, N.
    length : float, optional
        Hull length L (m, 0.1..500); required with ``units = "SI"``.
    speed : float, optional
        Nominal speed U (m/s, 0.01..50); required with ``units = "SI"``. The surge speed's
        default, and the speed of the prime system that maps an SI run to a normalized one.
    density : float
        Water density rho (kg/m³, 900..1100), 1025 (sea water).
    inputs : (str, str)
        The kind of each lateral input (stern, bow): ``"rudder"`` (default, the paper's) or
        ``"thruster"``, a tunnel thruster whose column of ``B`` (or ``Ydb``, ``Ndb``) is the
        force and moment per unit command without the ``u²`` (SPEC §10c).
    """

    units: UnitSystem = Field("normalized", description="'normalized' (default) or 'SI'")
    length: float | None = Field(None, ge=0.1, le=500.0, description="hull length L (m, 0.1..500)")
    speed: float | None = Field(None, ge=0.01, le=50.0, description="nominal speed U (m/s)")
    density: float = Field(1025.0, ge=900.0, le=1100.0, description="rho (kg/m³, 900..1100)")
    inputs: Annotated[tuple[InputKind, InputKind], FromList] = Field(
        ("rudder", "rudder"),
        description="kind of the stern and bow inputs: 'rudder' (force ~ u²) or 'thruster'",
    )

    @model_validator(mode="after")
    def _complete(self) -> Vehicle:
        if self.units == "SI":
            for name in ("length", "speed"):
                if getattr(self, name) is None:
                    raise InputError(f"vehicle.{name}: required with units = 'SI'")
        else:
            for name in ("length", "speed"):
                if getattr(self, name) is not None:
                    raise InputError(
                        f"vehicle.{name}: only with units = 'SI' (a normalized vehicle has L = 1)"
                    )
        return self

    @property
    def thrusters(self) -> tuple[int, ...]:
        """The positions of the inputs that are thrusters."""
        return tuple(i for i, kind in enumerate(self.inputs) if kind == "thruster")

    @property
    def si(self) -> bool:
        """True for a vehicle in SI units."""
        return self.units == "SI"

    @property
    def scale_length(self) -> float:
        """The length that makes the prime coefficients dimensional: L (m), 1 if normalized."""
        return float(self.length) if self.si and self.length is not None else 1.0


#: The hull fields of the drag given in vehicle lengths by default: metres in SI (× L).
_HULL_FIELDS = ("h", "x_tail", "x_nose")


def _number(value: Any) -> float | None:
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def si_defaults(data: Any) -> Any:
    """A scenario's raw fields with an SI vehicle's own defaults filled in (SPEC §10b).

    With ``vehicle.units = "SI"``: the surge speed defaults to the vehicle's speed U, and the
    default hull of the drag (``h = 0.1``, ``x`` in ``[-0.5, 0.5]`` vehicle lengths) is
    scaled to metres by L. Anything else is returned as it is (invalid values are reported by
    the fields' own validation).
    """
    if not isinstance(data, dict) or "vehicle" not in data:
        return data
    raw = data["vehicle"]
    fields = raw.model_dump() if isinstance(raw, Vehicle) else raw
    if not isinstance(fields, dict) or fields.get("units") != "SI":
        return data
    out = dict(data)
    speed, length = _number(fields.get("speed")), _number(fields.get("length"))
    if speed is not None and speed > 0:
        out.setdefault("surge_speed", speed)
    drag = out.get("drag")
    if length is not None and length > 0 and drag is not None:
        out["drag"] = _hull_in_metres(drag, length)
    return out


def _hull_in_metres(drag: Any, length: float) -> Any:
    # The hull fields the user left at their defaults, in metres.
    defaults = {name: CrossFlowDrag.model_fields[name].default * length for name in _HULL_FIELDS}
    if isinstance(drag, CrossFlowDrag):
        missing = {k: v for k, v in defaults.items() if k not in drag.model_fields_set}
        if drag.h_table is not None:
            missing.pop("h", None)
        return CrossFlowDrag.model_validate({**drag.model_dump(exclude_unset=True), **missing})
    if isinstance(drag, dict):
        missing = {k: v for k, v in defaults.items() if k not in drag}
        if "h_table" in drag:
            missing.pop("h", None)
        return {**missing, **drag}
    return drag


def fold_thrusters(
    plant: PlantCoefficients, thrusters: tuple[int, ...], u: float
) -> PlantCoefficients:
    """The matrices with each thruster's column of B divided by ``u²`` (SPEC §10c).

    Eqs. (3)-(4) multiply B by ``u²``: a rudder's force grows with the speed, a tunnel
    thruster's does not, so its column enters divided by ``u²`` (exact for the constant surge
    speed of the loop). No thruster: the matrices as they are.
    """
    if not thrusters:
        return plant
    b = [list(row) for row in plant.B]
    for j in thrusters:
        b[0][j] /= u * u
        b[1][j] /= u * u
    return PlantCoefficients(A=plant.A, B=((b[0][0], b[0][1]), (b[1][0], b[1][1])))


def thruster_fold(thrusters: tuple[int, ...], u: float) -> tuple[float, float]:
    """Per input, ``u²`` for a thruster and 0 for a rudder: the fold that
    :func:`auvsmc.model.plant.at_surge_speed` undoes at another surge speed."""
    return (u * u if 0 in thrusters else 0.0, u * u if 1 in thrusters else 0.0)


def fold_thruster_derivatives(
    hydro: HydrodynamicCoefficients, thrusters: tuple[int, ...], u: float
) -> HydrodynamicCoefficients:
    """The Table-1-form set with each thruster's force and moment (``Yds, Nds`` or
    ``Ydb, Ndb``) divided by ``u²``, as :func:`fold_thrusters` does to B."""
    if not thrusters:
        return hydro
    names = [("Yds", "Nds"), ("Ydb", "Ndb")]
    update = {n: getattr(hydro, n) / (u * u) for j in thrusters for n in names[j]}
    return hydro.model_copy(update=update)


def spec_view(spec: ModelSpec, vehicle: Vehicle) -> ModelSpec:
    """The family's spec in the vehicle's units, its thrusters named as such (SPEC §10b-c)."""
    return spec.in_units(vehicle.units, tuple(spec.inputs[j] for j in vehicle.thrusters))
