"""The options of ``montecarlo`` and ``sweep`` and the study they describe, checked before
anything runs: :class:`StudyOptions` as given on the command line, and :func:`plan_study`,
which builds the study and refuses (as :class:`~auvsmc.cli.common.UserError`) every bad
option, an output that may not be written, or a study too large for the memory or the disk,
before the plan is printed."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from auvsmc.cli.common import UserError, load_file
from auvsmc.sim.defaults import CHUNK_SIZE, DEFAULT_LANES

__all__ = ["StudyOptions", "plan_study"]


def _sample_ranges(text: str | None, runs: int) -> list[range]:
    """``--trajectories 0-9,42`` as ranges of sample indices (not yet expanded)."""
    if not text:
        return []
    out: list[range] = []
    for part in text.split(","):
        first, sep, last = part.strip().partition("-")
        try:
            lo = int(first)
            hi = int(last) if sep else lo
        except ValueError:
            raise UserError(
                f"--trajectories: expected sample numbers such as 0-9,42, got {part!r}"
            ) from None
        if not 0 <= lo <= hi < runs:
            raise UserError(f"--trajectories: samples must be in 0..{runs - 1}, got {part!r}")
        out.append(range(lo, hi + 1))
    return out


def _count(ranges: list[range]) -> int:
    """How many samples the ranges hold (overlaps once), without expanding them."""
    count, end = 0, 0
    for r in sorted(ranges, key=lambda r: r.start):
        count += max(0, r.stop - max(r.start, end))
        end = max(end, r.stop)
    return count


def _samples(ranges: list[range]) -> list[int]:
    """The sample indices of :func:`_sample_ranges`, sorted, each once."""
    return sorted({s for r in ranges for s in r})


@dataclass(frozen=True)
class StudyOptions:
    """The options of ``montecarlo`` and ``sweep``, as given on the command line."""

    file: Path
    out: Path
    runs: int | None = None
    seed: int | None = None
    sets: list[str] = field(default_factory=list)
    controllers: str | None = None
    workers: int | None = None
    dask: str | None = None
    chunk_size: int = CHUNK_SIZE
    #: ``--engine`` and ``--lanes`` (:func:`auvsmc.studies.runner.run_study`'s).
    engine: str = "lanes"
    lanes: int = DEFAULT_LANES
    resume: bool = False
    force: bool = False
    trajectories: str | None = None
    trajectory_store: Path | None = None
    #: ``sweep``: at least one axis is required.
    need_axes: bool = False
    #: Import the code the file names (``law = "module:Class"``).
    allow_import: bool = False
    #: ``--max-memory`` / ``--max-disk`` as given (sizes such as ``8G``).
    max_memory: str | None = None
    max_disk: str | None = None

    def limits(self) -> dict[str, int | None]:
        """``max_memory`` and ``max_disk`` in bytes (``None``: the defaults)."""
        from auvsmc.studies.budget import parse_size

        try:
            return {
                key: None if text is None else parse_size(text, f"--{key.replace('_', '-')}")
                for key, text in (("max_memory", self.max_memory), ("max_disk", self.max_disk))
            }
        except ValueError as exc:
            raise UserError(str(exc)) from None

    def check(self) -> None:
        """Raise :class:`UserError` for options that contradict each other or are out of
        range (before the file is read)."""
        if self.resume and self.force:
            raise UserError("--resume and --force: give one (continue the study, or start again)")
        if self.workers is not None and self.workers < 1:
            raise UserError(f"--workers: must be >= 1, got {self.workers}")
        if self.chunk_size < 1:
            raise UserError(f"--chunk-size: must be >= 1, got {self.chunk_size}")
        if self.lanes < 1:
            raise UserError(f"--lanes: must be >= 1, got {self.lanes}")
        self.limits()


def plan_study(opts: StudyOptions) -> tuple[Any, list[int]]:
    """The study of the options and its trajectory samples; every usage error as UserError."""
    from auvsmc.files.sections import parse_set
    from auvsmc.studies.runner import check_study_budget
    from auvsmc.studies.study import Study, check_study_run

    opts.check()
    spec = load_file(opts.file, opts.allow_import)
    doc = spec.document()
    try:
        axes = [parse_set(text, doc, spec.controllers) for text in opts.sets]
        names = opts.controllers
        labels = [n.strip() for n in names.split(",") if n.strip()] if names else None
        study = Study(spec, runs=opts.runs, seed=opts.seed, axes=axes, controllers=labels)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if opts.need_axes and not study.axes:
        raise UserError("sweep: no axis; give --set PATH=V1,V2,... (or a [sweep] section)")
    ranges = _sample_ranges(opts.trajectories, study.runs)
    if ranges and opts.trajectory_store is None:
        raise UserError("--trajectories: give the store with --trajectory-store PATH.zarr")
    try:  # every refusal comes before the plan is printed
        # The size first, from the count: 0-99999999 is not expanded before it is refused.
        count = _count(ranges)
        limits = opts.limits()
        check_study_budget(
            study, opts.out, opts.trajectory_store, count, chunk_size=opts.chunk_size, **limits
        )
        samples = _samples(ranges)
        check_study_run(
            study,
            opts.out,
            workers=opts.workers,
            chunk_size=opts.chunk_size,
            resume=opts.resume,
            force=opts.force,
            trajectories=opts.trajectory_store,
            trajectory_samples=samples,
            **limits,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    return study, samples
