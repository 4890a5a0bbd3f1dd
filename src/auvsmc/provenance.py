"""Provenance of an output: which auvsmc, which code, which machine, which command, when.

Every file auvsmc writes (claims, metrics tables, study manifests, Parquet metadata, figures)
carries the record of :func:`provenance`, so that a number found in a folder months later can
be traced to the code and the command that made it.
"""

from __future__ import annotations

import datetime
import platform
import subprocess
import sys
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["PROVENANCE_FILE", "git_commit", "provenance", "provenance_json", "provenance_lines"]

#: The sidecar that records the provenance of the files of an output directory (it keeps
#: tables such as ``metrics.csv`` free of comment lines, so that any CSV reader reads them).
PROVENANCE_FILE = "provenance.json"

# The packages whose versions change numbers (numerics, compilation) or files (storage).
_PACKAGES = ("numpy", "numba", "scipy", "pandas", "pyarrow", "pydantic", "matplotlib")


@cache
def git_commit() -> str | None:
    """The git commit of the source tree auvsmc runs from (``-dirty`` if it has local changes),
    or ``None`` when it is not run from a git clone (an installed wheel)."""
    source = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "-C", str(source), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(source), "status", "--porcelain", "--untracked-files=no", "."],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{commit}-dirty" if dirty else commit or None


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


def provenance(seed: Any = None, command: list[str] | None = None) -> dict[str, Any]:
    """The provenance record of an output.

    Parameters
    ----------
    seed : optional
        The seed of the runs behind the output (recorded as given).
    command : list of str, optional
        The command line; default: ``sys.argv`` of this process.

    Returns
    -------
    dict
        ``auvsmc`` (version), ``git_commit`` (or ``None``), ``python``, one entry per numerical
        package's version, ``platform``, ``seed``, ``command`` and ``date`` (ISO 8601, UTC).

    Examples
    --------
    >>> record = provenance(seed=0, command=["auvsmc", "reproduce"])
    >>> record["seed"], record["command"], sorted(record)[:3]
    (0, 'auvsmc reproduce', ['auvsmc', 'command', 'date'])
    """
    return {
        "auvsmc": _version("auvsmc"),
        "git_commit": git_commit(),
        "python": platform.python_version(),
        **{name: _version(name) for name in _PACKAGES},
        "platform": platform.platform(),
        "seed": seed,
        "command": " ".join(sys.argv if command is None else command),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }


def provenance_lines(record: dict[str, Any], prefix: str = "") -> list[str]:
    """``record`` as ``key: value`` lines (e.g. ``prefix="# "`` for a commented CSV header).

    Examples
    --------
    >>> provenance_lines({"auvsmc": "0.2.0", "seed": 0}, prefix="# ")
    ['# auvsmc: 0.2.0', '# seed: 0']
    """
    return [f"{prefix}{key}: {value}" for key, value in record.items()]


def provenance_json(record: dict[str, Any], files: list[Path]) -> str:
    """The text of ``provenance.json``: ``record`` and the names of the ``files`` it covers
    (write it with :func:`auvsmc.io.write_atomic` beside them).

    Examples
    --------
    >>> print(provenance_json({"auvsmc": "0.2.0"}, [Path("out/metrics.csv")]), end="")
    {
      "auvsmc": "0.2.0",
      "files": [
        "metrics.csv"
      ]
    }
    """
    import json

    names = sorted({Path(f).name for f in files} - {PROVENANCE_FILE})
    return json.dumps({**record, "files": names}, indent=2, default=str) + "\n"
