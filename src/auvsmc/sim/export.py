"""The interchange formats of one run: an :class:`xarray.Dataset` (and NetCDF through it), a
MATLAB ``.mat`` file, and the notebook view (``_repr_html_``) of a
:class:`~auvsmc.sim.result.SimulationResult`.

Units and long names come from :data:`auvsmc.sim.labels.SIGNAL_UNITS`; the metadata (status,
message, law, seed, engine, the exact settings and the provenance of the export) is the same
in every format. xarray, netCDF4, scipy.io and the metrics are imported when used: importing
:mod:`auvsmc.sim` loads none of them (nor matplotlib).
"""

from __future__ import annotations

import html
import json
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auvsmc.io import write_atomic
from auvsmc.provenance import provenance
from auvsmc.sim.labels import headline_metrics, metric_label, signal_attrs

if TYPE_CHECKING:
    from auvsmc.sim.result import SimulationResult

__all__ = [
    "SAVE_FORMATS",
    "mat_names",
    "metadata_attrs",
    "result_html",
    "to_mat",
    "to_netcdf",
    "to_xarray",
]

#: The file suffixes :meth:`SimulationResult.save` writes.
SAVE_FORMATS = (".csv", ".parquet", ".nc", ".mat")
#: MATLAB's limit on the length of a variable or field name (``namelengthmax``).
_MAT_NAME_MAX = 31


def _law(res: SimulationResult) -> str:
    return res.controller.display_name if res.controller is not None else ""


def metadata_attrs(res: SimulationResult) -> dict[str, Any]:
    """The metadata of a run as flat attributes (strings and numbers only, as NetCDF and MAT
    files hold them): ``status``, ``message``, ``law``, ``seed`` (``-1``: none), ``spawn_key``,
    ``engine``, ``failure_time`` (NaN if ``ok``), ``settings`` (the JSON of
    :attr:`~auvsmc.sim.result.SimulationResult.settings`: scenario, controller, seed, engine,
    enough to repeat the run) and ``provenance`` (the JSON of
    :func:`auvsmc.provenance.provenance`: auvsmc's version and commit, the packages, the
    machine, the command and the date of the export)."""
    return {
        "status": res.status,
        "message": res.message,
        "law": _law(res),
        "seed": -1 if res.seed is None else int(res.seed),
        "spawn_key": json.dumps(list(res.spawn_key)),
        "engine": res.engine,
        "failure_time": math.nan if res.failure_time is None else float(res.failure_time),
        "failure_state": json.dumps(res.failure_state),
        "settings": json.dumps(res.settings, default=str),
        "provenance": json.dumps(provenance(seed=res.seed), default=str),
    }


def to_xarray(res: SimulationResult) -> Any:
    """The signals as an :class:`xarray.Dataset`: dimension and index coordinate ``t``, one
    variable per signal (SPEC §5 names) with attributes ``units`` and ``long_name``, and the
    run's metadata (:func:`metadata_attrs`) as the dataset's attributes."""
    import xarray as xr

    t = np.asarray(res.signals["t"], dtype=np.float64)
    data = {
        name: xr.Variable(("t",), np.asarray(values), attrs=signal_attrs(name, res.spec))
        for name, values in res.signals.items()
        if name != "t"
    }
    coords = {"t": xr.Variable(("t",), t, attrs=signal_attrs("t", res.spec))}
    return xr.Dataset(data, coords=coords, attrs=metadata_attrs(res))


def to_netcdf(res: SimulationResult, path: str | Path) -> Path:
    """Write :func:`to_xarray` as NetCDF-4 (engine ``netcdf4``), atomically.

    Raises
    ------
    ImportError
        Without the netCDF4 package (the ``netcdf`` extra), saying how to install it.
    """
    try:
        import netCDF4  # noqa: F401  (the engine; xarray would fall back to NetCDF-3)
    except ImportError:
        raise ImportError(
            "writing .nc needs the netCDF4 package: pip install 'auvsmc[netcdf]'"
        ) from None
    ds = to_xarray(res)
    return write_atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4"))


def mat_names(names: list[str]) -> dict[str, str]:
    """Each name -> a MATLAB identifier (a letter, then letters, digits and ``_``; at most 31
    characters), unique. SPEC §5's names are already identifiers and stay as they are.

    Examples
    --------
    >>> mat_names(["t", "delta_b_act", "2nd-state", "meta"])
    {'t': 't', 'delta_b_act': 'delta_b_act', '2nd-state': 'x2nd_state', 'meta': 'meta_2'}
    >>> [len(n) for n in mat_names(["k" * 40, "k" * 41]).values()]
    [31, 31]
    """
    out: dict[str, str] = {}
    for name in names:
        ident = re.sub(r"\W", "_", name, flags=re.ASCII)
        if not ident or not ident[0].isalpha():
            ident = "x" + ident
        ident = base = ident[:_MAT_NAME_MAX]
        n = 1
        while ident in out.values() or ident == "meta":
            n += 1
            ident = f"{base[: _MAT_NAME_MAX - len(str(n)) - 1]}_{n}"
        out[name] = ident
    return out


