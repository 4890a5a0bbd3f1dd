"""Fuzz the command line in process: ``auvsmc init``'s own file, one field changed, and
generated option lists for ``validate``, ``run``, ``simulate`` and ``init``.

Everything goes through the real entry point, :func:`auvsmc.cli.main`, with click's output
capture (issue 22, "Also"). The file is the one ``auvsmc init`` writes, so every field it
documents is a target; its duration is cut to 0.5 (and its metric windows moved inside it) so
that a run takes milliseconds. Each case changes one or two fields, elements of a pair or
whole tables, to generated values: numbers (NaN, inf, huge, tiny, negative, integers beyond 64
bits), bools, strings, lists, tables, or removes it; then runs one command with generated
options. The property, whatever the input:

- no exception escapes :func:`main` (it would be a traceback for the user);
- the exit code is 0 or 2, where 2 is a clear error: a line ``auvsmc: error: ...`` on stderr,
  and the output file that did not exist is still absent (nothing written). The one other code
  is the documented exit 1 of a ``run``/``simulate`` whose run stopped early, which says so
  (``singular at t = ...`` or ``diverged at t = ...``) and still writes its samples.

A changed file that validates is run only when it is small (at most ``MAX_STEPS`` RK4 steps): a
valid 1e6-step document is not an error, only slow. The CI profile runs ``EXAMPLES`` cases per
test; ``make fuzz`` (profile ``fuzz``) runs the profile's own number.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import math
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import tomlkit
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import auvsmc
from auvsmc.files import scenario_file
from in_process import cli, workdir

COUNTS: Counter[str] = Counter()

_PROFILE_EXAMPLES = settings().max_examples
#: Cases per test under the CI profile (about 40 s in all on a laptop); ``fuzz``: its own number.
EXAMPLES = _PROFILE_EXAMPLES if _PROFILE_EXAMPLES > 100 else 50
FUZZ = settings(max_examples=EXAMPLES)

#: A valid changed file is run only up to this many RK4 steps (duration / ts * n_sub).
MAX_STEPS = 50_000

#: The duration of the base file, and where its metric windows start (inside it).
DURATION = 0.5


# --- running the CLI ---------------------------------------------------------------------------


def assert_clean_exit(argv: list[str], code: int, out: str, err: str, fresh: list[Path]) -> None:
    """The property: exit 0, a clear exit 2 that wrote nothing, or a run that stopped early
    and says so. ``fresh``: outputs that did not exist before the command."""
    where = f"auvsmc {' '.join(argv)}\nexit {code}\nstdout: {out[-2000:]}\nstderr: {err[-2000:]}"
    assert "Traceback" not in out + err, where
    assert code in (0, 1, 2), where
    if code == 2:
        errors = [line for line in err.splitlines() if line.startswith("auvsmc: error: ")]
        assert len(errors) == 1, where
        written = [str(p) for p in fresh if p.exists()]
        assert not written, f"an error wrote {written}\n{where}"
    if code == 1:  # only a run that stopped early, and it says why
        assert argv[0] in ("run", "simulate"), where
        assert "singular at t = " in err or "diverged at t = " in err, where
    COUNTS[f"{argv[0]}: exit {code}"] += 1


# --- the base file: `auvsmc init`'s output, made short ---------------------------------------


@functools.cache
def init_document() -> dict[str, Any]:
    """``auvsmc init``'s file as plain data, with T = 0.5 and the metric windows inside it."""
    with workdir("auvsmc-fuzz-cli-") as tmp:
        file = tmp / "init.toml"
        code, _, err = cli("init", str(file))
        assert code == 0, err
        doc: dict[str, Any] = tomlkit.parse(file.read_text()).unwrap()
    doc["duration"] = DURATION
    doc["metrics"]["steady_start"] = DURATION / 2
    doc["metrics"]["chattering_start"] = DURATION / 2
    return doc


