"""Scenario files (TOML): one file describes a scenario, the noise seed and the controllers to run.

The file's keys are the fields of :class:`~auvsmc.model.scenario.Scenario` (every knob of SPEC
§1-§4), plus ``seed``, a ``[metrics]`` section (windows and tolerances of SPEC §6) and a
``[controllers.NAME]`` section per controller, whose keys are that controller's parameters.
``NAME`` is a registry name (``asmc``, ``blc``, ``bartoszewicz-1``, ``bartoszewicz-2``) or any
label with a ``law = "<registry name>"`` key, so that variants of one law can be compared
(``[controllers.blc-thin]``, ``law = "blc"``, ``phi = 0.02``). TOML has no null: ``false``
switches an optional part off (``noise = false``, ``variation = false``). The study sections
``[study]``, ``[uncertainty]`` and ``[sweep]`` are described in :mod:`auvsmc.files.sections`.

The pydantic models are the single source of truth for defaults and ranges: a missing key takes
the model's default, and :func:`paper_file` writes the paper scenario from the models.
Validation reports every error at once, each with its field path (``noise.y.snr_db``), the bad
value and what is allowed; unknown keys get a "did you mean" hint.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomlkit
from pydantic import BaseModel, ValidationError

from auvsmc.control.controllers import (
    CONTROLLERS,
    PAPER_CONTROLLERS,
    SlidingModeController,
    controller,
    law_class,
)
from auvsmc.control.plugins import PLUGIN_ERRORS, is_import_path
from auvsmc.errors import ConfigError
from auvsmc.files.distributions import Distribution
from auvsmc.files.fieldpaths import document as document_of
from auvsmc.files.reading import UnreadableFileError, parse, read_text
from auvsmc.files.sections import (
    StudySettings,
    SweepAxis,
    parse_settings,
    parse_sweep,
    parse_uncertainty,
)
from auvsmc.files.validation import errors_past_fields, format_error, shown, user_errors
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import Off, Scenario, paper_scenario
from auvsmc.sim.families import families, family_named
from auvsmc.sim.metrics import MetricSettings

__all__ = ["ConfigError", "ScenarioFile", "load", "loads", "paper_file", "read_document"]


@dataclass(frozen=True)
class ScenarioFile:
    """A validated scenario file: the scenario, the seed, the controllers (by label) and the
    metric settings."""

    #: The scenario: a :class:`Scenario` for the paper's family, else the family's own class.
    scenario: Scenario | Any
    seed: int = 0
    controllers: dict[str, SlidingModeController] = field(default_factory=dict)
    metrics: MetricSettings = field(default_factory=MetricSettings)
    #: ``[uncertainty]``: field path -> distribution (:mod:`auvsmc.files.sections`).
    uncertainty: dict[str, Distribution] = field(default_factory=dict)
    #: ``[sweep]``: the grid axes.
    sweep: tuple[SweepAxis, ...] = ()
    #: ``[study]``: runs and study seed.
    study: StudySettings = field(default_factory=StudySettings)

    def document(self) -> dict[str, Any]:
        """The full document (every field with its default) that field paths address."""
        return document_of(self.scenario, self.controllers)

    def controller(self, name: str | None = None) -> SlidingModeController:
        """The controller labelled ``name``, or the only/first one of the file."""
        if not self.controllers:
            raise ConfigError(
                [
                    "controllers: the file names no controller; add a "
                    "[controllers.asmc] section (or blc, bartoszewicz-1, ...)"
                ]
            )
        if name is None:
            return next(iter(self.controllers.values()))
        try:
            return self.controllers[name]
        except KeyError:
            raise ConfigError(
                [
                    f"controller {name!r}: not in the file; the file has "
                    f"{', '.join(self.controllers)}"
                ]
            ) from None


# --- validation --------------------------------------------------------------------------------

_TOP_KEYS = (
    "family",
    "seed",
    "controllers",
    "metrics",
    "study",
    "uncertainty",
    "sweep",
    "tune",
)


def _controller_errors(sections: Any) -> tuple[dict[str, SlidingModeController], list[str]]:
    errors: list[str] = []
    built: dict[str, SlidingModeController] = {}
    if not isinstance(sections, Mapping):
        return built, [
            f"controllers: must be a table of [controllers.NAME] sections (got {shown(sections)})"
        ]
    for label, params in sections.items():
        if not isinstance(params, Mapping):
            errors.append(
                f"controllers.{label}: must be a table of parameters (got {shown(params)})"
            )
            continue
        params = dict(params)
        law = params.pop("law", label)
        if not isinstance(law, str):
            errors.append(
                f"controllers.{label}.law: must be a registry name, a string (got {shown(law)})"
            )
            continue
        if law not in CONTROLLERS and is_import_path(law):
            try:  # ``law = "module:Class"``: imported only inside allowing_imports()
                law_class(law)
            except ValueError as exc:
                errors.append(f"controllers.{label}.law: {exc}")
                continue
        elif law not in CONTROLLERS:
            where = f"controllers.{label}" + (".law" if "law" in sections[label] else "")
            if law in PLUGIN_ERRORS:  # installed, but its import failed
                errors.append(f"{where}: plug-in law {law!r} not loaded: {PLUGIN_ERRORS[law]}")
                continue
            hint = difflib.get_close_matches(str(law), list(CONTROLLERS), n=1)
            errors.append(
                f"{where}: unknown controller {law!r}"
                + (f"; did you mean {hint[0]!r}?" if hint else "")
                + f" (allowed: {', '.join(CONTROLLERS)})"
            )
            continue
        if label != law:
            params.setdefault("label", label)
        try:
            built[label] = controller(law, **params)
        except ValidationError as exc:
            cls = law_class(law)
            errors += [
                format_error(loc, e, ("controllers", label), cls)
                for loc, e in user_errors(cls, exc.errors())
            ]
    return built, errors


def _hull_errors(document: Mapping[str, Any]) -> list[str]:
    """A normalized file that turns the drag on must say which hull it means (SPEC §10a).

    The default hull (h = 0.1, Cd = 0.5 on [-0.5, 0.5]) is the paper's vehicle at L = 1: on
    another vehicle's coefficients it would be a silent guess. An SI file's hull defaults to
    those proportions of its own length ([vehicle] length), which the file states.
    """
    drag, vehicle = document.get("drag"), document.get("vehicle", {})
    if not isinstance(drag, dict) or (isinstance(vehicle, dict) and vehicle.get("units") == "SI"):
        return []
    scale = drag.get("scale", 0.0)
    varied = [document.get(part) for part in ("sweep", "uncertainty")]
    on = (isinstance(scale, int | float) and not isinstance(scale, bool) and scale > 0.0) or any(
        isinstance(part, dict) and "drag.scale" in part for part in varied
    )
    if not on or "h" in drag or "h_table" in drag:
        return []
    return [
        "drag.h: a normalized file that turns the drag on gives its hull: h (a number in "
        "0..1000, vehicle lengths) or h_table, e.g. h = 0.1 with cd = 0.5 for the paper's "
        "vehicle (SPEC §10a)"
    ]


def _implied_family(document: Mapping[str, Any]) -> str:
    """The family a file without ``family`` means: a vehicle named by a string
    (``vehicle = "remus100"``, a torpedo preset, SPEC §11), else the paper's ([vehicle] is the
    paper family's units table)."""
    return "torpedo" if isinstance(document.get("vehicle"), str) else PAPER_SPEC.family


