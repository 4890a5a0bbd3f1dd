"""The plan of a study: which runs it has, and what each run draws.

A :class:`Study` is a scenario file's controllers run on a grid of fixed values (the sweep
axes, a full grid) times ``runs`` Monte Carlo samples. Sample ``i`` draws the ``[uncertainty]``
values and its noise seed from ``SeedSequence(seed, spawn_key=(i,))``: the same sample is the
same at every grid point and for every controller (common random numbers, so that
differences between controllers or grid points are not noise), and a run depends on nothing
but its grid point, sample and controller. So a study is bit-identical whatever the number of
workers, the chunking, or the executor that ran it, and extending ``runs`` keeps the runs
already done.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import InputError
from auvsmc.files.fieldpaths import lookup
from auvsmc.files.scenario_file import ScenarioFile
from auvsmc.files.sections import SweepAxis
from auvsmc.studies.definition import StudyDefinition
from auvsmc.studies.manifest import MAX_SAMPLES
from auvsmc.studies.planned_run import PlannedRun, controller_at

__all__ = ["PlannedRun", "Study"]


def _axes(source: ScenarioFile, axes: Sequence[SweepAxis]) -> tuple[SweepAxis, ...]:
    """The file's ``[sweep]`` axes with ``axes`` added (an axis with the same key replaces the
    file's; the same key twice in ``axes`` is refused)."""
    keys = [axis.key for axis in axes]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise InputError(f"--set: {', '.join(twice)} given twice; give each path once")
    merged = {axis.key: axis for axis in source.sweep}
    merged.update({axis.key: axis for axis in axes})
    out = tuple(merged.values())
    swept = [p for axis in out for p in axis.paths]
    repeated = sorted({p for p in swept if swept.count(p) > 1})
    if repeated:
        raise InputError(f"sweep: {', '.join(repeated)} on more than one axis")
    both = sorted(set(swept) & set(source.uncertainty))
    if both:
        raise InputError(
            f"sweep: {', '.join(both)} also in [uncertainty]; a field is either swept or drawn"
        )
    return out


def _labels(source: ScenarioFile, controllers: Sequence[str] | None) -> tuple[str, ...]:
    labels = list(controllers) if controllers is not None else list(source.controllers)
    if not labels:
        raise InputError(
            "controllers: the study runs no controller; add a "
            "[controllers.asmc] section (or blc, bartoszewicz-1, ...)"
        )
    unknown = [label for label in labels if label not in source.controllers]
    if unknown:
        raise InputError(
            f"controllers: {', '.join(unknown)} not in the file; the file has "
            f"{', '.join(source.controllers)}"
        )
    return tuple(dict.fromkeys(labels))


class Study:
    """A study: the controllers of a scenario file on a grid of values times ``runs`` samples.

    Parameters
    ----------
    source : ScenarioFile
        The validated scenario file: scenario, controllers, metric settings, its
        ``[uncertainty]`` and ``[sweep]``.
    runs : int, optional
        Monte Carlo samples per grid point; default ``[study] runs``, else 1.
    seed : int, optional
        Study seed; default ``[study] seed``, else the file's ``seed``.
    axes : sequence of SweepAxis
        Grid axes besides the file's ``[sweep]`` (an axis with the same key replaces the
        file's).
    controllers : sequence of str, optional
        Labels of the file's controllers to run; default all.

    Raises
    ------
    ValueError
        For no controller, an unknown label, ``runs`` not in ``1 .. MAX_SAMPLES``, a field
        both swept and drawn, or the same axis given twice.
    """

    def __init__(
        self,
        source: ScenarioFile,
        runs: int | None = None,
        seed: int | None = None,
        axes: Sequence[SweepAxis] = (),
        controllers: Sequence[str] | None = None,
    ) -> None:
        self.source = source
        self.runs = int(runs if runs is not None else source.study.runs or 1)
        if not 1 <= self.runs <= MAX_SAMPLES:
            raise InputError(f"runs: must be in 1..{MAX_SAMPLES:,} (samples), got {self.runs:,}")
        study_seed = seed if seed is not None else source.study.seed
        seed_value = int(study_seed if study_seed is not None else source.seed)
        if seed_value < 0:
            raise InputError(f"seed: must be a non-negative integer, got {seed_value}")
        labels = _labels(source, controllers)
        self.controllers: dict[str, SlidingModeController] = {
            label: source.controllers[label] for label in labels
        }
        self.definition = StudyDefinition(
            document=source.document(),
            controllers=tuple(
                (label, type(ctrl).__qualname__) for label, ctrl in self.controllers.items()
            ),
            uncertainty=tuple(source.uncertainty.items()),
            axes=_axes(source, axes),
            metrics=source.metrics,
            seed=seed_value,
        )
        doc = self.definition.document
        self._int_paths = {
            path for path, _ in self.definition.uncertainty if type(lookup(doc, path)) is int
        }

    # --- shortcuts to the definition ----------------------------------------------------------

    @property
    def seed(self) -> int:
        return self.definition.seed

    @property
    def labels(self) -> tuple[str, ...]:
        return self.definition.labels

    @property
    def axes(self) -> tuple[SweepAxis, ...]:
        return self.definition.axes

    @property
    def points(self) -> tuple[dict[str, Any], ...]:
        return self.definition.points

    @property
    def varied(self) -> list[str]:
        return self.definition.varied

    @property
    def owners(self) -> dict[str, str | None]:
        return self.definition.owners

    # --- the plan -----------------------------------------------------------------------------

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_runs(self) -> int:
        """Runs in the study: points x samples x controllers."""
        return self.n_points * self.runs * len(self.labels)

    def run_id(self, point: int, sample: int, controller: int) -> int:
        """The id of a run; sample-major, so that more samples only add ids."""
        return (sample * self.n_points + point) * len(self.labels) + controller

    def sample(self, index: int) -> tuple[int, dict[str, Any]]:
        """The noise seed and the drawn values of sample ``index``."""
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index,)))
        noise_seed = int(rng.integers(0, 2**63 - 1))
        values: dict[str, Any] = {}
        for path, dist in self.definition.uncertainty:
            value = dist.draw(rng)
            values[path] = round(value) if path in self._int_paths else value
        return noise_seed, values

    def planned_runs(self, runs: Iterable[int]) -> list[PlannedRun]:
        """The planned runs of the given run ids (in that order)."""
        n_ctrl = len(self.labels)
        out = []
        cached: tuple[int, tuple[int, dict[str, Any]]] | None = None
        for run in runs:
            rest, c = divmod(run, n_ctrl)
            sample, point = divmod(rest, self.n_points)
            if cached is None or cached[0] != sample:
                cached = (sample, self.sample(sample))
            noise_seed, drawn = cached[1]
            values = {**drawn, **self.points[point]}
            out.append(PlannedRun(run, point, sample, self.labels[c], noise_seed, values))
        return out

    def sampling_warnings(self) -> list[str]:
        """Sampling-time warnings of the nominal controllers at every grid point's Ts."""
        out: list[str] = []
        if not getattr(self.source.scenario, "runs_law", True):  # a baseline or manoeuvre
            return out
        doc = self.definition.document
        for point in self.points:
            ts = point.get("ts", self.source.scenario.ts)
            for label, base in self.controllers.items():
                ctrl = controller_at(base, doc, label, point, self.owners)
                if isinstance(ctrl, SlidingModeController):
                    out += [w for w in ctrl.sampling_warnings(ts) if w not in out]
        return out