def field_paths(node: Any, prefix: tuple[str | int, ...] = ()) -> list[tuple[str | int, ...]]:
    """Every table, field and list element of ``node``, as key paths."""
    paths: list[tuple[str | int, ...]] = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            paths += field_paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            paths += field_paths(value, (*prefix, i))
    return paths


#: Every path of the base file, plus keys it does not have (an unknown key, a new table entry).
PATHS = [
    *field_paths(init_document()),
    ("typo",),
    ("noise", "v"),
    ("current",),
    ("controllers", "mine"),
    ("controllers", "blc", "law"),
    ("controllers", "blc", "name"),
    ("metrics", "disturbance_onset"),
    ("variation", "coefficients"),
]
MISSING = object()  # a generated "value": remove the field

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2.0, 2.0),  # plausible: some changed files stay valid and run
    st.sampled_from([0.0, -0.0, -1.0, 1e308, -1e308, 5e-324, 1e-310, 1e-300, 1e9, 4000.0]),
    st.integers(-5, 20),
    st.integers(-(2**70), 2**70),
)
VALUES = st.one_of(
    NUMBERS,
    st.booleans(),
    st.text(max_size=6),
    st.sampled_from(["", "nan", "0.2", "printed", "table1", "blc", "euclidean", "step", "x:y"]),
    st.lists(NUMBERS, max_size=3),
    st.lists(st.one_of(st.booleans(), st.text(max_size=3)), min_size=1, max_size=2),
    st.dictionaries(st.sampled_from(["std", "snr_db", "kind", "x", "law"]), NUMBERS, max_size=2),
    st.just(MISSING),
)


def changed(doc: dict[str, Any], path: tuple[str | int, ...], value: Any) -> dict[str, Any]:
    """A copy of ``doc`` with the field at ``path`` set to ``value`` (or removed); ``doc``
    itself if an earlier change made the path impossible (a table that is now a list)."""
    original, doc = doc, copy.deepcopy(doc)
    node: Any = doc
    *parents, last = path
    for key in parents:
        if not _fits(node, key):
            return original
        child = node[key] if _has(node, key) else None
        if not isinstance(child, dict | list):
            child = {}
            if isinstance(node, list) and not _has(node, key):
                node.append(child)
            else:
                node[key] = child
        node = child
    if not _fits(node, last):
        return original
    if value is MISSING:
        if _has(node, last):
            del node[last]
    elif isinstance(node, list) and not _has(node, last):
        node.append(value)
    else:
        node[last] = value
    return doc


def _fits(node: dict[str, Any] | list[Any], key: str | int) -> bool:
    # A table takes any key, a list only an index.
    return isinstance(node, dict) or isinstance(key, int)


def _has(node: Any, key: str | int) -> bool:
    if isinstance(node, dict):
        return key in node
    return isinstance(node, list) and isinstance(key, int) and key < len(node)


def write_document(doc: dict[str, Any], file: Path) -> None:
    try:
        text = tomlkit.dumps(doc)
    except Exception:  # not representable as TOML (e.g. a list mixing tables): no user writes it
        assume(False)
    file.write_text(text)


def small_enough_to_run(file: Path) -> bool:
    spec = scenario_file.load(file)  # `validate` accepted it: it loads
    return spec.scenario.n_steps * spec.scenario.n_sub <= MAX_STEPS


# --- generated options -------------------------------------------------------------------------


def rarely(draw: st.DrawFn, one_in: int) -> bool:
    """True about once in ``one_in`` draws (Hypothesis favours 0: it is the common case)."""
    return draw(st.integers(0, one_in - 1)) == one_in - 1


def mostly(valid: st.SearchStrategy[Any], hostile: st.SearchStrategy[Any]) -> Any:
    """``valid`` about three times in four, else ``hostile``: a command line with several
    options should often be valid as a whole, so that some cases run."""
    return st.integers(0, 3).flatmap(lambda i: hostile if i == 3 else valid)


