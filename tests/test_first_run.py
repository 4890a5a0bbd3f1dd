"""The first run of a new user (issue 27, items 4-6): a quick ``import auvsmc``, a public API
to import from, the progress bar's rate, and no lock file left behind."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import auvsmc
from auvsmc.cli.common import Throughput
from auvsmc.io import exclusive_writer, provisional_writer

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = ("model", "control", "sim", "files", "studies", "paper", "interfaces")
#: Loaded on first use only: together about 3 s of ``import auvsmc`` before issue 27.
HEAVY = ("scipy.signal", "scipy.stats", "matplotlib", "pandas", "pyarrow", "numba")


def _modules_after(code: str) -> set[str]:
    """The modules a fresh interpreter holds after running ``code``."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    return set(json.loads(out.splitlines()[-1]))


def test_import_auvsmc_loads_no_compiler_scipy_signal_pandas_or_matplotlib():
    loaded = _modules_after("import auvsmc")
    assert "auvsmc" in loaded
    assert not [name for name in HEAVY if name in loaded]


def test_the_help_of_the_command_loads_no_compiler_scipy_signal_pandas_or_matplotlib():
    loaded = _modules_after(
        "import contextlib, io\n"
        "from auvsmc.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['--help']) == 0"
    )
    assert "auvsmc.cli.app" in loaded
    assert not [name for name in HEAVY if name in loaded]


def test_the_users_verbs_are_at_the_top_level():
    from auvsmc.files.scenario_file import load
    from auvsmc.studies.plan import Study
    from auvsmc.studies.runner import run_study
    from auvsmc.studies.storage import read_results

    assert auvsmc.load is load and auvsmc.Study is Study
    assert auvsmc.run_study is run_study and auvsmc.read_results is read_results
    assert {"load", "Study", "run_study", "read_results"} <= set(auvsmc.__all__)
    assert "tune" in dir(auvsmc)
    with pytest.raises(AttributeError, match="simulat"):
        _ = auvsmc.simulat  # type: ignore[attr-defined]


def _stub_homes(package_name: str) -> dict[str, str]:
    """Public name -> defining module, read from the package's ``__init__.pyi`` with ast."""
    package = importlib.import_module(package_name)
    stub = Path(package.__file__).with_suffix(".pyi")
    homes = {}
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, ast.ImportFrom):
            assert node.level == 1, f"{stub}: {node.module} is not below the package"
            homes.update({alias.name: f"{package_name}.{node.module}" for alias in node.names})
    return homes


@pytest.mark.parametrize("name", ["auvsmc", *(f"auvsmc.{sub}" for sub in SUBPACKAGES)])
def test_each_public_name_of_a_package_is_the_object_its_module_defines(name):
    package = importlib.import_module(name)
    homes = _stub_homes(name)
    assert package.__all__, f"{name} exports nothing"
    assert set(package.__all__) - {"__version__"} <= set(homes)
    for public in set(package.__all__) - {"__version__"}:
        value = getattr(package, public)
        home = importlib.import_module(homes[public])
        assert value is getattr(home, public), f"{name}.{public}"
        assert public in dir(package)
        # A name that is also a module's would be replaced by the module once imported.
        assert importlib.util.find_spec(f"{name}.{public}") is None, f"{name}.{public}"


def _user_files() -> list[Path]:
    """The gallery's examples, the docs' pages and the README: what a user copies from."""
    docs = [p for p in (ROOT / "docs").rglob("*") if p.suffix in (".md", ".rst")]
    docs = [p for p in docs if not {"_build", "gallery", "generated"} & set(p.parts)]
    return sorted([*(ROOT / "examples").rglob("*.py"), *docs, ROOT / "README.md"])


# ``auvsmc.sim.metrics`` is below a subpackage's __init__; ``auvsmc.sim`` is not.
_DEEP_IMPORT = re.compile(
    r"^\s*(?:from\s+auvsmc\.\w+\.\w+|import\s+[\w., ]*\bauvsmc\.\w+\.\w+)", re.MULTILINE
)


