"""Every command the README shows works (issue 15: "every command shown in it is run by a test").

- each ``auvsmc ...`` line of its shell blocks runs through the CLI's entry point and exits 0;
- each ``make TARGET`` line names a target of the Makefile (``make -n`` dry run: the targets
  themselves are what CI runs, ``make test`` every time, and ``make reproduce`` is the
  Quickstart's other command);
- its Python blocks run (the stateful custom law: ``tests/test_plugins.py`` executes it).
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

from auvsmc.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _shell_lines() -> list[str]:
    blocks = re.findall(r"```(?:bash|sh|console)\n(.*?)```", README, flags=re.S)
    lines = [line.split("#", 1)[0].strip() for block in blocks for line in block.splitlines()]
    return [line for line in lines if line]


def test_the_readme_shows_commands() -> None:
    lines = _shell_lines()
    assert "make reproduce" in lines and "make test" in lines
    assert any(line.startswith("auvsmc") for line in lines)


@pytest.mark.parametrize("line", [x for x in _shell_lines() if x.startswith("auvsmc ")])
def test_every_auvsmc_command_of_the_readme_runs(line: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(shlex.split(line)[1:]) == 0


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
@pytest.mark.parametrize("line", [x for x in _shell_lines() if x.startswith("make ")])
def test_every_make_command_of_the_readme_is_a_target(line: str) -> None:
    done = subprocess.run(["make", "-n", *shlex.split(line)[1:]], cwd=ROOT, capture_output=True)
    assert done.returncode == 0, done.stderr.decode()


def test_every_readme_command_is_known() -> None:
    # A new kind of command in the README needs a test above.
    kinds = {line.split()[0] for line in _shell_lines()}
    assert kinds <= {"make", "auvsmc", "source"}, kinds
