"""Fuzz the command line with scenario documents, ``--set`` strings and ``[uncertainty]``.

Everything goes through the real entry point, :func:`auvsmc.cli.main` (the one that decides
exit codes), in this process, with click's output capture. The contract (issues 11 and 16):

- the exit code is 0, 2 (a clear one-line error), or 1 only for a run that ended
  ``singular``/``diverged`` and says so; never a traceback, never a Python exception;
- a **valid** document (short enough to run: T <= 0.5) is accepted and **runs**; every
  controller's run ends ``ok``, ``singular`` or ``diverged``, and an ``ok`` run has no NaN in
  its signals or in its metrics (the documents set metric windows inside [0, T]);
- a corrupted document is refused with exit 2, or is still valid and then obeys the above;
- a study (``sweep --set``, ``montecarlo`` with ``[uncertainty]``) exits 0 or 2, and every
  row it stores is ``ok``/``singular``/``diverged``, or ``invalid`` for a drawn value out of
  its field's range (never ``error``); ``ok`` rows are finite.

How many cases ran a simulation is counted and printed in the terminal summary (and checked:
the valid-document fuzz must simulate every case). ``make fuzz`` reruns all of this with the
``fuzz`` Hypothesis profile (500 examples per test). The defects of issue 11 that the fuzz
found (tiny ``ts``, huge ``duration`` or SNR, empty ``--set`` values, a uniform draw over the
float range, an empty controller list) are pinned by the cases at the end of this file.
"""

from __future__ import annotations

import math
import warnings
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import tomlkit
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import auvsmc
from auvsmc.files import scenario_file
from in_process import cli, workdir

COUNTS: Counter[str] = Counter()

# The ci profile's 100 examples per test would cost about a minute here (each case runs the
# CLI): 25 per test in CI, the profile's own number under ``make fuzz``.
_PROFILE_EXAMPLES = settings().max_examples
FUZZ = settings(max_examples=_PROFILE_EXAMPLES if _PROFILE_EXAMPLES > 100 else 25)

#: Metrics defined for every run whose windows lie inside [0, T] (NaN is a defect there).
DEFINED_METRICS = [f"{m}_{ch}" for m in ("iae", "ise", "itae", "rms") for ch in ("y", "psi")] + [
    f"{m}_{r}" for m in ("effort", "max_abs", "max_rate", "chattering") for r in ("s", "b")
]
STATUSES = {"ok", "singular", "diverged"}


# --- running the CLI ---------------------------------------------------------------------------


def assert_clean_exit(code: int, out: str, err: str, allow_failed_run: bool = True) -> None:
    assert "Traceback" not in out + err
    assert code in ((0, 1, 2) if allow_failed_run else (0, 2)), (code, out, err)
    if code == 2:
        assert "auvsmc: error: " in err, err
    if code == 1:  # only a run that stopped early, and it says why (messages go to stderr)
        assert "singular at t = " in err or "diverged at t = " in err, (out, err)


# --- valid documents -----------------------------------------------------------------------------

finite = st.floats(min_value=-2.0, max_value=2.0)


