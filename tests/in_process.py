"""The ``auvsmc`` command run in the test process, for the fuzz tests.

:func:`cli` runs ``auvsmc ARGV`` through :func:`auvsmc.cli.main` and captures its output;
:func:`workdir` gives a fresh directory per Hypothesis example (function-scoped fixtures such
as ``tmp_path`` are shared between a test's examples).
"""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Iterator
from pathlib import Path

from click.testing import CliRunner

from auvsmc.cli import main


def cli(*argv: str) -> tuple[int, str, str]:
    """``auvsmc ARGV`` in this process: (exit code, stdout, stderr). An exception escaping
    :func:`main` is a traceback the user would see: it fails the calling test here."""
    runner = CliRunner()
    with runner.isolation() as (out, err, *_):
        code = main(list(argv))
        return code, out.getvalue().decode(), err.getvalue().decode()


@contextlib.contextmanager
def workdir(prefix: str = "auvsmc-fuzz-") -> Iterator[Path]:
    """A fresh temporary directory, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        yield Path(tmp)
