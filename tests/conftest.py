"""Test-session setup: compiled code that matches the sources, markers, Hypothesis profiles.

- **No stale compiled code.** numba invalidates an on-disk cache entry only when the file of the
  cached function itself changes, not when a callee in another file does (an edit to
  ``laws.py`` and its revert left ``closed_loop``'s old machine code in use). Tests therefore
  compile into ``NUMBA_CACHE_DIR = <repo>/.numba-cache/<hash of every source file>``: any edit
  anywhere under ``src/auvsmc`` selects a fresh directory, while unchanged sources reuse the
  last session's code. This must happen before numba is imported, hence at the top of this
  file (pytest imports it before any test module or doctest). Users' installs are untouched:
  they keep numba's default cache. ``make clean-cache`` removes the test caches. Code compiled
  by another numba version or for another CPU (``NUMBA_CPU_NAME``) has a directory of its own.
- **Markers** ``slow`` and one per optional extra (``control``, ``gym``, ``dask``, ``store``);
  a test marked with an extra is skipped, with the reason, when the extra is not installed
  (``pip install -e '.[test]'`` installs them all, so nothing is skipped there).
- **Hypothesis profiles**: ``ci`` (the default: derandomized, no example database, so a run
  is repeatable) and ``fuzz`` (many more examples, still derandomized), chosen with
  ``HYPOTHESIS_PROFILE`` (``make fuzz`` sets ``fuzz``).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.util
import os
import shutil
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ROOT / "src" / "auvsmc"
CACHE_ROOT = ROOT / ".numba-cache"


def source_digest(sources: Path = SOURCES) -> str:
    """SHA-256 (first 16 hex digits) of every ``.py`` file under ``sources``, names included."""
    digest = hashlib.sha256()
    for path in sorted(sources.rglob("*.py")):
        digest.update(path.relative_to(sources).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def _select_numba_cache() -> Path:
    digest = source_digest()
    # Code compiled by another numba (`make test-min`) or for another CPU (NUMBA_CPU_NAME=generic
    # in `make test-baseline`) goes to a directory of its own, beside the host's, so that
    # neither run replaces the other's entries (numba drops an index written by another version).
    cpu = os.environ.get("NUMBA_CPU_NAME", "host")
    cache = CACHE_ROOT / f"{digest}-numba{importlib.metadata.version('numba')}-{cpu}"
    cache.mkdir(parents=True, exist_ok=True)
    for old in CACHE_ROOT.iterdir():  # caches of sources that no longer exist
        if old.is_dir() and not old.name.startswith(digest):
            shutil.rmtree(old, ignore_errors=True)
    os.environ["NUMBA_CACHE_DIR"] = str(cache)  # inherited by subprocesses and workers
    if "numba" in sys.modules:  # imported by a plugin before us: make numba re-read it
        from numba.core import config

        config.reload_config()
    return cache


NUMBA_CACHE = _select_numba_cache()

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "fuzz",
    parent=settings.get_profile("ci"),
    max_examples=500,
)
settings.register_profile(
    "mutants",  # tests/mutants.py: one test run per mutant, interpreted kernels
    parent=settings.get_profile("ci"),
    max_examples=30,
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

#: Marker of an optional extra -> the module it needs.
EXTRAS = {
    "control": "control",
    "gym": "gymnasium",
    "dask": "distributed",
    "store": "zarr",
    "netcdf": "netCDF4",
}

# Tests in files that do not mark themselves, by name -> the extra they need.
_EXTRA_BY_NAME = {
    "test_dask_local_cluster_gives_the_same_table": "dask",
    "test_trajectories_of_selected_samples_go_to_one_store": "store",
    "test_montecarlo_sweep_and_report_from_the_command_line": "store",  # --trajectory-store
}


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--built-site",
        action="store_true",
        help="also run the tests of the built documentation site (make docs runs them)",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: a test that takes more than a few seconds")
    config.addinivalue_line(
        "markers", "built_site: checks docs/_build/html; run by `make docs` (--built-site)"
    )
    for marker, module in EXTRAS.items():
        config.addinivalue_line(
            "markers", f"{marker}: needs the optional extra '{marker}' (module {module})"
        )


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    # The built site's checks need `make docs` first: deselected (not skipped) unless asked for.
    if not config.getoption("--built-site"):
        site = [item for item in items if item.get_closest_marker("built_site")]
        if site:
            config.hook.pytest_deselected(items=site)
            items[:] = [item for item in items if not item.get_closest_marker("built_site")]
    for item in items:
        marker_name = _EXTRA_BY_NAME.get(item.originalname if hasattr(item, "originalname") else "")
        if marker_name and not item.get_closest_marker(marker_name):
            item.add_marker(getattr(pytest.mark, marker_name))
        for marker, module in EXTRAS.items():
            if item.get_closest_marker(marker) and not _installed(module):
                item.add_marker(
                    pytest.mark.skip(reason=f"needs the '{marker}' extra ({module} missing)")
                )


def pytest_report_header(config: pytest.Config) -> list[str]:
    from cpu_dispatch import dispatched

    profile = os.environ.get("HYPOTHESIS_PROFILE", "ci")
    cpu = os.environ.get("NUMBA_CPU_NAME", "host")
    return [
        f"numba cache: {NUMBA_CACHE}; hypothesis profile: {profile}",
        f"numpy SIMD dispatch in use: {' '.join(dispatched()) or 'none (baseline)'}; "
        f"numba CPU: {cpu}",
    ]


def pytest_terminal_summary(terminalreporter: Any) -> None:
    # The fuzz tests record how many cases they ran and how many ran a simulation.
    counts: dict[str, int] = {}
    for report in terminalreporter.stats.get("passed", []) + terminalreporter.stats.get(
        "failed", []
    ):
        for name, value in getattr(report, "user_properties", []):
            if name == "fuzz counts":
                # Cumulative per fuzz module (each keeps its own counter, with its own keys):
                # the later reports of a module hold its earlier counts.
                counts.update(value)
    if counts:
        terminalreporter.section("fuzz cases")
        for key, value in sorted(counts.items()):
            terminalreporter.write_line(f"{key}: {value}")
