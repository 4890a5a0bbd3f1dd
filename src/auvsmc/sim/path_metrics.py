"""Path-following metrics of a guided run (SPEC §11): cross-track, heading and progress.

Owns the metrics of a waypoint-guidance run computed from its logged time series (time, north
and east position, heading, desired heading and the active leg per sample), and the replay of
the leg switching from the trajectory when the leg was not logged. The geometry is that of
:mod:`auvsmc.control.guidance` (the same compiled functions), so a metric's cross-track error
is the one the guidance law saw.

Names. ``waypoints[0]`` is the start; leg ``j`` (``j = 1 .. n - 1``) runs from
``waypoints[j - 1]`` to ``waypoints[j]`` (the guidance's leg index ``j - 1``), and
``t_wp<j>`` is the time ``waypoints[j]`` was reached. After the last waypoint the vehicle is
on the extension of the last leg (guidance leg ``n - 1``); its samples count in the whole-run
metrics, in no leg's. Units: m, s, rad; a metric of a leg never reached is NaN.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvsmc._jit import jit
from auvsmc.control.guidance import active_leg, leg_geometry
from auvsmc.errors import InputError
from auvsmc.model.paths import straight_legs

__all__ = ["path_metrics", "path_progress", "replay_legs"]


@jit
def _replay(
    waypoints: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    switching_radius: float,
    start_leg: int,
) -> NDArray[np.int64]:
    leg = np.empty(x.shape[0], dtype=np.int64)
    k = start_leg
    for i in range(x.shape[0]):
        leg[i] = k
        k = active_leg(waypoints, k, x[i], y[i], switching_radius)
    return leg


@jit
def _track(
    waypoints: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    leg: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    cte = np.empty(x.shape[0])
    along = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        _, along[i], cte[i], _ = leg_geometry(waypoints, leg[i], x[i], y[i])
    return cte, along


def _series(name: str, value: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(f"{name}: must be a non-empty 1-D array (got shape {arr.shape})")
    if n is not None and arr.size != n:
        raise InputError(f"{name}: must have the length of t, {n} (got {arr.size})")
    return arr


def replay_legs(
    waypoints: ArrayLike,
    x_n: ArrayLike,
    y_e: ArrayLike,
    switching_radius: float,
    start_leg: int = 0,
) -> NDArray[np.int64]:
    """The guidance's active leg at each sample, replayed from the trajectory.

    ``leg[0] = start_leg`` and ``leg[i + 1] = active_leg(waypoints, leg[i], x_n[i], y_e[i],
    switching_radius)``: the leg the law used at sample ``i``, switched after it, in MSS's
    order (see :mod:`auvsmc.control.guidance`).

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        ``[north, east]`` (m).
    x_n, y_e : array_like, shape (m,)
        North and east position at each controller sample (m).
    switching_radius : float
        ``R_switch`` (m, > 0).
    start_leg : int
        The leg at the first sample (0 <= start_leg <= n - 1).

    Returns
    -------
    ndarray of int64, shape (m,)
        Guidance leg index per sample (0-based; ``n - 1`` once the path is complete).
    """
    wp = straight_legs(waypoints)
    x = _series("x_n", x_n)
    y = _series("y_e", y_e, x.size)
    if not (math.isfinite(switching_radius) and switching_radius > 0):
        raise InputError(f"switching_radius: must be > 0 (got {switching_radius!r})")
    if not 0 <= start_leg <= wp.shape[0] - 1:
        raise InputError(f"start_leg: must be in 0..{wp.shape[0] - 1} (got {start_leg})")
    return _replay(wp, x, y, float(switching_radius), int(start_leg))


def _rms_max(values: NDArray[np.float64]) -> tuple[float, float]:
    if values.size == 0:
        return math.nan, math.nan
    return float(np.sqrt(np.mean(values * values))), float(np.max(np.abs(values)))


def path_metrics(
    t: ArrayLike,
    x_n: ArrayLike,
    y_e: ArrayLike,
    psi: ArrayLike,
    psi_d: ArrayLike,
    waypoints: ArrayLike,
    leg: ArrayLike | None = None,
    switching_radius: float | None = None,
) -> dict[str, float]:
    """The path-following metrics of a run, a flat dict of floats.

    RMS values are means over the samples (a uniform sample grid); maxima are of the absolute
    value. Keys:

    - ``cte_rms``, ``cte_max`` (m): cross-track error of each sample to its active leg;
    - ``cte_rms_leg<j>``, ``cte_max_leg<j>`` (m), ``j = 1 .. n - 1``: over the samples on leg
      ``j`` (NaN if none);
    - ``psi_err_rms``, ``psi_err_max`` (rad): ``wrap(psi - psi_d)`` to ``(-pi, pi]``;
    - ``t_wp<j>`` (s), ``j = 1 .. n - 1``: the first sample time on a later leg than ``j``
      (resolution one sample; NaN if never);
    - ``path_length`` (m); ``along_track`` (m): distance covered along the path at the last
      sample (completed legs plus the along-track position on the active one, clipped to it;
      beyond the last waypoint, the path length plus the distance along the extension);
      ``progress`` (1): ``min(along_track / path_length, 1)``;
    - ``complete`` (1.0 or 0.0): the last sample is past the last waypoint; ``t_complete``
      (s): ``t_wp<n-1>``.

    Parameters
    ----------
    t : array_like, shape (m,)
        Sample times (s).
    x_n, y_e : array_like, shape (m,)
        North and east position (m).
    psi, psi_d : array_like, shape (m,)
        Heading and desired heading (rad; wrapped or not).
    waypoints : array_like, shape (n, 2)
        ``[north, east]`` (m).
    leg : array_like of int, shape (m,), optional
        The guidance leg index per sample (0-based, as logged by the loop); if not given, it
        is replayed with :func:`replay_legs`, which needs ``switching_radius``.
    switching_radius : float, optional
        ``R_switch`` (m), for the replay.

    Returns
    -------
    dict of str to float
    """
    wp = straight_legs(waypoints)
    n = wp.shape[0]
    time = _series("t", t)
    x = _series("x_n", x_n, time.size)
    y = _series("y_e", y_e, time.size)
    heading_error = _series("psi", psi, time.size) - _series("psi_d", psi_d, time.size)
    legs = _legs(wp, x, y, time.size, leg, switching_radius)
    cte, along = _track(wp, x, y, legs)

    out: dict[str, float] = {}
    out["cte_rms"], out["cte_max"] = _rms_max(cte)
    for j in range(1, n):
        out[f"cte_rms_leg{j}"], out[f"cte_max_leg{j}"] = _rms_max(cte[legs == j - 1])
    wrapped = heading_error - 2.0 * np.pi * np.ceil((heading_error - np.pi) / (2.0 * np.pi))
    out["psi_err_rms"], out["psi_err_max"] = _rms_max(wrapped)
    for j in range(1, n):
        later = np.flatnonzero(legs >= j)
        out[f"t_wp{j}"] = float(time[later[0]]) if later.size else math.nan

    out.update(path_progress(wp, int(legs[-1]), float(along[-1])))
    out["t_complete"] = out[f"t_wp{n - 1}"]
    return out


def _legs(
    wp: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    size: int,
    leg: ArrayLike | None,
    switching_radius: float | None,
) -> NDArray[np.int64]:
    # The logged leg index, checked, or the replayed one.
    n = wp.shape[0]
    if leg is None:
        if switching_radius is None:
            raise InputError("leg: not given, so switching_radius is needed to replay it")
        return replay_legs(wp, x, y, switching_radius)
    legs = np.asarray(leg)
    if legs.shape != (size,) or not np.issubdtype(legs.dtype, np.integer):
        raise InputError(f"leg: must be an integer array of the length of t, {size}")
    if legs.min() < 0 or legs.max() > n - 1:
        raise InputError(f"leg: every index must be in 0..{n - 1}")
    return legs.astype(np.int64)


def path_progress(wp: NDArray[np.float64], k: int, along: float) -> dict[str, float]:
    """``path_length``, ``along_track``, ``progress`` and ``complete`` of :func:`path_metrics`
    for a run whose last sample is on guidance leg ``k``, ``along`` (m) into it."""
    n = wp.shape[0]
    lengths = np.hypot(*np.diff(wp, axis=0).T)
    start = np.concatenate([[0.0], np.cumsum(lengths)])
    covered = max(along, 0.0)
    covered = min(covered, lengths[k]) if k < n - 1 else covered
    along_track = float(start[k] + covered)
    return {
        "path_length": float(start[-1]),
        "along_track": along_track,
        "progress": min(along_track / float(start[-1]), 1.0),
        "complete": 1.0 if k == n - 1 else 0.0,
    }