@st.composite
def valid_documents(draw: st.DrawFn) -> dict[str, Any]:
    """A valid scenario document of at most 0.5 time units, with metric windows inside it."""
    ts = draw(st.sampled_from([0.005, 0.01, 0.02, 0.05]))
    steps = draw(st.integers(1, round(0.5 / ts)))
    duration = round(steps * ts, 10)
    doc: dict[str, Any] = {"seed": draw(st.integers(0, 2**32 - 1)), "duration": duration, "ts": ts}
    optional = {
        "n_sub": st.integers(1, 3),
        "surge_speed": st.floats(0.5, 5.0),
        "coefficients": st.sampled_from(["printed", "table1"]),
        "singular_tol": st.floats(1e-4, 0.3),
        "divergence_bound": st.floats(10.0, 1e6),
        "initial_state": st.fixed_dictionaries(
            {},
            optional={
                "v": finite,
                "r": finite,
                "psi": st.floats(-1.4, 1.4),
                "x_n": finite,
                "y": finite,
            },
        ),
        "variation": st.one_of(
            st.just(False),
            st.fixed_dictionaries(
                {},
                optional={
                    "amplitude": st.floats(-0.9, 0.9),
                    "omega": st.floats(0.0, 5.0),
                    "phase": st.floats(-3.2, 3.2),
                    "offset": st.floats(-0.5, 0.5),
                },
            ),
        ),
        "disturbances": st.lists(_disturbances(duration), max_size=2),
        "rudders": st.fixed_dictionaries(
            {},
            optional={
                "max_angle": st.tuples(st.floats(0.05, 2.0), st.floats(0.05, 2.0)).map(list),
                "max_rate": st.tuples(st.floats(0.5, 50.0), st.floats(0.5, 50.0)).map(list),
            },
        ),
        "current": st.fixed_dictionaries(
            {"x": st.floats(-0.3, 0.3), "y": st.floats(-0.3, 0.3)},
            optional={"amplitude_y": st.floats(0, 0.2), "omega": st.floats(0, 2)},
        ),
    }
    for key, strategy in optional.items():
        if draw(st.booleans()):
            doc[key] = draw(strategy)
    if draw(st.booleans()):
        doc["noise"] = draw(_noise())
    if doc.get("variation") and doc.get("coefficients") == "table1":
        doc["variation"]["target"] = draw(st.sampled_from(["matrices", "table1"]))
    doc["metrics"] = {
        "steady_start": draw(st.floats(0.0, duration / 2)),
        "chattering_start": draw(st.floats(0.0, duration / 2)),
        "disturbance_onset": draw(st.floats(ts, duration)),
    }
    names = draw(st.lists(st.sampled_from(auvsmc.controller_names()), min_size=1, max_size=2))
    doc["controllers"] = {name: {} for name in names}
    if draw(st.booleans()):  # a labelled copy with a parameter changed
        doc["controllers"]["variant"] = {"law": "blc", "phi": draw(st.floats(0.01, 1.0))}
    return doc


def _disturbances(duration: float) -> st.SearchStrategy[dict[str, Any]]:
    start = st.floats(0.0, duration)
    entry = st.sampled_from(["acceleration", "rudder", "output"])
    return st.one_of(
        st.fixed_dictionaries(
            {"kind": st.just("step"), "amplitude": finite, "start": start, "entry": entry}
        ),
        st.fixed_dictionaries(
            {"kind": st.just("sine"), "amplitude": finite, "omega": st.floats(0, 10)}
        ),
        st.fixed_dictionaries(
            {
                "kind": st.just("random"),
                "std": st.floats(0, 1),
                "bandwidth": st.floats(0.1, 10),
                "components": st.integers(1, 64),
                "seed": st.integers(0, 1000),
            }
        ),
    )


def _noise() -> st.SearchStrategy[dict[str, Any]]:
    std = st.fixed_dictionaries({"std": st.floats(0.0, 0.05)})
    snr = st.fixed_dictionaries({"snr_db": st.floats(10.0, 80.0)})
    return st.fixed_dictionaries(
        {},
        optional={
            "y": st.one_of(std, snr, st.just(False)),
            "psi": st.one_of(std, snr, st.just(False)),
            "v": std,
            "r": std,
        },
    )


def _check_valid_run(file: Path, out_dir: Path, doc: dict[str, Any]) -> None:
    spec = scenario_file.load(file)  # a valid document loads
    for label in doc["controllers"]:
        out = out_dir / f"{label}.parquet"
        code, stdout, stderr = cli("run", str(file), "--controller", label, "--out", str(out))
        assert_clean_exit(code, stdout, stderr)
        assert code != 2, f"a valid document was refused: {stderr}"
        COUNTS["simulations"] += 1
        frame = pd.read_parquet(out)
        assert len(frame) >= 1
        with warnings.catch_warnings():  # the CLI printed them; here they are not errors
            warnings.simplefilter("ignore", auvsmc.SamplingWarning)
            result = auvsmc.simulate(spec.scenario, spec.controller(label), seed=spec.seed)
        assert result.status in STATUSES
        assert len(frame) == len(result)
        COUNTS[f"status {result.status}"] += 1
        if result.ok:
            assert code == 0 and f"reached t = {spec.scenario.duration:g}" in stderr
            assert np.isfinite(frame.to_numpy(dtype=float)).all()
            metrics = spec.metrics.summary(result)
            bad = [m for m in DEFINED_METRICS if not np.isfinite(metrics[m])]
            assert not bad, f"ok run with non-finite metrics {bad}"
        else:
            assert code == 1 and result.message.split(":")[1] in stderr