def test_no_example_page_or_readme_imports_below_a_subpackage():
    files = _user_files()
    assert len(files) > 20  # the scan sees the gallery and the pages
    deep = {
        f"{path.relative_to(ROOT)}: {m.group(0).strip()}"
        for path in files
        for m in _DEEP_IMPORT.finditer(path.read_text(encoding="utf-8"))
    }
    assert not deep, sorted(deep)


def test_the_deep_import_pattern_catches_what_it_should():
    assert _DEEP_IMPORT.search("x = 1\nfrom auvsmc.sim.metrics import summary\n")
    assert _DEEP_IMPORT.search("    import auvsmc.interfaces.envs\n")
    assert _DEEP_IMPORT.search("import auvsmc, auvsmc.interfaces.envs\n")
    assert not _DEEP_IMPORT.search("from auvsmc.sim import summary\nimport auvsmc\n")


def test_throughput_is_runs_over_the_time_since_its_start():
    now = [100.0]  # a clock the test moves: nothing waits, whatever the machine's load
    rate = Throughput(clock=lambda: now[0])
    assert rate.text() == "…" and rate.rate == 0.0
    now[0] = 100.5
    rate.update(10)
    assert rate.elapsed == 0.5
    assert rate.rate == 20.0
    assert rate.text() == "20"
    now[0] = 101.0
    rate.update(2510)
    assert rate.rate == 2510.0 and rate.text() == "2,510"
    rate.restart()
    assert rate.runs == 0 and rate.text() == "…"
    now[0] = 101.25
    rate.update(5)
    assert rate.elapsed == 0.25 and rate.rate == 20.0


def test_the_bar_and_the_summary_of_a_study_give_one_rate(tmp_path, capsys):
    from auvsmc.cli import main

    scenario = tmp_path / "mc.toml"
    scenario.write_text(
        (ROOT / "examples" / "montecarlo.toml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    out = tmp_path / "mc.parquet"
    args = ["montecarlo", str(scenario), "--runs", "3", "--out", str(out), "--workers", "1"]
    assert main(args) == 0
    text = " ".join(capsys.readouterr().err.split())
    summary = re.search(r"computed [\d,]+ runs in [\d.]+ s \(([\d,]+) runs/s\)", text)
    assert summary, text
    bar_rates = re.findall(r"([\d,]+|…) runs/s", text.replace(summary.group(0), ""))
    assert bar_rates and bar_rates[-1] == summary.group(1), text


def test_a_study_command_leaves_no_lock_file(tmp_path, capsys):
    from auvsmc.cli import main

    out = tmp_path / "mc.parquet"
    args = ["montecarlo", str(ROOT / "examples" / "montecarlo.toml"), "--runs", "2"]
    assert main([*args, "--out", str(out), "--workers", "1"]) == 0
    assert list(out.glob("part-*")) and not list(out.rglob("*.lock"))
    assert not (out / "_writer.json").exists()


def test_the_writer_lock_goes_with_the_block_ending_well_or_not(tmp_path):
    with exclusive_writer(tmp_path / "a") as held:
        assert held.exists()
    assert not held.exists() and (tmp_path / "a").is_dir()
    with pytest.raises(RuntimeError), provisional_writer(tmp_path / "b") as state:
        state.keep()
        (tmp_path / "b" / "kept.txt").write_text("x")
        raise RuntimeError("after keep")
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["kept.txt"]


def test_a_writer_that_locked_a_removed_lock_file_takes_the_new_one(tmp_path, monkeypatch):
    import filelock

    from auvsmc import io as auvsmc_io

    # The previous holder removed the lock file after this writer opened it: the first lock
    # taken is on a file no path names any more; the writer must let it go and lock anew.
    taken: list[bool] = []
    real = auvsmc_io._locks_path

    def first_is_stale(lock: filelock.BaseFileLock, path: Path) -> bool:
        taken.append(real(lock, path))
        if len(taken) == 1:
            path.unlink()
            return real(lock, path)
        return taken[-1]

    monkeypatch.setattr(auvsmc_io, "_locks_path", first_is_stale)
    with exclusive_writer(tmp_path) as held:
        assert taken == [True, True] and held.exists()
    assert not held.exists()
