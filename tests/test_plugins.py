"""Laws from outside auvsmc: ``state_names`` spelled naturally, entry-point plug-ins, and
``law = "module:Class"`` paths that run only with ``--allow-import``."""

from __future__ import annotations

import math
import re
import textwrap
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

import auvsmc
from auvsmc.cli.app import main
from auvsmc.control import controllers, plugins
from auvsmc.studies.storage import read_results

README = Path(__file__).resolve().parents[1] / "README.md"

LAW_MODULE = '''
import auvsmc

class AdaptiveBLC(auvsmc.SlidingModeController):
    """Adaptive-gain boundary layer: R_i = -K_i sat(s_i / phi), K_i' = gamma |s_i|."""
    state_names: tuple[str, ...] = ("K1", "K2")
    gamma: float = 20.0
    phi: float = 0.1

    def reach(self, s, state):
        return tuple(-k * max(-1.0, min(1.0, si / self.phi)) for si, k in zip(s, state))

    def rate(self, s, state):
        return tuple(self.gamma * abs(si) for si in s)

class NotALaw:
    pass
'''

SHORT = "duration = 0.3\n[metrics]\nsteady_start = 0.1\nchattering_start = 0.1\n"


def test_state_names_without_classvar_makes_no_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # pydantic's "shadows an attribute" would fail here

        class Gains(auvsmc.SlidingModeController):
            state_names: tuple[str, ...] = ("K1", "K2")
            gamma: float = 1.0

            def reach(self, s, state):  # type: ignore[no-untyped-def]
                return (-state[0] * s[0], -state[1] * s[1])

            def rate(self, s, state):  # type: ignore[no-untyped-def]
                return (self.gamma * abs(s[0]), self.gamma * abs(s[1]))

    assert Gains.state_names == ("K1", "K2")
    assert set(Gains.model_fields) == {"lam", "label", "gamma"}  # not a field
    res = auvsmc.simulate(auvsmc.paper_scenario(duration=0.5), Gains(), seed=0)
    assert res.ok and "K1" in res.names and "K2" in res.names
    # K1' = gamma |s1| >= 0 from K1(0) = 0: the logged gain is the running Euler sum.
    k1 = res["K1"]
    assert k1[0] == 0.0 and (k1[1:] >= k1[:-1]).all() and k1[-1] > 0.0
    ts = 1e-3
    assert k1[-1] == pytest.approx(ts * abs(res["s_1"][:-1]).sum(), rel=1e-9)


def test_readme_stateful_law_example_runs() -> None:
    text = README.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    block = next(b for b in blocks if "class AdaptiveBLC" in b)
    namespace: dict[str, object] = {}
    exec(compile(block, str(README), "exec"), namespace)
    res = namespace["res"]
    assert res.status == "ok" and float(res["K1"][-1]) > 0  # type: ignore[attr-defined]
    assert "('ok', True)" in block  # the README says what the test checks