def to_mat(res: SimulationResult, path: str | Path) -> Path:
    """Write the signals as a MATLAB ``.mat`` file (format 5, :func:`scipy.io.savemat`),
    atomically: one column vector per signal (:func:`mat_names`), and a struct ``meta`` with
    the run's metadata (:func:`metadata_attrs`), ``names`` (the SPEC §5 name of each variable)
    and ``units`` (one field per variable)."""
    from scipy.io import savemat

    names = mat_names(list(res.signals))
    content: dict[str, Any] = {
        names[name]: np.asarray(values, dtype=np.float64) for name, values in res.signals.items()
    }
    meta = metadata_attrs(res)
    meta["names"] = {ident: name for name, ident in names.items()}
    meta["units"] = {ident: signal_attrs(name, res.spec)["units"] for name, ident in names.items()}
    content["meta"] = meta

    def write(tmp: Path) -> None:
        with tmp.open("wb") as fh:
            savemat(fh, content, oned_as="column", long_field_names=True)

    return write_atomic(path, write)


def _sparkline(res: SimulationResult, width: int = 320, height: int = 90) -> str:
    """A small SVG of ``y`` and ``y_d`` against ``t`` (at most ``width`` points each), drawn
    by hand: no matplotlib, well under a millisecond."""
    t = np.asarray(res.signals["t"], dtype=np.float64)
    series = [(name, res.signals.get(name)) for name in ("y_d", "y")]
    lines = [(name, np.asarray(v, dtype=np.float64)) for name, v in series if v is not None]
    if t.size < 2 or not lines:
        return ""
    step = max(1, t.size // width)
    t = t[::step]
    values = [v[::step] for _, v in lines]
    finite = np.concatenate([v[np.isfinite(v)] for v in values])
    if finite.size == 0 or not np.isfinite(t).all():
        return ""
    lo, hi = float(finite.min()), float(finite.max())
    span = hi - lo or 1.0
    t0, t1 = float(t[0]), float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0
    paths = []
    for (name, _), v, color in zip(lines, values, ("#888", "#1f77b4"), strict=False):
        ok = np.isfinite(v)
        xs = (t[ok] - t0) / (t1 - t0) * (width - 4) + 2
        ys = height - 2 - (v[ok] - lo) / span * (height - 4)
        points = " ".join(f"{x:.1f},{y:.1f}" for x, y in zip(xs, ys, strict=True))
        dash = ' stroke-dasharray="4 2"' if name == "y_d" else ""
        paths.append(
            f'<polyline fill="none" stroke="{color}" stroke-width="1.2"{dash} points="{points}">'
            f"<title>{name}</title></polyline>"
        )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'role="img" aria-label="y (solid) and y_d (dashed) against t">{"".join(paths)}</svg>'
    )


def result_html(res: SimulationResult) -> str:
    """The notebook view of a run: status, duration, law, seed and message; the headline
    metrics (:func:`auvsmc.sim.labels.headline_metrics`, the applied rudder first where
    actuators are modelled); and a small plot of ``y`` and ``y_d``."""
    from auvsmc.sim.feasibility import actuators_modelled
    from auvsmc.sim.metrics import MetricSettings

    actuated = actuators_modelled(res.scenario)
    row = MetricSettings().summary(res) if "e_y" in res.signals else {}
    cells = []
    for key in headline_metrics(actuated):
        if key not in row:
            continue
        value = row[key]
        text = value if isinstance(value, str) else f"{float(value):.4g}"
        label = html.escape(metric_label(key, actuated=actuated, spec=res.spec))
        cells.append(f"<tr><th style='text-align:left'>{label}</th><td>{text}</td></tr>")
    law = html.escape(_law(res) or "–")
    seed = "–" if res.seed is None else str(res.seed)
    head = (
        f"<b>SimulationResult</b> · status <b>{html.escape(res.status)}</b> · "
        f"duration {res.duration:g} · {len(res)} samples · law {law} · seed {seed}"
    )
    return (
        f"<div><p>{head}</p><p>{html.escape(res.message)}</p>"
        f"<div style='display:flex;gap:1em;align-items:flex-start'>"
        f"<table>{''.join(cells)}</table>{_sparkline(res)}</div></div>"
    )
