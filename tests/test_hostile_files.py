"""Hostile scenario, study and tune files (issue #22): every one is a clear error, never a
traceback, an unbounded read or a wrong number.

- strict numbers: ``true`` or ``"1"`` is refused for every numeric field, in a file (walked
  over the output of ``auvsmc init`` and the example files), in ``--set`` and in the models;
- a file that is not a regular file, or over 10 MB, is refused before it is read; TOML nested
  500 deep is one line naming the limit;
- ``name = 1`` in a controller section, a servo time constant of 5e-324, and ``run`` with the
  input as its output are refused naming the field or path.
"""

from __future__ import annotations

import copy
import os
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel, ValidationError

import auvsmc
from auvsmc.cli.app import main
from auvsmc.control.controllers import CONTROLLERS
from auvsmc.files import distributions, sections
from auvsmc.files.scenario_file import ConfigError, load, paper_file, validate
from auvsmc.model.bounds import StrictModel
from auvsmc.model.coefficients import HydrodynamicCoefficients, PlantCoefficients
from auvsmc.sim.metrics import MetricSettings
from auvsmc.tuning.settings import _Section, parse_tune

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: The documented limits of a file (auvsmc.files.reading): size and levels of nesting.
MAX_FILE_BYTES, MAX_DEPTH = 10 * 2**20, 32
SHORT = "duration = 0.5\n[metrics]\nsteady_start = 0.1\nchattering_start = 0.1\n"

# --- strict numbers in files ------------------------------------------------------------------

#: The documents walked: ``auvsmc init``'s output (every scenario, metric and controller field
#: of the paper) and the examples (the [study], [uncertainty], [sweep] and [tune] sections,
#: rudders, currents, references). paper.toml repeats init; the tune files but one repeat it.
DOCUMENTS = {"auvsmc init": tomllib.loads(paper_file())} | {
    path.name: tomllib.loads(path.read_text())
    for path in sorted(EXAMPLES.glob("*.toml"))
    if path.name != "paper.toml" and not (path.name.startswith("tune_") and "blc" not in path.name)
}