@FUZZ
@given(valid_documents())
def _valid_documents_run(doc: dict[str, Any]) -> None:
    COUNTS["valid documents"] += 1
    with workdir() as tmp:
        file = tmp / "doc.toml"
        file.write_text(tomlkit.dumps(doc))
        _check_valid_run(file, tmp, doc)


def test_valid_short_documents_run_and_report_a_status(record_property: Any) -> None:
    before = COUNTS.copy()
    _valid_documents_run()
    cases = COUNTS["valid documents"] - before["valid documents"]
    simulated = COUNTS["simulations"] - before["simulations"]
    assert cases >= 10 and simulated >= cases, "every valid case ran at least one simulation"
    record_property("fuzz counts", dict(COUNTS))


# --- corrupted documents -------------------------------------------------------------------------

HOSTILE = st.one_of(
    st.floats(-1.0, 1.0),  # plausible values, so that some corrupted documents stay valid
    st.integers(0, 3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e308, -1e308, 5e-324, 1e-300, 4000, "abc", "", True, [], {}]),
    st.integers(-(2**70), 2**70),
    st.text(max_size=5),
    st.lists(st.floats(-10, 10), max_size=3),
)
KEYS = [
    "duration", "ts", "n_sub", "surge_speed", "coefficients", "singular_tol", "divergence_bound",
    "initial_state.psi", "initial_state.y", "variation.amplitude", "variation.omega",
    "variation.target", "noise.y.snr_db", "noise.psi.std", "noise.v.snr_db", "rudders.max_angle",
    "metrics.steady_start", "metrics.tolerance", "controllers.blc.phi", "controllers.asmc.eps",
    "controllers.asmc.k_max", "controllers.blc.law", "reference.y", "current.omega",
    "disturbances", "seed", "typo", "noise.y.typo", "controllers.nonsense",
]  # fmt: skip


def _set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    *parents, last = path.split(".")
    node = doc
    for key in parents:
        child = node.get(key)
        if not isinstance(child, dict):
            child = node[key] = {}
        node = child
    node[last] = value


@FUZZ
@given(
    valid_documents(),
    st.lists(st.tuples(st.sampled_from(KEYS), HOSTILE), min_size=1, max_size=2),
    st.lists(
        st.tuples(st.integers(0, 10_000), st.text("=[]\"'#.,{}x01-e \n", max_size=3)),
        max_size=1,
    ),
)
def _corrupted_documents(doc: dict[str, Any], changes: list, edits: list) -> None:
    for path, value in changes:
        _set_path(doc, path, value)
    try:
        text = tomlkit.dumps(doc)
    except Exception:  # not representable as TOML: no user can write it
        assume(False)
    for position, insert in edits:  # textual damage: stray brackets, quotes, newlines
        i = position % (len(text) + 1)
        text = text[:i] + insert + text[i:]
    COUNTS["corrupted documents"] += 1
    with workdir() as tmp:
        file = tmp / "doc.toml"
        file.write_text(text)
        code, out, err = cli("validate", str(file))
        assert_clean_exit(code, out, err, allow_failed_run=False)
        if code == 2:
            COUNTS["corrupted: refused"] += 1
            return
        spec = scenario_file.load(file)
        COUNTS["corrupted: still valid"] += 1
        if spec.scenario.n_steps * spec.scenario.n_sub > 5000:
            return  # valid but too long to run here
        label = next(iter(spec.controllers))
        code, out, err = cli("run", str(file), "--controller", label, "--out", str(tmp / "o.csv"))
        assert_clean_exit(code, out, err)
        COUNTS["simulations"] += 1
        COUNTS["corrupted: ran"] += 1


def test_corrupted_documents_are_refused_clearly_or_run(record_property: Any) -> None:
    _corrupted_documents()
    record_property("fuzz counts", dict(COUNTS))


# --- --set strings and [uncertainty] ---------------------------------------------------------

