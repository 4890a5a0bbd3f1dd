"""One run of a study as planned, and the controller it runs.

Owns :class:`PlannedRun` (where a run is in the study, its noise seed and its varied values)
and :func:`controller_at` (a controller with a run's values of its own fields). The plan
(:mod:`auvsmc.studies.plan`) makes planned runs and checks its controllers with
:func:`controller_at`; the workers (:mod:`auvsmc.studies.chunks`) run them, and the tuning
trials make their own. The plan and the workers do not import each other (import-linter).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from auvsmc.control.controllers import SlidingModeController
from auvsmc.files.fieldpaths import assign
from auvsmc.files.validation import one_line_errors

__all__ = ["PlannedRun", "controller_at"]


@dataclass(frozen=True)
class PlannedRun:
    """One run of a study: where it is in the study, its noise seed and its varied values."""

    run: int
    point: int
    sample: int
    controller: str
    noise_seed: int
    values: Mapping[str, Any]


def controller_at(
    base: SlidingModeController,
    doc: Mapping[str, Any],
    label: str,
    values: Mapping[str, Any],
    owners: Mapping[str, str | None],
) -> SlidingModeController | str:
    """Controller ``label`` with the run's values of its own fields, or the validation error."""
    own = {p: v for p, v in values.items() if owners[p] == label}
    if not own:
        return base
    params = assign(doc, own)["controllers"][label]
    try:
        return type(base).model_validate(params)
    except ValidationError as exc:
        return one_line_errors(exc, type(base), ("controllers", label))
