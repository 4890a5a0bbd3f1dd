"""Dotted field paths into a scenario file: ``noise.y.snr_db``, ``controllers.blc.phi``.

A study varies fields by path. Paths address the *document* of a scenario file: every field of
the scenario with its defaults filled in, and ``controllers.<label>.<parameter>`` for the
file's controllers. Parts are keys or list indices (``disturbances.0.amplitude``,
``controllers.blc.k.1``). For the plant coefficients, ``coefficients.a11`` .. ``b22`` name the
entries of ``A`` and ``B`` (SPEC §1) and ``coefficients.Yv`` (any Table-1 name) the
hydrodynamic quantities; a named source (``printed``, ``table1``) is expanded to its values
when one of them is varied.
"""

from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Mapping
from typing import Any

from auvsmc.control.controllers import SlidingModeController
from auvsmc.errors import PathError
from auvsmc.model.coefficients import (
    HYDRODYNAMIC_NAMES,
    MATRIX_NAMES,
    TABLE1,
    HydrodynamicCoefficients,
    PlantCoefficients,
)
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import family_of

__all__ = ["PathError", "assign", "controller_label", "document", "is_number", "lookup", "split"]


def _tuples_as_lists(value: Any) -> Any:
    """Nested tuples as lists (``None`` kept: a part that is off stays in the document)."""
    if isinstance(value, Mapping):
        return {k: _tuples_as_lists(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_tuples_as_lists(v) for v in value]
    return value


def document(
    scenario: Scenario | Any, controllers: Mapping[str, SlidingModeController]
) -> dict[str, Any]:
    """The full document of a scenario file: every scenario field and every controller's,
    and the ``family`` of a scenario that is not the paper's."""
    doc = _tuples_as_lists(scenario.model_dump(mode="python"))
    family = family_of(scenario).spec.family
    if family != PAPER_SPEC.family:  # the paper's documents (and study ids) stay as they were
        doc = {"family": family, **doc}
    doc["controllers"] = {
        label: _tuples_as_lists(ctrl.model_dump(mode="python"))
        for label, ctrl in controllers.items()
    }
    return doc


def split(path: str) -> tuple[str | int, ...]:
    """The parts of a dotted path; integer parts are list indices.

    Coefficient aliases become the parts of the model field (``coefficients.a21`` ->
    ``("coefficients", "A", 1, 0)``); a rudder's name (an input of the paper family's spec)
    indexes the per-rudder fields of ``rudders`` (``rudders.max_angle.delta_b`` ->
    ``("rudders", "max_angle", 1)``).

    Examples
    --------
    >>> split("disturbances.0.amplitude")
    ('disturbances', 0, 'amplitude')
    >>> split("coefficients.b12")
    ('coefficients', 'B', 0, 1)
    >>> split("rudders.time_constant.delta_s")
    ('rudders', 'time_constant', 0)
    """
    if not isinstance(path, str) or not path or any(not p for p in path.split(".")):
        raise PathError(f"{path!r}: a path is dot-separated field names, such as 'noise.y.snr_db'")
    parts: list[str | int] = [int(p) if p.isdigit() else p for p in path.split(".")]
    if len(parts) == 2 and parts[0] == "coefficients" and parts[1] in MATRIX_NAMES:
        name = str(parts[1])
        parts = ["coefficients", name[0].upper(), int(name[1]) - 1, int(name[2]) - 1]
    if len(parts) == 3 and parts[0] == "rudders" and parts[2] in PAPER_SPEC.inputs:
        parts[2] = PAPER_SPEC.inputs.index(str(parts[2]))
    return tuple(parts)


def controller_label(path: str) -> str | None:
    """The controller a path belongs to (``controllers.blc.phi`` -> ``"blc"``); ``None`` for a
    scenario field.

    Examples
    --------
    >>> controller_label("controllers.blc.k.1"), controller_label("noise.y.snr_db")
    ('blc', None)
    """
    parts = split(path)
    return str(parts[1]) if parts[0] == "controllers" and len(parts) > 1 else None


def _expand_coefficients(doc: dict[str, Any], parts: tuple[str | int, ...]) -> None:
    """Replace a named coefficient source by its values when a path goes inside it."""
    if len(parts) < 2 or parts[0] != "coefficients" or not isinstance(doc.get("coefficients"), str):
        return
    source = doc["coefficients"]
    if parts[1] in HYDRODYNAMIC_NAMES:
        if source != "table1":
            raise PathError(
                f"{'.'.join(map(str, parts))}: a Table-1 quantity varies only with "
                "coefficients = 'table1' (the printed matrices have no Table 1)"
            )
        values: HydrodynamicCoefficients | PlantCoefficients = TABLE1
    else:
        values = PlantCoefficients() if source == "printed" else TABLE1.to_plant()
    doc["coefficients"] = _tuples_as_lists(values.model_dump(mode="python"))


def _step(node: Any, part: str | int, done: tuple[str | int, ...]) -> Any:
    where = ".".join(map(str, done)) or "(file)"
    here = ".".join(map(str, (*done, part)))
    if isinstance(node, Mapping):
        if part not in node:
            keys = [str(k) for k in node]
            hint = difflib.get_close_matches(str(part), keys, n=1, cutoff=0.6)
            tail = f"; did you mean {'.'.join(map(str, (*done, hint[0])))!r}?" if hint else ""
            return PathError(
                f"{here}: no such field{tail} (fields of {where}: {', '.join(keys) or 'none'})"
            )
        return node[part]
    if isinstance(node, list):
        if not isinstance(part, int) or part >= len(node):
            return PathError(
                f"{here}: {where} is a list of {len(node)}; give an index 0..{len(node) - 1}"
            )
        return node[part]
    if node is None:
        return PathError(
            f"{here}: {where} is off in the file; switch it on (give its table) to vary its fields"
        )
    return PathError(f"{here}: {where} is a value ({node!r}), it has no fields")


def lookup(doc: Mapping[str, Any], path: str) -> Any:
    """The value at ``path`` in a document (see :func:`document`).

    Raises
    ------
    PathError
        If the path names no field; the message says which part and what is there.
    """
    parts = split(path)
    if parts[0] == "seed":
        raise PathError(
            "seed: a study draws every run's noise seed from its own seed; set the "
            "study seed with --seed or [study] seed"
        )
    work = dict(doc)
    _expand_coefficients(work, parts)
    node: Any = work
    for i, part in enumerate(parts):
        node = _step(node, part, parts[:i])
        if isinstance(node, PathError):
            raise node
    if isinstance(node, list) and all(_is_number(v) for v in node):
        # A pair of numbers (a gain per channel): a value may set it as the file does
        # (`k = 8` sets both channels); `PATH.0` sets one channel.
        return node
    if isinstance(node, Mapping | list):
        inner = node if isinstance(node, Mapping) else range(len(node))
        raise PathError(
            f"{path}: is a table of fields, not a value; name one of its fields "
            f"({', '.join(map(str, inner))})"
        )
    return node


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def assign(doc: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``doc`` with each ``path: value`` of ``values`` set (paths checked by
    :func:`lookup`)."""
    out = copy.deepcopy(dict(doc))
    for path, value in values.items():
        parts = split(path)
        _expand_coefficients(out, parts)
        node: Any = out
        for part in parts[:-1]:
            node = node[part]
        node[parts[-1]] = value
    return out


def is_number(value: Any) -> bool:
    """True for an int or float that is not a bool and not NaN."""
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and not (isinstance(value, float) and math.isnan(value))
    )
