"""The result of one run: named signals (SPEC §5), status, message and the exact settings."""

from __future__ import annotations

import importlib
import json
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from auvsmc.errors import InputError
from auvsmc.io import check_new, write_atomic
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from auvsmc.control.controllers import SlidingModeController
    from auvsmc.model.scenario import Scenario

__all__ = ["SimulationResult"]


@dataclass(frozen=True)
class SimulationResult:
    """One simulation run.

    Attributes
    ----------
    signals : dict of str to ndarray
        Sampled signals at ``t_k = k Ts`` by their SPEC §5 names, in the order of SPEC §5
        (controller-state signals such as ``k_hat_1`` between ``delta_b`` and ``d_v``); also
        reachable as ``result["y"]`` or ``result.y``. ``delta_s``, ``delta_b`` are held on
        ``[t_k, t_k+1)``.
    status : str
        ``ok``, ``singular`` (B_n of eq. (18) not invertible) or ``diverged``.
    message : str
        Human-readable outcome; for a failure, its time, state and reason.
    scenario, controller : Scenario, SlidingModeController
        The exact models that ran.
    seed : int or None
        Entropy of the noise ``SeedSequence`` (repeat the run with ``seed=result.seed``, or
        ``SeedSequence(seed, spawn_key=spawn_key)`` for a spawned one).
    spawn_key : tuple of int
        Spawn key of that ``SeedSequence`` (empty unless it was spawned from another).
    engine : str
        ``compiled`` or ``python``.
    failure_time : float or None
        Time of the failure (``None`` if ``ok``).
    failure_state : dict or None
        State at the failure.
    spec : ModelSpec
        The vehicle family's spec: what the signals are named and measured in (the paper's
        for a result read from a file of the paper's layout).
    """

    signals: dict[str, NDArray[np.float64]]
    status: str
    message: str
    scenario: Scenario | None = None
    controller: SlidingModeController | None = None
    seed: int | None = None
    spawn_key: tuple[int, ...] = ()
    engine: str = ""
    failure_time: float | None = None
    failure_state: dict[str, float] | None = None
    spec: ModelSpec = PAPER_SPEC

    @property
    def ok(self) -> bool:
        """``True`` if the run reached the end of the scenario."""
        return self.status == "ok"

    @property
    def names(self) -> tuple[str, ...]:
        """Signal names in export order."""
        return tuple(self.signals)

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.signals)}") from None

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        signals = self.__dict__.get("signals")
        if signals is not None and name in signals:
            return signals[name]
        raise AttributeError(name)

    def __iter__(self) -> Iterator[str]:
        return iter(self.signals)

    def __len__(self) -> int:
        return len(self.signals["t"])

    @property
    def duration(self) -> float:
        """Time of the last sample."""
        t = self.signals["t"]
        return float(t[-1]) if len(t) else math.nan

    def to_dataframe(self) -> pd.DataFrame:
        """All signals as columns (SPEC §5 names), one row per sample."""
        import pandas as pd  # on first use: not with ``import auvsmc``

        return pd.DataFrame(self.signals)

    def to_csv(self, path: str | Path) -> Path:
        """Write the signals as CSV (full float precision), atomically."""
        frame = self.to_dataframe()
        return write_atomic(path, lambda tmp: frame.to_csv(tmp, index=False, float_format="%.17g"))

    def to_parquet(self, path: str | Path) -> Path:
        """Write the signals as Parquet, atomically; status, message and settings go to the
        file metadata (key ``auvsmc``)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(self.to_dataframe(), preserve_index=False)
        meta = {**(table.schema.metadata or {}), b"auvsmc": json.dumps(self.metadata()).encode()}
        table = table.replace_schema_metadata(meta)
        return write_atomic(path, lambda tmp: pq.write_table(table, tmp))

    def to_xarray(self) -> Any:
        """The signals as an :class:`xarray.Dataset`: ``t`` the index coordinate, each signal a
        variable with ``units`` and ``long_name``, the status, message, law, seed, settings
        and provenance as attributes (:func:`auvsmc.sim.export.to_xarray`; needs xarray)."""
        from auvsmc.sim.export import to_xarray

        return to_xarray(self)

    def save(self, path: str | Path, force: bool = True) -> Path:
        """Write by the file's extension: ``.csv``, ``.parquet``, ``.nc`` (NetCDF-4 of
        :meth:`to_xarray`; the ``netcdf`` extra) or ``.mat`` (MATLAB, one column per signal
        and a struct ``meta``; :func:`auvsmc.sim.export.to_mat`).

        With ``force=False`` an existing file is an error
        (:class:`~auvsmc.io.OutputExistsError`).
        """
        from auvsmc.sim.export import SAVE_FORMATS, to_mat, to_netcdf

        suffix = Path(path).suffix.lower()
        if suffix not in SAVE_FORMATS:
            raise InputError(
                f"path: must end in {', '.join(SAVE_FORMATS[:-1])} or {SAVE_FORMATS[-1]}, "
                f"got {str(path)!r}"
            )
        check_new(path, force)
        if suffix == ".nc":
            return to_netcdf(self, path)
        if suffix == ".mat":
            return to_mat(self, path)
        return self.to_csv(path) if suffix == ".csv" else self.to_parquet(path)

    def _repr_html_(self) -> str:
        """The notebook view: status, duration, law, the headline metrics and a small plot
        of ``y`` and ``y_d`` (hand-made SVG; :func:`auvsmc.sim.export.result_html`)."""
        from auvsmc.sim.export import result_html

        return result_html(self)

    def plot(self, panels: Sequence[str] | None = None) -> Figure:
        """The standard figure of this run: the named panels ``outputs`` (y, ψ and their
        references), ``errors``, ``rudders``, ``sliding`` and ``state`` (the controller state,
        if any), the disturbance windows shaded (:func:`auvsmc.plots.panels.run_figure`).

        Save it with ``fig.savefig("run.png")`` or :func:`auvsmc.plots.style.save_figure`.
        """
        # The presentation layer sits above sim, so sim may not import it: it is loaded by name
        # when a figure is asked for, the way pandas' DataFrame.plot loads its plotting backend
        # (pandas.plotting._core._get_plot_backend). Simulating never imports matplotlib.
        backend = importlib.import_module("auvsmc.plots")
        figure: Figure = backend.run_figure(self, panels)
        return figure

    @property
    def settings(self) -> dict[str, Any]:
        """Scenario, controller (name and parameters), seed and engine, as plain data."""
        return {
            "scenario": self.scenario.settings() if self.scenario is not None else None,
            "controller": self.controller.settings() if self.controller is not None else None,
            "seed": self.seed,
            "spawn_key": list(self.spawn_key),
            "engine": self.engine,
        }

    def metadata(self) -> dict[str, Any]:
        """Status, message, failure and settings as plain data."""
        fields = ("status", "message", "failure_time", "failure_state", "settings")
        return {name: getattr(self, name) for name in fields}

    def __repr__(self) -> str:
        return (
            f"SimulationResult(status={self.status!r}, samples={len(self)}, "
            f"duration={self.duration:g}, message={self.message!r})"
        )
