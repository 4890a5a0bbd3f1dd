"""Scenario files: the paper file, broken files, the CLI commands and every shipped example."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tomlkit
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import auvsmc
from auvsmc.cli.app import main
from auvsmc.files import scenario_file as config

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("*.toml"))


def test_paper_file_is_the_paper_scenario() -> None:
    spec = config.loads(config.paper_file(seed=3))
    assert spec.scenario == auvsmc.paper_scenario()
    assert spec.seed == 3
    assert list(spec.controllers) == ["asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"]
    for name, ctrl in spec.controllers.items():
        assert ctrl == auvsmc.controller(name)
        assert ctrl.display_name == name


def test_run_of_the_init_file_equals_the_reproduction_run(tmp_path: Path) -> None:
    file = tmp_path / "paper.toml"
    assert main(["init", str(file)]) == 0
    out = tmp_path / "b2.parquet"
    assert main(["run", str(file), "--controller", "bartoszewicz-2", "--out", str(out)]) == 0
    got = pd.read_parquet(out)
    # What `auvsmc reproduce` runs for case 2 (seed 0, the paper scenario):
    ref = auvsmc.simulate(auvsmc.paper_scenario(), auvsmc.controller("bartoszewicz-2"), seed=0)
    pd.testing.assert_frame_equal(got, ref.to_dataframe(), check_exact=True)


BROKEN = [
    ('[noise.y]\nsnr_db = "abc"\n', "noise.y.snr_db: Input should be a valid number"),
    ("[noise.y]\nsnr = 40\n", "noise.y.snr: unknown key; did you mean 'snr_db'?"),
    ("durration = 10\n", "durration: unknown key; did you mean 'duration'?"),
    ("ts = -1\n", "ts: Input should be greater than 0 (got -1)"),
    ("ts = nan\n", "ts: Input should be a finite number"),
    ("ts = 0.3\nduration = 1.0\n", "duration: must be an integer multiple of ts"),
    ("[controllers.blk]\n", "controllers.blk: unknown controller 'blk'; did you mean 'blc'?"),
    ("[controllers.blc]\nphi = -1\n", "controllers.blc.phi: Input should be greater than 0"),
    ('[controllers.fast]\nlaw = "asmcc"\n', "controllers.fast.law: unknown controller 'asmcc'"),
    (
        '[[disturbances]]\nkind = "step"\nentry = "rudders"\n',
        "disturbances.0.entry: Input should be 'acceleration', 'rudder' or 'output'",
    ),
    (
        '[[disturbances]]\nkind = "step"\namplitud = 1\n',
        "disturbances.0.amplitud: unknown key; did you mean 'amplitude'?",
    ),
    ('[variation]\ntarget = "table1"\n', "variation.target: 'table1' varies the Table-1"),
    ('[variation]\ncoefficients = ["a13"]\n', "variation.coefficients: unknown coefficient 'a13'"),
    ("[noise.v]\nsnr_db = 30\n", "noise.v.snr_db: an SNR needs a reference signal"),
    ("seed = -4\n", "seed: must be a non-negative integer"),
    ("ts = = 1\n", "not valid TOML"),
    ("coefficients = { A = [[1, 2]], B = [[1, 0], [0, 1]] }\n", "coefficients.A.1: required"),
    ('[[reference.y]]\nkind = "sine"\n', "reference.y.0: Input tag 'sine'"),
    # Found by the property test below: an SNR on a reference that is 0 defines no noise.
    (
        '[[reference.y]]\nkind = "constant"\nvalue = 0.0\n',
        "noise.y.snr_db: the reference y_d is 0 over the run",
    ),
]


@pytest.mark.parametrize(("text", "expected"), BROKEN)
def test_broken_files_say_what_and_where(text: str, expected: str) -> None:
    with pytest.raises(config.ConfigError) as info:
        config.loads(text, "broken.toml")
    assert any(expected in line for line in info.value.errors), info.value.errors
    assert str(info.value).startswith("broken.toml: ")


def test_every_error_is_reported_at_once() -> None:
    text = "[initial_state]\npsy = 0\n[noise.y]\nstd = -1\n[controllers.blc]\nphi = 0\n"
    with pytest.raises(config.ConfigError) as info:
        config.loads(text)
    assert len(info.value.errors) == 3
    assert "did you mean 'psi'" in info.value.errors[0]


def test_false_switches_parts_off() -> None:
    spec = config.loads("noise = false\nvariation = false\ndisturbances = []\n")
    assert spec.scenario == auvsmc.paper_scenario(noise=False, variation=False, disturbance=False)


def test_validate_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.toml"
    good.write_text("seed = 2\nts = 0.02\n[controllers.blc]\n")
    assert main(["validate", str(good)]) == 0
    err = capsys.readouterr().err
    assert "valid" in err and "blc" in err
    assert "k Ts / Phi = 1.6" in err  # the coarse Ts is warned about, not refused
    bad = tmp_path / "bad.toml"
    bad.write_text("ts = 0\n[noise.y]\nsnr = 1\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "2 errors" in err and "ts: Input should be greater than 0" in err
    assert main(["validate", str(tmp_path / "missing.toml")]) == 2


def test_outputs_are_not_overwritten_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "s.toml"
    file.write_text("duration = 0.5\n[controllers.blc]\n")
    out = tmp_path / "run.csv"
    assert main(["run", str(file), "--out", str(out)]) == 0
    first = out.read_bytes()
    assert main(["run", str(file), "--out", str(out)]) == 2
    assert "exists; use --force" in capsys.readouterr().err
    assert out.read_bytes() == first
    assert main(["init", str(file)]) == 2  # init refuses too
    assert main(["run", str(file), "--out", str(out), "--force"]) == 0
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporary file


def test_run_reports_failure_with_samples(tmp_path: Path) -> None:
    file = tmp_path / "s.toml"
    file.write_text("noise = false\n[initial_state]\npsi = 1.5707\n[controllers.asmc]\n")
    out = tmp_path / "run.parquet"
    assert main(["run", str(file), "--out", str(out)]) == 1
    assert len(pd.read_parquet(out)) == 1


def test_compare_command(tmp_path: Path) -> None:
    file = tmp_path / "s.toml"
    file.write_text(
        'duration = 1.0\n[controllers.asmc]\n[controllers.blc-thin]\nlaw = "blc"\nphi = 0.05\n'
    )
    out = tmp_path / "cmp"
    assert main(["compare", str(file), "--out", str(out)]) == 0
    frame = pd.read_csv(out / "metrics.csv", index_col="controller")
    assert list(frame.index) == ["asmc", "blc-thin"]
    assert (out / "metrics.md").read_text().count("\n") == 4
    assert len(pd.read_json(out / "metrics.json")) == 2
    for stem in ("outputs", "delta_s", "delta_b", "sliding", "gains", "path"):
        assert (out / f"{stem}.png").stat().st_size > 10_000
    assert (
        main(["compare", str(file), "--out", str(out), "--controllers", "blc-thin", "--force"]) == 0
    )
    assert main(["compare", str(file), "--out", str(out), "--controllers", "nope", "--force"]) == 2


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_every_example_runs(path: Path) -> None:
    spec = config.load(path)
    assert spec.controllers
    for ctrl in spec.controllers.values():
        res = auvsmc.simulate(spec.scenario, ctrl, seed=spec.seed)
        assert res.ok, res.message
        assert np.isfinite(res.to_dataframe().to_numpy()).all()


def test_examples_are_shipped() -> None:
    assert len(EXAMPLES) >= 5


# --- property tests: random and corrupted documents give validation errors, never crashes ---

KEYS = [
    "seed",
    "duration",
    "ts",
    "n_sub",
    "surge_speed",
    "coefficients",
    "noise",
    "variation",
    "disturbances",
    "initial_state",
    "rudders",
    "current",
    "reference",
    "controllers",
    "singular_tol",
    "divergence_bound",
    "psi",
    "y",
    "snr_db",
    "std",
    "kind",
    "amplitude",
    "start",
    "stop",
    "phi",
    "k",
    "eps",
    "blc",
    "asmc",
    "max_angle",
    "x",
    "typo",
]
SCALARS = st.one_of(
    st.booleans(),
    st.integers(-5, 50),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["printed", "table1", "step", "sine", "blc", "abc", ""]),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)
    ),
    max_leaves=12,
)
DOCUMENTS = st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=6)


def _check(spec: config.ScenarioFile) -> None:
    # A valid document that is cheap enough is run: a failure is a status, and an "ok" run
    # has no NaN anywhere.
    sc = spec.scenario
    if sc.n_steps * sc.n_sub > 2000:
        return
    for ctrl in spec.controllers.values():
        res = auvsmc.simulate(sc, ctrl, seed=spec.seed)
        if res.ok:
            assert np.isfinite(res.to_dataframe().to_numpy()).all()
        else:
            assert res.status in ("singular", "diverged") and res.message


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(DOCUMENTS)
def test_random_documents_only_give_validation_errors(document: dict) -> None:
    try:
        text = tomlkit.dumps(document)
    except Exception:  # not representable as TOML: not a document a user can write
        return
    try:
        spec = config.loads(text)
    except config.ConfigError as exc:
        assert exc.errors and all(isinstance(e, str) and e for e in exc.errors)
        return
    _check(spec)


PAPER = config.paper_file()


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(0, len(PAPER) - 1),
            st.integers(0, 8),
            st.text(alphabet='=[]"#.,x01-e \n', max_size=4),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_corrupted_paper_files_only_give_validation_errors(edits: list) -> None:
    text = PAPER
    for pos, cut, insert in edits:
        text = text[:pos] + insert + text[pos + cut :]
    try:
        spec = config.loads(text)
    except config.ConfigError as exc:
        assert exc.errors
        return
    sc = spec.scenario
    short = auvsmc.Scenario.model_validate(
        {**sc.model_dump(), "duration": sc.ts * min(sc.n_steps, 200)}
    )
    _check(config.ScenarioFile(short, spec.seed, spec.controllers))


def test_nan_never_passes_validation() -> None:
    for text in (
        "duration = nan\n",
        "[initial_state]\npsi = nan\n",
        "[controllers.asmc]\neps = nan\n",
        "[rudders]\nmax_angle = [nan, 1.0]\n",
    ):
        with pytest.raises(config.ConfigError):
            config.loads(text)
    assert math.isinf(
        config.loads("[rudders]\nmax_angle = [inf, 1.0]\n").scenario.rudders.max_angle[0]
    )


def test_metric_windows_from_the_file(tmp_path: Path) -> None:
    file = tmp_path / "short.toml"
    file.write_text(
        "duration = 8.0\n[metrics]\nsteady_start = 6.0\nchattering_start = 4.0\n"
        "tolerance = 0.1\n[controllers.blc]\n"
    )
    spec = config.load(file)
    res = auvsmc.simulate(spec.scenario, spec.controller(), seed=spec.seed)
    row = spec.metrics.summary(res)
    from auvsmc.sim import metrics as mt

    assert row["rms_y"] == mt.rms(res, "y", (6.0, 8.0))
    assert row["chattering_b"] == mt.chattering_index(res, "delta_b", (4.0, 8.0))
    assert row["convergence_time_y"] == mt.convergence_time(res, "y", tol=0.1)
    assert math.isnan(mt.summary(res)["rms_y"])  # the SPEC default window [15, T] is empty
    out = tmp_path / "cmp"
    assert main(["compare", str(file), "--out", str(out)]) == 0
    assert pd.read_csv(out / "metrics.csv")["rms_y"].notna().all()
    with pytest.raises(config.ConfigError, match=r"metrics\.tolerance: Input should be greater"):
        config.loads("[metrics]\ntolerance = 0\n")


def test_odd_inputs_give_exit_2_not_tracebacks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ok = tmp_path / "ok.toml"
    ok.write_text("duration = 0.2\n[controllers.blc]\n")
    (tmp_path / "d.csv").mkdir()
    assert main(["run", str(ok), "--out", str(tmp_path / "d.csv"), "--force"]) == 2
    odd_law = tmp_path / "law.toml"
    odd_law.write_text("[controllers.x]\nlaw = [1]\n")
    assert main(["validate", str(odd_law)]) == 2
    assert "controllers.x.law: must be a registry name" in capsys.readouterr().err
    empty = tmp_path / "none.toml"
    empty.write_text("duration = 0.2\n")
    assert main(["compare", str(empty), "--out", str(tmp_path / "cmp")]) == 2
    assert not (tmp_path / "cmp" / "metrics.csv").exists()
    marked = tmp_path / "marked.toml"
    marked.write_text('duration = 0.2\n[controllers."a[/b]"]\nlaw = "blc"\n')
    assert main(["validate", str(marked)]) == 0
    assert "a[/b]" in capsys.readouterr().err


def test_compare_does_not_overwrite_figures(tmp_path: Path) -> None:
    file = tmp_path / "s.toml"
    file.write_text("duration = 0.2\n[controllers.blc]\n")
    out = tmp_path / "cmp"
    assert main(["compare", str(file), "--out", str(out)]) == 0
    for metrics in out.glob("metrics.*"):
        metrics.unlink()
    before = (out / "outputs.png").stat().st_mtime_ns
    assert main(["compare", str(file), "--out", str(out)]) == 2
    assert (out / "outputs.png").stat().st_mtime_ns == before
