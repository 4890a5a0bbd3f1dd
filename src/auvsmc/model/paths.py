"""Waypoint paths for the guidance of torpedo AUVs (SPEC §11): builders and the file section.

Owns the waypoint polygons (straight legs, a boustrophedon "lawnmower" survey, a circle), the
feasibility check of a waypoint table against the switching radius (MSS's rule), and
:class:`GuidanceSpec`, the validated ``[guidance]`` section of a scenario file. Every builder
returns a float64 array of shape ``(n, 2)``, ``[north, east]`` in m (NED), the table that the
compiled guidance of :mod:`auvsmc.control.guidance` reads. Pure numpy and pydantic: the model
layer imports nothing of the controllers or the simulation.

Headings and angles are in rad, from north, positive clockwise seen from above (towards east).

A file's ``[guidance]`` section gives the waypoints as tables, or as ``[north, east]`` pairs, or
builds them from a path::

    [guidance]
    law = "ilos"            # "los", "ilos" or "alos"
    lookahead = 20.0        # m
    switching_radius = 5.0  # m

    [[guidance.waypoints]]
    north = 0.0
    east = 0.0

    [[guidance.waypoints]]
    north = 200.0
    east = 0.0

or ``waypoints = [[0.0, 0.0], [200.0, 0.0]]``, or::

    [guidance.path]
    kind = "lawnmower"      # or "legs" (points = [[n, e], ...]) or "circle"
    start = [0.0, 0.0]
    heading = 0.0
    leg_length = 200.0
    spacing = 30.0
    n_legs = 4
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field, model_validator

from auvsmc.errors import InputError
from auvsmc.model.bounds import BIG, Finite, FromList, StrictModel

__all__ = [
    "MSS_REMUS100_WAYPOINTS",
    "PATH_KINDS",
    "CirclePath",
    "GuidanceSpec",
    "LawnmowerPath",
    "LegsPath",
    "Waypoint",
    "check_waypoints",
    "circle",
    "lawnmower",
    "straight_legs",
]

#: The horizontal waypoints of MSS ``CRAFT/AUV/SIMremus100.m`` lines 67-68 (``wpt.pos.x``,
#: ``wpt.pos.y``), ``[north, east]`` in m: the default path of :class:`GuidanceSpec`.
MSS_REMUS100_WAYPOINTS = (
    (0.0, 0.0),
    (-20.0, 200.0),
    (-100.0, 600.0),
    (0.0, 950.0),
    (200.0, 1300.0),
    (200.0, 1800.0),
    (400.0, 2200.0),
)
#: Most waypoints a path may have.
MAX_WAYPOINTS = 100_000


def _fmt(value: float) -> str:
    return f"{value:g}"


def _pair(name: str, value: ArrayLike) -> NDArray[np.float64]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: must be a [north, east] pair of numbers") from None
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: must be a finite [north, east] pair (got {value!r})")
    return arr


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise InputError(f"{name}: must be > 0 and finite (got {value!r})")
    return float(value)


def _count(name: str, value: int, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(f"{name}: must be an integer (got {value!r})")
    if not least <= value <= MAX_WAYPOINTS:
        raise InputError(f"{name}: must be in {least}..{MAX_WAYPOINTS} (got {value})")
    return int(value)


def straight_legs(points: ArrayLike) -> NDArray[np.float64]:
    """The waypoint table of straight legs through ``points``, checked.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        ``[north, east]`` of each waypoint (m), ``n >= 2``, finite, no two consecutive
        points equal.

    Returns
    -------
    ndarray, shape (n, 2)
        A float64 copy of ``points``.
    """
    try:
        arr = np.array(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("waypoints: must be a list of [north, east] pairs of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"waypoints: must have shape (n, 2) (got {arr.shape})")
    if arr.shape[0] < 2:
        raise InputError(f"waypoints: a path needs at least 2 points (got {arr.shape[0]})")
    if arr.shape[0] > MAX_WAYPOINTS:
        raise InputError(f"waypoints: at most {MAX_WAYPOINTS} points (got {arr.shape[0]})")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InputError(f"waypoints[{bad[0]}]: must be finite (got {arr[bad[0]].tolist()})")
    check_waypoints(arr, 0.0)
    return arr


def check_waypoints(waypoints: NDArray[np.float64], switching_radius: float) -> None:
    """Raise :class:`InputError` if a leg is shorter than the switching radius.

    MSS's feasibility rule (``GNC/ILOSpsi.m`` lines 71-74): every leg must be at least
    ``R_switch`` long, or the vehicle would switch past it on arrival; a leg of length 0
    is always refused.

    Parameters
    ----------
    waypoints : ndarray, shape (n, 2)
        ``[north, east]`` (m).
    switching_radius : float
        ``R_switch`` (m, >= 0).
    """
    lengths = np.hypot(*np.diff(waypoints, axis=0).T)
    for i, d in enumerate(lengths):
        if d == 0.0:
            raise InputError(f"waypoints[{i + 1}]: equal to waypoints[{i}] (a leg of length 0)")
        if d < switching_radius:
            raise InputError(
                f"waypoints[{i + 1}]: closer to waypoints[{i}] ({_fmt(d)} m) than the "
                f"switching radius {_fmt(switching_radius)} m"
            )


def lawnmower(
    start: ArrayLike,
    heading: float,
    leg_length: float,
    spacing: float,
    n_legs: int,
    *,
    side: Literal["starboard", "port"] = "starboard",
) -> NDArray[np.float64]:
    """A boustrophedon survey: ``n_legs`` parallel legs joined by cross legs.

    The first survey leg starts at ``start`` along ``heading``; each next one is ``spacing``
    to ``side`` of the previous, run the opposite way. The table has ``2 n_legs`` points:
    survey legs of ``leg_length`` alternate with cross legs of ``spacing``.

    Parameters
    ----------
    start : array_like, shape (2,)
        ``[north, east]`` of the first waypoint (m).
    heading : float
        Direction of the first survey leg (rad, from north, clockwise).
    leg_length : float
        Length of each survey leg (m, > 0).
    spacing : float
        Distance between adjacent survey legs (m, > 0).
    n_legs : int
        Number of survey legs (>= 1).
    side : {"starboard", "port"}
        The side of the first leg the survey moves towards.

    Returns
    -------
    ndarray, shape (2 n_legs, 2)

    Examples
    --------
    >>> lawnmower((0.0, 0.0), 0.0, 100.0, 20.0, 2).tolist()
    [[0.0, 0.0], [100.0, 0.0], [100.0, 20.0], [0.0, 20.0]]
    """
    p0 = _pair("start", start)
    if not (isinstance(heading, int | float) and math.isfinite(heading)):
        raise InputError(f"heading: must be a finite angle in rad (got {heading!r})")
    length = _positive("leg_length", leg_length)
    step = _positive("spacing", spacing)
    n = _count("n_legs", n_legs, 1)
    if side not in ("starboard", "port"):
        raise InputError(f"side: must be 'starboard' or 'port' (got {side!r})")
    along = np.array([math.cos(heading), math.sin(heading)])
    # Starboard of the heading is heading + 90 deg: (-sin, cos), exact for cardinal headings.
    across = np.array([-math.sin(heading), math.cos(heading)])
    if side == "port":
        across = -across
    out = np.empty((2 * n, 2))
    for i in range(n):
        a = p0 + i * step * across
        b = a + length * along
        out[2 * i], out[2 * i + 1] = (a, b) if i % 2 == 0 else (b, a)
    return out


def circle(
    center: ArrayLike,
    radius: float,
    n_points: int,
    start_angle: float = 0.0,
    clockwise: bool = True,
) -> NDArray[np.float64]:
    """A closed regular polygon of ``n_points`` vertices on a circle, run once round.

    Vertex ``i`` is ``center + radius [cos a_i, sin a_i]`` with ``a_i = start_angle +- 2 pi i /
    n_points`` (``+`` clockwise seen from above); the last row repeats the first, so the
    last leg closes the circle. Each leg is a chord of ``2 radius sin(pi / n_points)``.

    Parameters
    ----------
    center : array_like, shape (2,)
        ``[north, east]`` of the centre (m).
    radius : float
        Radius (m, > 0).
    n_points : int
        Number of distinct vertices (>= 3).
    start_angle : float
        Bearing of the first vertex seen from the centre (rad, from north, clockwise).
    clockwise : bool
        Direction of travel seen from above (NED: increasing bearing).

    Returns
    -------
    ndarray, shape (n_points + 1, 2)
    """
    c = _pair("center", center)
    r = _positive("radius", radius)
    n = _count("n_points", n_points, 3)
    if not (isinstance(start_angle, int | float) and math.isfinite(start_angle)):
        raise InputError(f"start_angle: must be a finite angle in rad (got {start_angle!r})")
    sign = 1.0 if clockwise else -1.0
    a = start_angle + sign * 2.0 * math.pi * np.arange(n + 1) / n
    out = c + r * np.column_stack([np.cos(a), np.sin(a)])
    out[-1] = out[0]
    return out


# --- the [guidance] section of a scenario file ------------------------------------------------


class Waypoint(StrictModel):
    """One waypoint: a ``{north, east}`` table, or a ``[north, east]`` pair (m)."""

    north: Finite = Field(description="north position (m)")
    east: Finite = Field(description="east position (m)")

    @model_validator(mode="before")
    @classmethod
    def _from_pair(cls, value: Any) -> Any:
        if isinstance(value, list | tuple) and len(value) == 2:
            return {"north": value[0], "east": value[1]}
        return value


Point = Annotated[tuple[Finite, Finite], FromList]


class LegsPath(StrictModel):
    """Straight legs through ``points`` (:func:`straight_legs`)."""

    kind: Literal["legs"] = Field("legs", description="kind of path")
    points: Annotated[tuple[Waypoint, ...], FromList] = Field(
        description="the waypoints, [north, east] pairs or tables (m)"
    )

    def build(self) -> NDArray[np.float64]:
        return straight_legs([(p.north, p.east) for p in self.points])


class LawnmowerPath(StrictModel):
    """A boustrophedon survey (:func:`lawnmower`)."""

    kind: Literal["lawnmower"] = Field("lawnmower", description="kind of path")
    start: Point = Field((0.0, 0.0), description="first waypoint [north, east] (m)")
    heading: Finite = Field(0.0, description="first survey leg's direction (rad, from north)")
    leg_length: float = Field(gt=0, le=BIG, description="survey leg length (m, > 0)")
    spacing: float = Field(gt=0, le=BIG, description="distance between survey legs (m, > 0)")
    n_legs: int = Field(ge=1, le=MAX_WAYPOINTS // 2, description="number of survey legs")
    side: Literal["starboard", "port"] = Field(
        "starboard", description="side of the first leg the survey moves to"
    )

    def build(self) -> NDArray[np.float64]:
        return lawnmower(
            self.start, self.heading, self.leg_length, self.spacing, self.n_legs, side=self.side
        )


class CirclePath(StrictModel):
    """A closed polygon on a circle (:func:`circle`)."""

    kind: Literal["circle"] = Field("circle", description="kind of path")
    center: Point = Field((0.0, 0.0), description="centre [north, east] (m)")
    radius: float = Field(gt=0, le=BIG, description="radius (m, > 0)")
    n_points: int = Field(36, ge=3, le=MAX_WAYPOINTS - 1, description="number of vertices")
    start_angle: Finite = Field(0.0, description="bearing of the first vertex (rad)")
    clockwise: bool = Field(True, description="direction of travel seen from above")

    def build(self) -> NDArray[np.float64]:
        return circle(self.center, self.radius, self.n_points, self.start_angle, self.clockwise)


PathKind = Annotated[LegsPath | LawnmowerPath | CirclePath, Field(discriminator="kind")]
#: The ``kind`` of each path (the tags of the ``path`` union of :class:`GuidanceSpec`).
PATH_KINDS = ("legs", "lawnmower", "circle")


class GuidanceSpec(StrictModel):
    """The ``[guidance]`` section: the LOS law, its gains, the reference model and the path.

    Defaults are MSS's published values: ``lookahead = 20 m``, ``gamma = 0.001``,
    ``switching_radius = 5 m``, ``omega_n = 0.1 rad/s``, ``zeta = 1``, ``r_max = 5 deg/s``
    (``CRAFT/AUV/SIMremus100.m`` lines 141-143, 162, 164, 169); ``kappa = 0.001`` (ILOS is
    not used for the REMUS: ``CRAFT/USV/SIMotter.m`` line 78); the law is ALOS, the one of
    ``SIMremus100.m``'s path-following modes (line 268). Give ``waypoints`` or ``path``,
    not both; with neither, the path is :data:`MSS_REMUS100_WAYPOINTS`.
    """

    law: Literal["los", "ilos", "alos"] = Field("alos", description="LOS guidance law")
    lookahead: float = Field(20.0, gt=0, le=BIG, description="lookahead distance Delta (m, > 0)")
    switching_radius: float = Field(
        5.0, gt=0, le=BIG, description="switching radius R_switch (m, > 0)"
    )
    kappa: float = Field(0.001, ge=0, le=BIG, description="ILOS integral gain kappa (1/s, >= 0)")
    gamma: float = Field(
        0.001, ge=0, le=BIG, description="ALOS adaptation gain gamma (1/(m s), >= 0)"
    )
    omega_n: float = Field(
        0.1, gt=0, le=1e6, description="reference model natural frequency (rad/s, > 0)"
    )
    zeta: float = Field(1.0, gt=0, le=1e3, description="reference model relative damping (> 0)")
    r_max: float = Field(
        math.radians(5.0), gt=0, le=1e3, description="largest desired yaw rate (rad/s, > 0)"
    )
    waypoints: Annotated[tuple[Waypoint, ...], FromList] | None = Field(
        None, description="the waypoints, [north, east] pairs or {north, east} tables (m)"
    )
    path: PathKind | None = Field(None, description="a path built from parameters")

    @model_validator(mode="after")
    def _feasible(self) -> GuidanceSpec:
        if self.waypoints is not None and self.path is not None:
            raise InputError("waypoints: give either waypoints or path, not both")
        check_waypoints(self.waypoint_array(), self.switching_radius)
        return self

    def waypoint_array(self) -> NDArray[np.float64]:
        """The waypoint table, shape ``(n, 2)``, ``[north, east]`` (m)."""
        if self.path is not None:
            return self.path.build()
        points: tuple[tuple[float, float], ...] = MSS_REMUS100_WAYPOINTS
        if self.waypoints is not None:
            points = tuple((p.north, p.east) for p in self.waypoints)
        return straight_legs(points)