def _scenario_type(name: object) -> tuple[type[BaseModel], list[str]]:
    """The scenario class of the file's ``family`` (the paper's if it names none we know)."""
    known = [f.spec.family for f in families()]
    if not isinstance(name, str) or name not in known:
        return Scenario, [f"family: must be one of {', '.join(known)} (got {shown(name)})"]
    return family_named(name).scenario_type, []


def validate(document: Mapping[str, Any], source: str = "") -> ScenarioFile:
    """Validate a parsed scenario document; raise :class:`ConfigError` with every error."""
    if not isinstance(document, Mapping):
        raise ConfigError([f"(file): must be a TOML table, got {shown(document)}"], source)
    body = {k: v for k, v in document.items() if k not in _TOP_KEYS}
    errors: list[str] = []
    seed = document.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        errors.append(f"seed: must be a non-negative integer (got {shown(seed)})")
    controllers, ctrl_errors = _controller_errors(document.get("controllers", {}))
    metrics = MetricSettings()
    try:
        metrics = MetricSettings.model_validate(document.get("metrics", {}))
    except ValidationError as exc:
        errors += [
            format_error(loc, e, ("metrics",), MetricSettings)
            for loc, e in user_errors(MetricSettings, exc.errors())
        ]
    scenario = checked = None
    scenario_type, family_errors = _scenario_type(document.get("family", _implied_family(document)))
    errors += family_errors
    try:
        scenario = checked = scenario_type.model_validate(body)
    except ValidationError as exc:
        found = user_errors(scenario_type, exc.errors())
        errors += [format_error(loc, e, (), scenario_type) for loc, e in found]
        # Every stage at once: the checks the first errors stopped, on the other fields.
        checked, more = errors_past_fields(scenario_type, body, [loc for loc, _ in found])
        errors += [e for e in more if e not in errors]
    errors += ctrl_errors + _hull_errors(document)
    study, study_errors = parse_settings(document.get("study", {}))
    errors += study_errors
    if checked is None or ctrl_errors:
        raise ConfigError(errors, source)
    # The paths of the study sections address the validated document (the bad fields at
    # their defaults if there were any): checked after it.
    doc = document_of(checked, controllers)
    uncertainty, uncertainty_errors = parse_uncertainty(document.get("uncertainty", {}), doc)
    sweep, sweep_errors = parse_sweep(document.get("sweep", {}), doc, controllers)
    errors += uncertainty_errors + sweep_errors
    drawn_and_swept = set(uncertainty) & {p for axis in sweep for p in axis.paths}
    errors += [
        f"sweep.{path}: is also in [uncertainty]; a field is either swept or drawn"
        for path in sorted(drawn_and_swept)
    ]
    if errors or scenario is None:
        raise ConfigError(errors, source)
    return ScenarioFile(
        scenario=scenario,
        seed=int(seed),
        controllers=controllers,
        metrics=metrics,
        uncertainty=uncertainty,
        sweep=tuple(sweep),
        study=study,
    )