BASE = {
    "seed": 1,
    "duration": 0.05,
    "ts": 0.01,
    "metrics": {"steady_start": 0.0, "chattering_start": 0.0, "disturbance_onset": 0.05},
    "controllers": {"blc": {}},
}
PATHS = [
    "noise.y.snr_db", "noise.psi.std", "initial_state.psi", "initial_state.y", "ts", "duration",
    "variation.amplitude", "controllers.blc.phi", "controllers.blc.k", "disturbances.0.amplitude",
    "surge_speed", "divergence_bound", "nope", "controllers.asmc.eps", "noise.v.snr_db", "",
]  # fmt: skip
NUMBERS = st.one_of(
    st.floats(-3, 3).map(lambda x: f"{x:g}"),
    st.sampled_from(["0", "-1", "1e308", "-1e308", "nan", "inf", "5e-324", "1e-3", "abc", ""]),
)


def _study_rows_are_statuses(out: Path, code: int) -> int:
    if code != 0 or not out.exists():
        return 0
    from auvsmc.studies.storage import read_results

    frame = read_results(out)
    # "invalid": a drawn value outside its field's range (README), a row that names it.
    assert set(frame["status"]) <= STATUSES | {"invalid"}, frame["status"].value_counts()
    invalid = frame[frame["status"] == "invalid"]
    assert all(m.startswith("invalid values: ") for m in invalid["message"]), invalid["message"]
    COUNTS["study rows invalid"] += len(invalid)
    ok = frame[frame["status"] == "ok"]
    for metric in ("iae_y", "rms_y", "iae_psi", "effort_s"):
        assert np.isfinite(ok[metric].to_numpy(dtype=float)).all(), metric
    return len(frame)


@FUZZ
@given(
    st.lists(
        st.tuples(
            st.lists(st.sampled_from(PATHS), min_size=1, max_size=2, unique=True),
            st.lists(NUMBERS, min_size=1, max_size=3),
        ),
        min_size=1,
        max_size=2,
    )
)
def _set_strings(axes: list[tuple[list[str], list[str]]]) -> None:
    sets = [",".join(paths) + "=" + ",".join(values) for paths, values in axes]
    COUNTS["--set cases"] += 1
    with workdir() as tmp:
        file = tmp / "base.toml"
        file.write_text(tomlkit.dumps(BASE))
        out = tmp / "study"
        args = ["sweep", str(file), "--out", str(out), "--workers", "1", "--runs", "1"]
        for s in sets:
            args += ["--set", s]
        code, stdout, stderr = cli(*args)
        assert_clean_exit(code, stdout, stderr, allow_failed_run=False)
        rows = _study_rows_are_statuses(out, code)
        COUNTS["simulations"] += rows
        COUNTS["--set: ran"] += rows > 0


def test_set_strings_give_a_study_or_a_clear_error(record_property: Any) -> None:
    _set_strings()
    record_property("fuzz counts", dict(COUNTS))


DISTRIBUTIONS = st.one_of(
    st.fixed_dictionaries({"dist": st.just("uniform"), "low": st.floats(), "high": st.floats()}),
    st.fixed_dictionaries({"dist": st.just("normal"), "mean": st.floats(), "std": st.floats()}),
    st.fixed_dictionaries(
        {
            "dist": st.just("truncnormal"),
            "mean": st.floats(-2, 2),
            "std": st.floats(-1, 2),
            "low": st.floats(-3, 1),
            "high": st.floats(-1, 3),
        }
    ),
    st.fixed_dictionaries(
        {"dist": st.just("choice"), "values": st.lists(st.floats(-3, 3), max_size=3)}
    ),
    st.fixed_dictionaries({"dist": st.sampled_from(["gauss", "", "uniform"])}),
    HOSTILE,
)


@FUZZ
@given(st.dictionaries(st.sampled_from(PATHS), DISTRIBUTIONS, min_size=1, max_size=3))
def _uncertainty_sections(section: dict[str, Any]) -> None:
    doc = {**BASE, "uncertainty": section}
    for path, entry in section.items():
        if isinstance(entry, dict) and entry.get("dist") == "uniform":  # issue 11 item 10
            span = entry.get("high", 0) - entry.get("low", 0)
            assume(math.isfinite(span) or math.isnan(span))
        if "snr_db" in path and isinstance(entry, dict):  # issue 11 item 7: |SNR| > 300 dB
            numbers = [v for v in entry.values() if isinstance(v, float)]
            numbers += [x for x in entry.get("values", []) if isinstance(x, float)]
            assume(all(abs(x) <= 100 for x in numbers))
    try:
        text = tomlkit.dumps(doc)
    except Exception:  # not representable as TOML
        assume(False)
    COUNTS["[uncertainty] cases"] += 1
    with workdir() as tmp:
        file = tmp / "mc.toml"
        file.write_text(text)
        out = tmp / "study"
        code, stdout, stderr = cli(
            "montecarlo", str(file), "--out", str(out), "--runs", "2", "--workers", "1"
        )
        assert_clean_exit(code, stdout, stderr, allow_failed_run=False)
        rows = _study_rows_are_statuses(out, code)
        COUNTS["simulations"] += rows
        COUNTS["[uncertainty]: ran"] += rows > 0