OUT_NAMES = mostly(
    st.sampled_from(["o.csv", "o.parquet"]),
    st.sampled_from(["o.CSV", "o.txt", "o", "sub/o.csv", ".csv", "", "o.csv/"]),
)
CONTROLLERS = mostly(
    st.sampled_from(auvsmc.controller_names()),
    st.one_of(st.sampled_from(["mine", "nope", "", " blc", "BLC"]), st.text(max_size=4)),
)
HOSTILE_NUMBERS = ["0", "-0.001", "nan", "inf", "-inf", "1e9", "1e308", "5e-324", "1e-9", "abc"]
HOSTILE_NUMBERS += ["", "1_0", "0x10", " 0.1", "1e-320", "-0"]
DURATIONS = mostly(
    st.sampled_from(["0.05", "0.1", "0.25", "0.5"]),
    st.one_of(st.sampled_from(HOSTILE_NUMBERS), st.floats(1e-3, 0.5).map(repr)),
)
SAMPLE_TIMES = mostly(
    st.sampled_from(["0.001", "0.005", "0.01", "0.05"]),
    st.one_of(st.sampled_from(HOSTILE_NUMBERS), st.floats(1e-3, 0.5).map(repr)),
)


@st.composite
def run_options(draw: st.DrawFn, names: list[str]) -> list[str]:
    """Options of ``auvsmc run``: --out (or none), --controller, --force, --allow-import..."""
    options: list[str] = []
    if not rarely(draw, 10):  # without it the command is a usage error
        options += ["--out", "{tmp}/" + draw(OUT_NAMES)]
    if draw(st.booleans()):
        options += ["--controller", draw(st.one_of(st.sampled_from(names or ["blc"]), CONTROLLERS))]
    for flag in ("--force", "--no-force", "--allow-import", "--bogus", "--help"):
        if rarely(draw, 8):
            options.append(flag)
    return options


@st.composite
def simulate_options(draw: st.DrawFn) -> list[str]:
    """Options of ``auvsmc simulate``, with durations short enough to run."""
    options = ["--out", "{tmp}/" + draw(OUT_NAMES)]
    if not rarely(draw, 10):
        options += ["--controller", draw(CONTROLLERS)]
    options += ["--duration", draw(DURATIONS), "--dt", draw(SAMPLE_TIMES)]
    if draw(st.booleans()):
        seed = draw(mostly(st.integers(0, 2**32), st.sampled_from([-1, 2**64, 2**70, "x", 1.5])))
        options += ["--seed", str(seed)]
    for flag in ("--no-noise", "--no-disturbance", "--no-variation", "--noise", "--force"):
        if draw(st.booleans()):
            options.append(flag)
    if rarely(draw, 10):
        options.append(draw(st.sampled_from(["--bogus", "extra", "--dt", "--help"])))
    if draw(st.booleans()):
        options += ["--coefficients", draw(mostly(st.just("table1"), st.sampled_from(["x", ""])))]
    return options


def _expand(options: list[str], tmp: Path) -> tuple[list[str], list[Path]]:
    """The options with ``{tmp}`` filled in, and the output paths they name (fresh ones)."""
    argv = [o.replace("{tmp}", str(tmp)) for o in options]
    outs = [Path(argv[i + 1]) for i, o in enumerate(argv[:-1]) if o == "--out"]
    return argv, [p for p in outs if not p.exists()]


def _simulated_steps(argv: list[str]) -> float:
    # The samples a `simulate` command would run (inf when its numbers do not parse).
    try:
        duration = float(argv[argv.index("--duration") + 1])
        dt = float(argv[argv.index("--dt") + 1])
        return duration / dt
    except (ValueError, ZeroDivisionError):
        return math.inf


# --- the fuzz tests ----------------------------------------------------------------------------