@pytest.fixture
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An installed package (a dist-info on sys.path) with an ``auvsmc.laws`` entry point."""
    (tmp_path / "fake_laws.py").write_text(textwrap.dedent(LAW_MODULE))
    info = tmp_path / "fake_laws-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-laws\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[auvsmc.laws]\nadaptive-blc = fake_laws:AdaptiveBLC\nbroken = fake_laws:NotALaw\n"
        "blc = fake_laws:AdaptiveBLC\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        assert controllers.register_plugins() == ["adaptive-blc"]
        yield tmp_path
    finally:
        controllers._REGISTRY.pop("adaptive-blc", None)
        plugins._SOURCES.pop("adaptive-blc", None)
        plugins.PLUGIN_ERRORS.clear()


def test_plugin_law_is_a_registry_name(
    plugin: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import auvsmc.cli.common

    # A piped table folds its cells at 100 columns: wide enough here to read a cell on one line.
    monkeypatch.setattr(auvsmc.cli.common, "PIPE_WIDTH", 400)
    ctrl = auvsmc.controller("adaptive-blc", gamma=5.0)
    assert type(ctrl).__name__ == "AdaptiveBLC" and ctrl.display_name == "adaptive-blc"
    # a broken plug-in and a taken name are left out, with the reason
    assert "not a SlidingModeController" in plugins.PLUGIN_ERRORS["broken"]
    assert "taken by a built-in" in plugins.PLUGIN_ERRORS["blc"]
    assert controllers.CONTROLLERS["blc"][0] is controllers.BoundaryLayerSMC
    assert main(["controllers"]) == 0
    captured = capsys.readouterr()
    assert "plug-in: fake_laws:AdaptiveBLC" in captured.out
    assert "'broken' not loaded" in captured.err


def test_plugin_law_runs_in_compare_and_montecarlo(
    plugin: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "p.toml"
    file.write_text(
        SHORT + "[controllers.adaptive-blc]\ngamma = 10.0\n[controllers.blc]\n"
        "[uncertainty]\n'noise.y.snr_db' = { dist = \"uniform\", low = 30, high = 50 }\n"
    )
    assert main(["validate", str(file)]) == 0
    assert "plug-in law 'adaptive-blc' from fake_laws:AdaptiveBLC" in capsys.readouterr().err
    out = tmp_path / "cmp"
    assert main(["compare", str(file), "--out", str(out), "--format", "png"]) == 0
    assert "adaptive-blc" in (out / "metrics.csv").read_text()
    mc = tmp_path / "mc.parquet"
    args = ["montecarlo", str(file), "--runs", "3", "--out", str(mc), "--workers", "1"]
    assert main(args) == 0
    frame = read_results(mc)
    assert sorted(set(frame["controller"])) == ["adaptive-blc", "blc"]
    assert (frame["status"] == "ok").all() and len(frame) == 6
    assert all(math.isfinite(x) for x in frame["rms_y"])


def test_module_path_is_imported_only_with_allow_import(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "marker_laws.py").write_text(
        textwrap.dedent(LAW_MODULE) + "\n(__import__('pathlib').Path(__file__).parent"
        " / 'imported.flag').write_text('x')\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    file = tmp_path / "m.toml"
    file.write_text(SHORT + '[controllers.mine]\nlaw = "marker_laws:AdaptiveBLC"\n')
    assert main(["validate", str(file)]) == 2
    err = capsys.readouterr().err
    assert "controllers.mine: Python code 'marker_laws:AdaptiveBLC', refused" in err
    assert "controllers.mine.law: 'marker_laws:AdaptiveBLC' is Python code outside" in err
    assert "--allow-import" in err
    assert not (tmp_path / "imported.flag").exists()  # the code did not run
    assert main(["run", str(file), "--out", str(tmp_path / "r.csv")]) == 2
    assert not (tmp_path / "imported.flag").exists()
    assert main(["validate", str(file), "--allow-import"]) == 0
    assert (tmp_path / "imported.flag").exists()
    out = tmp_path / "r.csv"
    assert main(["run", str(file), "--out", str(out), "--allow-import"]) == 0
    assert "K1" in out.read_text().splitlines()[0]
    bad = tmp_path / "bad.toml"
    bad.write_text(SHORT + '[controllers.x]\nlaw = "marker_laws:NotALaw"\n')
    assert main(["validate", str(bad), "--allow-import"]) == 2
    assert "not a SlidingModeController subclass" in capsys.readouterr().err


# --- modules that fail at import (issue #22) ----------------------------------------------------

BROKEN_MODULES = {
    "syntax": ("def reach(self, s:\n", "SyntaxError: "),
    "runtime": (
        'raise RuntimeError("no licence server\\nsee the log")\n',
        "RuntimeError: no licence server",
    ),
}


@pytest.mark.parametrize("kind", list(BROKEN_MODULES))
def test_a_module_path_that_fails_at_import_is_one_line(
    kind: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    source, first_line = BROKEN_MODULES[kind]
    (tmp_path / f"broken_{kind}.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    file = tmp_path / "b.toml"
    file.write_text(SHORT + f'[controllers.mine]\nlaw = "broken_{kind}:Law"\n')
    assert main(["validate", str(file), "--allow-import"]) == 2
    err = capsys.readouterr().err
    line = next(x for x in err.splitlines() if "controllers.mine.law" in x)
    assert line.startswith(
        f"  controllers.mine.law: cannot import 'broken_{kind}:Law': {first_line}"
    )
    assert "see the log" not in err and "Traceback" not in err


@pytest.fixture
def broken_plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An installed plug-in whose module raises at import."""
    (tmp_path / "failing_laws.py").write_text(BROKEN_MODULES["runtime"][0])
    info = tmp_path / "failing_laws-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: failing-laws\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[auvsmc.laws]\nfailing = failing_laws:Law\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        assert controllers.register_plugins() == []
        yield tmp_path
    finally:
        plugins.PLUGIN_ERRORS.clear()


def test_a_plugin_that_fails_at_import_is_named_with_its_error(
    broken_plugin: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    reason = "failing_laws:Law: RuntimeError: no licence server"
    assert plugins.PLUGIN_ERRORS["failing"] == reason  # the first line only
    file = broken_plugin / "p.toml"
    file.write_text(SHORT + "[controllers.failing]\n")
    assert main(["validate", str(file)]) == 2
    err = capsys.readouterr().err
    assert f"  controllers.failing: plug-in law 'failing' not loaded: {reason}\n" in err
    assert "unknown controller" not in err