def test_uncertainty_sections_give_a_study_or_a_clear_error(record_property: Any) -> None:
    _uncertainty_sections()
    record_property("fuzz counts", dict(COUNTS))


# --- known defects of issue 11, pinned until fixed ------------------------------------------


def _doc_file(tmp_path: Path, **fields: Any) -> Path:
    doc = {**BASE, **fields}
    file = tmp_path / "doc.toml"
    file.write_text(tomlkit.dumps(doc))
    return file


def _exits_cleanly(*argv: str) -> tuple[int, str]:
    code, out, err = cli(*argv)
    assert_clean_exit(code, out, err, allow_failed_run=False)
    return code, err


# Defects of issue 11 that the fuzz found or that the issue lists, each pinned by a case: every
# one exits 2 with the field named (or ends the runs as rows with a status), never a traceback.
def test_known_tiny_ts_is_a_clear_error(tmp_path: Path) -> None:
    code, err = _exits_cleanly("validate", str(_doc_file(tmp_path, ts=5e-324)))
    assert code == 2 and "ts" in err


def test_known_huge_duration_in_set_is_a_clear_error(tmp_path: Path) -> None:
    # Found by the --set fuzz: duration / ts overflows to inf, as with a tiny ts.
    out = tmp_path / "study"
    code, err = _exits_cleanly(
        "sweep", str(_doc_file(tmp_path)), "--set", "duration=1e308", "--workers", "1",
        "--out", str(out),
    )  # fmt: skip
    assert code == 2 and "duration" in err


@pytest.mark.parametrize("snr", [4000.0, -4000.0, 1e308])
def test_known_huge_snr_is_a_clear_error(tmp_path: Path, snr: float) -> None:
    file = _doc_file(tmp_path, noise={"y": {"snr_db": snr}})
    code, err = _exits_cleanly("run", str(file), "--out", str(tmp_path / "o.csv"))
    assert code == 2 and "snr_db" in err


def test_known_empty_controller_list_in_compare(tmp_path: Path) -> None:
    out = tmp_path / "d"
    code, err = _exits_cleanly(
        "compare", str(_doc_file(tmp_path)), "--controllers", ",", "--out", str(out)
    )
    assert code == 2 and "--controllers" in err
    assert not out.exists()


def test_known_huge_drawn_snr_gives_error_rows(tmp_path: Path) -> None:
    file = _doc_file(
        tmp_path, uncertainty={"noise.y.snr_db": {"dist": "uniform", "low": 0.0, "high": 5133.0}}
    )
    out = tmp_path / "study"
    code, _ = _exits_cleanly(
        "montecarlo", str(file), "--runs", "4", "--workers", "1", "--out", str(out)
    )
    _study_rows_are_statuses(out, code)


def test_known_uniform_over_the_float_range(tmp_path: Path) -> None:
    file = _doc_file(
        tmp_path,
        uncertainty={"initial_state.y": {"dist": "uniform", "low": -1e308, "high": 1e308}},
    )
    out = tmp_path / "study"
    code, err = _exits_cleanly(
        "montecarlo", str(file), "--runs", "2", "--workers", "1", "--out", str(out)
    )
    assert code == 2 and "initial_state.y" in err
    assert not out.exists()


@pytest.mark.parametrize("axis", ["noise.y.snr_db=,,", "noise.y.snr_db=,"])
def test_known_empty_set_values(tmp_path: Path, axis: str) -> None:
    out = tmp_path / "study"
    code, err = _exits_cleanly(
        "sweep", str(_doc_file(tmp_path)), "--set", axis, "--workers", "1", "--out", str(out)
    )
    assert code == 2 and "--set" in err