@FUZZ
@given(
    changes=st.lists(st.tuples(st.sampled_from(PATHS), VALUES), min_size=1, max_size=2),
    data=st.data(),
)
def _changed_init_files(changes: list[tuple[tuple[str | int, ...], Any]], data: Any) -> None:
    doc = init_document()
    for path, value in changes:
        doc = changed(doc, path, value)
    names = list(doc.get("controllers", {})) if isinstance(doc.get("controllers"), dict) else []
    command = data.draw(st.sampled_from(["validate", "run"]), label="command")
    COUNTS["changed files"] += 1
    with workdir("auvsmc-fuzz-cli-") as tmp:
        file = tmp / "s.toml"
        write_document(doc, file)
        flags = data.draw(st.lists(st.sampled_from(["--allow-import", "--bogus"]), max_size=1))
        argv = ["validate", str(file), *flags]
        code, out, err = cli(*argv)
        assert_clean_exit(argv, code, out, err, [])
        if command == "validate" or (code == 0 and not small_enough_to_run(file)):
            return
        options, fresh = _expand(data.draw(run_options(names), label="run options"), tmp)
        argv = ["run", str(file), *options]
        code, out, err = cli(*argv)
        assert_clean_exit(argv, code, out, err, fresh)
        COUNTS["changed files: run"] += 1


def test_changed_init_files_are_refused_clearly_or_run(record_property: Any) -> None:
    _changed_init_files()
    record_property("fuzz counts", dict(COUNTS))


@FUZZ
@given(simulate_options(), st.booleans())
def _simulate_options(options: list[str], existing: bool) -> None:
    COUNTS["simulate cases"] += 1
    with workdir("auvsmc-fuzz-cli-") as tmp:
        argv, fresh = _expand(options, tmp)
        # Only valid but slow runs are left out (more than MAX_STEPS steps, fewer than the
        # 1e6 that the CLI refuses up front): larger and unparsable values are kept.
        assume(not MAX_STEPS < _simulated_steps(argv) <= 1e6)
        if existing:  # an output that exists: refused without --force, replaced with it
            for path in fresh:
                with contextlib.suppress(OSError):
                    path.write_bytes(b"user data")
            fresh = [p for p in fresh if not p.exists()]
        argv = ["simulate", *argv]
        code, out, err = cli(*argv)
        assert_clean_exit(argv, code, out, err, fresh)


def test_simulate_options_are_refused_clearly_or_run(record_property: Any) -> None:
    _simulate_options()
    record_property("fuzz counts", dict(COUNTS))


@FUZZ
@given(
    st.sampled_from(["new.toml", "existing.toml", "sub/new.toml", "dir", "", "x.json"]),
    st.lists(st.sampled_from(["--force", "--no-force", "--bogus", "extra"]), max_size=2),
)
def _init_options(name: str, flags: list[str]) -> None:
    with workdir("auvsmc-fuzz-cli-") as tmp:
        (tmp / "existing.toml").write_text("user = 1\n")
        (tmp / "dir").mkdir()
        target = tmp / name if name else tmp
        fresh = [] if target.exists() else [target]
        argv = ["init", str(target) if name else "", *flags]
        code, out, err = cli(*argv)
        assert_clean_exit(argv, code, out, err, fresh)
        if code == 0:  # what init wrote validates
            code, out, err = cli("validate", str(target))
            assert code == 0, err
        elif name == "existing.toml":
            assert (tmp / "existing.toml").read_text() == "user = 1\n"


def test_init_options_are_refused_clearly_or_write_a_valid_file(record_property: Any) -> None:
    _init_options()
    record_property("fuzz counts", dict(COUNTS))


@pytest.mark.parametrize("path", field_paths(init_document()))
def test_each_field_of_init_removed_is_accepted_or_refused_clearly(path: tuple) -> None:
    # The deterministic edge of the fuzz: each field of `auvsmc init` removed in turn (every
    # key is optional, the file says so; a pair with one entry left is not).
    with workdir("auvsmc-fuzz-cli-") as tmp:
        file = tmp / "s.toml"
        write_document(changed(init_document(), path, MISSING), file)
        argv = ["validate", str(file)]
        code, out, err = cli(*argv)
        assert_clean_exit(argv, code, out, err, [])