def _numeric_leaves(node: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numeric_leaves(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _numeric_leaves(value, (*path, i))
    elif isinstance(node, int | float) and not isinstance(node, bool):
        yield path


def _replaced(doc: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    node: Any = out
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    return out


def _errors(doc: dict[str, Any]) -> list[str]:
    """Every error of a document: the file's, then its [tune] section's."""
    try:
        spec = validate(doc)
    except ConfigError as exc:
        return exc.errors
    return parse_tune(doc["tune"], spec)[1] if "tune" in doc else []


LEAVES = [(name, path) for name, doc in DOCUMENTS.items() for path in _numeric_leaves(doc)]


def test_the_walk_covers_every_section() -> None:
    heads = {path[0] for _, path in LEAVES}
    assert {"duration", "ts", "rudders", "controllers", "metrics", "seed"} <= heads
    assert {"study", "uncertainty", "sweep", "tune", "current", "disturbances"} <= heads
    assert len(LEAVES) > 200


@pytest.mark.parametrize(
    ("name", "path"), LEAVES, ids=[f"{n}:{'.'.join(map(str, p))}" for n, p in LEAVES]
)
def test_a_bool_or_a_string_is_not_a_number_in_a_file(name: str, path: tuple[Any, ...]) -> None:
    doc = DOCUMENTS[name]
    assert not _errors(doc)
    # A sweep value's error names its axis; any other error names the field's path.
    dotted = ".".join(map(str, path))
    where = f"sweep.{'.'.join(map(str, path[1:-1]))} = " if path[0] == "sweep" else f"{dotted}:"
    for bad in (True, "1"):
        errors = _errors(_replaced(doc, path, bad))
        assert any(where in e for e in errors), (bad, errors)


def test_an_int_is_still_a_float_in_a_file() -> None:
    doc = DOCUMENTS["auvsmc init"]
    whole = [p for p in _numeric_leaves(doc) if float(_value(doc, p)).is_integer()]
    ints = doc
    for path in whole:
        ints = _replaced(ints, path, int(_value(doc, path)))
    assert validate(ints) == validate(doc)
    assert validate({"duration": 1, "ts": 1}).scenario.duration == 1.0


def _value(doc: dict[str, Any], path: tuple[Any, ...]) -> Any:
    node: Any = doc
    for part in path:
        node = node[part]
    return node


# --- strict numbers in the models -------------------------------------------------------------


def _subclasses(cls: type) -> list[type]:
    return [cls, *(s for sub in cls.__subclasses__() for s in _subclasses(sub))]


#: Every model a file is validated with (the scenario's parts, the plant coefficients, the
#: registry's controllers, the metrics, the distributions, the [study] and [tune] sections).
MODELS = sorted(
    {
        *(c for c in _subclasses(StrictModel) if not c.__name__.startswith("_")),
        PlantCoefficients,
        HydrodynamicCoefficients,
        *(cls for cls, _ in CONTROLLERS.values()),
        MetricSettings,
        distributions.Uniform,
        distributions.Normal,
        distributions.TruncatedNormal,
        distributions.Choice,
        sections.StudySettings,
        _Section,
    },
    key=lambda c: c.__name__,
)


def _probe(node: dict[str, Any], defs: dict[str, Any]) -> Any:
    """A value shaped as the field (a scalar, a pair, a matrix) with ``True`` for each number;
    ``None`` for a field that holds no number."""
    if "$ref" in node:
        return None  # a nested model: walked on its own
    for branch in node.get("anyOf", [node]):
        kind = branch.get("type")
        if kind in ("number", "integer"):
            return True
        if kind == "array":
            items = branch.get("prefixItems") or [branch.get("items", {})]
            probes = [_probe(item, defs) for item in items]
            if probes and all(p is not None for p in probes):
                return probes
    return None


def _as_strings(value: Any) -> Any:
    return [_as_strings(v) for v in value] if isinstance(value, list) else "1"


def _first_number_loc(value: Any, name: str) -> tuple[Any, ...]:
    loc: tuple[Any, ...] = (name,)
    while isinstance(value, list):
        loc, value = (*loc, 0), value[0]
    return loc


NUMERIC_FIELDS = [
    (model, name, probe)
    for model in MODELS
    for name, node in model.model_json_schema()["properties"].items()
    if (probe := _probe(node, {})) is not None
]


def test_the_model_walk_finds_the_numbers() -> None:
    names = {(m.__name__, n) for m, n, _ in NUMERIC_FIELDS}
    assert {("Scenario", "duration"), ("Scenario", "ts"), ("BoundaryLayerSMC", "phi")} <= names
    assert {("RudderLimits", "time_constant"), ("PlantCoefficients", "A")} <= names
    assert {("_Section", "trials"), ("Choice", "values"), ("StudySettings", "runs")} <= names
    assert len(NUMERIC_FIELDS) > 100


@pytest.mark.parametrize(
    ("model", "name", "probe"),
    NUMERIC_FIELDS,
    ids=[f"{m.__name__}.{n}" for m, n, _ in NUMERIC_FIELDS],
)
def test_every_numeric_field_refuses_a_bool_and_a_string(
    model: type[BaseModel], name: str, probe: Any
) -> None:
    for bad in (probe, _as_strings(probe)):
        with pytest.raises(ValidationError) as info:
            model.model_validate({name: bad})
        # A type error at the first number: pydantic did not read True as 1 or "1" as 1.0.
        loc = _first_number_loc(probe, name)
        types = [e["type"] for e in info.value.errors() if _without_branches(e["loc"]) == loc]
        assert types and all(t in ("float_type", "int_type") for t in types), (
            bad,
            info.value.errors(),
        )


def _without_branches(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    # pydantic names the union branch it tried (a field of ``float | None``): "float".
    return tuple(p for p in loc if p not in ("float", "int", "function-after[_not_nan(), float]"))


def test_set_values_are_toml_literals_and_strict(tmp_path: Path) -> None:
    spec = load(_write(tmp_path / "s.toml", SHORT + "[controllers.blc]\n"))
    doc = spec.document()
    axis = sections.parse_set("n_sub=2", doc, spec.controllers)
    assert axis.values == (2.0,)
    assert sections.parse_set("controllers.blc.phi=0.2,1", doc, spec.controllers).values == (
        0.2,
        1.0,
    )
    for text, path in [
        ("duration=true", "duration"),
        ("ts=true", "ts"),
        ("controllers.blc.phi=true", "controllers.blc.phi"),
        ('controllers.blc.phi="0.2"', "controllers.blc.phi"),
        ("controllers.blc.k.0=false", "controllers.blc.k.0"),
    ]:
        with pytest.raises(ValueError, match=rf"{path}: Input should be a valid number"):
            sections.parse_set(text, doc, spec.controllers)


def test_set_true_on_the_command_line_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _write(tmp_path / "s.toml", SHORT + "[controllers.blc]\n")
    out = tmp_path / "sweep"
    assert main(["sweep", str(file), "--set", "duration=true", "--out", str(out)]) == 2
    assert "duration: Input should be a valid number (got True)" in capsys.readouterr().err
    assert not out.exists()


def test_tune_counts_are_strict(tmp_path: Path) -> None:
    doc = DOCUMENTS["tune_blc.toml"]
    spec = validate(doc)
    for key in ("trials", "samples", "holdout", "population", "seed"):
        for bad in ("2", True, 2.0):
            errors = parse_tune({**doc["tune"], key: bad}, spec)[1]
            assert any(e.startswith(f"tune.{key}: Input should be a valid integer") for e in errors)
    errors = parse_tune({**doc["tune"], "max_failure_rate": "0.1"}, spec)[1]
    assert errors == ["tune.max_failure_rate: Input should be a valid number (got '0.1')"]


# --- files that are not read ---------------------------------------------------------------


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


COMMANDS = [
    ["validate"],
    ["run", "--out", "{tmp}/r.csv"],
    ["compare", "--out", "{tmp}/cmp"],
    ["montecarlo", "--runs", "1", "--out", "{tmp}/mc"],
    ["sweep", "--set", "noise.y.snr_db=40", "--out", "{tmp}/sw"],
    ["tune", "--out", "{tmp}/tune"],
]


def _command(command: list[str], file: Path, tmp: Path) -> list[str]:
    return [command[0], str(file), *(a.format(tmp=tmp) for a in command[1:])]


@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_device_is_refused_before_it_is_read(
    command: list[str], device: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if command[0] == "tune":
        pytest.importorskip("optuna")
    assert main(_command(command, Path(device), tmp_path)) == 2
    err = capsys.readouterr().err
    assert err == f"auvsmc: error: {device}: 1 error:\n" + (
        "  cannot read the file: not a regular file (a character device)\n"
    )
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_named_pipe_is_refused_without_waiting_for_a_writer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    assert main(["validate", str(fifo)]) == 2  # open() would block here
    assert "not a regular file (a named pipe)" in capsys.readouterr().err


@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_a_file_over_10_mb_is_refused(
    command: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if command[0] == "tune":
        pytest.importorskip("optuna")
    big = tmp_path / "big.toml"
    with big.open("wb") as stream:  # sparse: no 10 MB written
        stream.truncate(MAX_FILE_BYTES + 1)
    assert main(_command(command, big, tmp_path)) == 2
    assert "cannot read the file: larger than 10 MB" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["big.toml"]


DEEP = "a = " + "{b = " * 500 + "1" + "}" * 500 + "\n"


@pytest.mark.parametrize(
    "text",
    [
        DEEP,
        "a = " + "[" * 500 + "1" + "]" * 500 + "\n",
        "[" + ".".join(["a"] * (MAX_DEPTH + 1)) + "]\nb = 1\n",  # parses, then too deep
    ],
    ids=["inline tables", "arrays", "table headers"],
)
@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_deep_nesting_is_one_line_naming_the_limit(
    command: list[str], text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if command[0] == "tune":
        pytest.importorskip("optuna")
    file = _write(tmp_path / "deep.toml", text)
    assert main(_command(command, file, tmp_path)) == 2
    err = capsys.readouterr().err
    assert (
        err
        == f"auvsmc: error: {file}: 1 error:\n  nested deeper than 32 levels (tables or arrays)\n"
    )
    assert [p.name for p in tmp_path.iterdir()] == ["deep.toml"]


def test_nesting_up_to_the_limit_is_read_and_validated(tmp_path: Path) -> None:
    file = _write(tmp_path / "d.toml", "[" + ".".join(["a"] * (MAX_DEPTH - 1)) + "]\nb = 1\n")
    with pytest.raises(ConfigError, match=r"a: unknown key"):
        load(file)


# --- fields named ---------------------------------------------------------------------------


def test_a_controller_name_key_is_an_unknown_parameter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _write(tmp_path / "n.toml", SHORT + "[controllers.blc]\nname = 1\n")
    assert main(["validate", str(file)]) == 2
    err = capsys.readouterr().err
    assert "controllers.blc.name: unknown key (allowed here: lam, label, k, phi)" in err
    with pytest.raises(ValidationError, match="name"):
        auvsmc.controller("blc", name="x")


TINY = "[rudders]\ntime_constant = [5e-324, 0.0]\n[controllers.blc]\n"


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_tiny_servo_time_constant_is_refused_naming_the_range(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = _write(tmp_path / "t.toml", SHORT + TINY)
    out = tmp_path / "r.csv"
    assert main([command, str(file), *(["--out", str(out)] if command == "run" else [])]) == 2
    err = capsys.readouterr().err
    assert (
        "rudders.time_constant.0: must be 0 (an ideal servo) or at least 1e-06 = h / 1000 "
        "(h = ts / n_sub, the RK4 step), got 4.94066e-324" in err
    )
    assert not out.exists()


def test_a_tiny_servo_time_constant_is_refused_by_the_api() -> None:
    rudders = auvsmc.RudderLimits(time_constant=(0.0, 1e-310))
    with pytest.raises(ValidationError, match=r"rudders\.time_constant\.1: must be 0"):
        auvsmc.paper_scenario(duration=0.5, rudders=rudders)
    # The floor is relative to the RK4 step: a finer step takes a shorter servo.
    fine = auvsmc.RudderLimits(time_constant=(5e-7, 0.0))
    with pytest.raises(ValidationError, match="at least 1e-06"):
        auvsmc.paper_scenario(duration=0.5, rudders=fine)
    sc = auvsmc.paper_scenario(duration=0.5, n_sub=2, rudders=fine)
    assert sc.rudders.time_constant == (5e-7, 0.0)


@pytest.mark.parametrize("how", ["same path", "symlink", "hard link"])
def test_run_refuses_to_write_over_its_input(
    how: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = _write(tmp_path / "s.parquet", SHORT + "[controllers.blc]\n")  # TOML, named .parquet
    out = tmp_path / "s.parquet"
    if how == "symlink":
        out = tmp_path / "link.parquet"
        out.symlink_to(source)
    elif how == "hard link":
        out = tmp_path / "hard.parquet"
        os.link(source, out)
    before = source.read_bytes()
    assert main(["run", str(source), "--out", str(out), "--force"]) == 2
    assert "is the scenario file itself" in capsys.readouterr().err
    assert source.read_bytes() == before


def test_the_python_tune_reads_its_file_within_the_same_bounds(tmp_path: Path) -> None:
    # auvsmc.tune(path) reads the file itself (not through the CLI's check): /dev/zero would
    # be read until memory runs out, and a deep document would raise RecursionError.
    pytest.importorskip("optuna")
    from auvsmc.files.scenario_file import ConfigError
    from auvsmc.tuning.api import load_settings

    with pytest.raises(ConfigError, match=r"not a regular file \(a character device\)"):
        load_settings("/dev/zero")
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "{b = " * 500 + "1" + "}" * 500 + "\n")
    with pytest.raises(ConfigError, match="nested deeper than 32 levels"):
        load_settings(deep)