def loads(text: str, source: str = "") -> ScenarioFile:
    """Parse and validate a scenario file's text."""
    try:
        document = parse(text)
    except UnreadableFileError as exc:
        raise ConfigError([str(exc)], source) from None
    return validate(document, source)


def read_document(path: str | Path) -> dict[str, Any]:
    """The parsed TOML document of a file, read within the bounds of
    :mod:`auvsmc.files.reading` (a regular file of at most 10 MB, 32 levels deep).

    Raises
    ------
    ConfigError
        Saying why the file is not read.
    """
    try:
        return parse(read_text(path))
    except UnreadableFileError as exc:
        raise ConfigError([str(exc)], str(path)) from None


def load(path: str | Path) -> ScenarioFile:
    """Read, parse and validate a scenario file."""
    return validate(read_document(path), str(path))


# --- writing -----------------------------------------------------------------------------------


def _toml_ready(value: Any) -> Any:
    """Model dump -> TOML-compatible values: tuples as lists, ``None`` entries dropped (TOML has
    no null)."""
    if isinstance(value, dict):
        return {k: _toml_ready(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [_toml_ready(v) for v in value]
    return value


def _toml_value(model: BaseModel, key: str) -> Any:
    """A model field as a TOML item (scalar or array) or table (nested model, terms)."""
    sub = getattr(model, key)
    if isinstance(sub, BaseModel):
        return _table(sub)
    if isinstance(sub, tuple) and sub and isinstance(sub[0], BaseModel):
        aot = tomlkit.aot()
        for part in sub:
            aot.append(_table(part))
        return aot
    item = tomlkit.item(_toml_ready(model.model_dump(mode="python", include={key})[key]))
    note = type(model).model_fields[key].description
    if note:
        item.comment(note)
    return item


def _table(model: BaseModel) -> Any:
    """A TOML table of a model's fields, each commented with its description.

    Plain values come first and tables after them, as TOML requires; a part that is off
    (``None``) becomes a comment.
    """
    table = tomlkit.table()
    later = []
    for key, info in type(model).model_fields.items():
        sub = getattr(model, key)
        if sub is None:
            if Off in info.metadata:
                table.add(
                    tomlkit.comment(f"{key} = false  (off: give a [{key}] table to switch it on)")
                )
            else:
                table.add(tomlkit.comment(f"{key}: not set ({info.description or 'default'})"))
            continue
        if isinstance(sub, dict) and not sub:
            continue
        value = _toml_value(model, key)
        if isinstance(value, tomlkit.items.Table | tomlkit.items.AoT):
            later.append((key, value))
        else:
            table.add(key, value)
    for key, value in later:
        table.add(key, value)
    return table


def paper_file(seed: int = 0) -> str:
    """The paper scenario and its four controllers as a commented TOML scenario file.

    Written from the models' defaults (no hand-kept template): loading it gives exactly
    :func:`auvsmc.paper_scenario` and the registry's controllers, so ``auvsmc run`` on it
    reproduces the runs of ``auvsmc reproduce``.
    """
    doc = tomlkit.document()
    doc.add(
        tomlkit.comment(
            "auvsmc scenario file: the paper's scenario (SPEC §4) and its four "
            "controllers (SPEC §3)."
        )
    )
    doc.add(
        tomlkit.comment(
            "Every key is optional: a missing key takes the default written "
            "here. `false` switches an optional part off (noise = false)."
        )
    )
    doc.add(tomlkit.comment("Check a file with `auvsmc validate FILE`."))
    doc.add(tomlkit.nl())
    doc.add("seed", tomlkit.item(seed).comment("noise seed (same seed, same run)"))
    body = _table(paper_scenario())
    for key, value in body.value.body:
        if key is None:
            doc.add(value)
        else:
            doc.add(key.key, value)
    doc.add(tomlkit.nl())
    metrics = _table(MetricSettings())
    doc.add("metrics", metrics)
    controllers = tomlkit.table(is_super_table=True)
    for name in PAPER_CONTROLLERS:
        cls, defaults = CONTROLLERS[name]
        table = _table(cls(**defaults))
        if "label" in table:
            del table["label"]
        controllers.add(name, table)
    doc.add(tomlkit.nl())
    doc.add("controllers", controllers)
    return tomlkit.dumps(doc)
