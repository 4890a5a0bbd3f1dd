"""Mutation score of the math modules with cosmic-ray (``make mutants``; not part of CI).

Usage::

    python tests/mutants.py [MODULE ...] [--work DIR] [--sample N] [--seed S]

MODULE is a key of :data:`TARGETS` (``laws``, ``surfaces``, ``plant``, ``coefficients``,
``metrics``, ``kernel``; default: all). For each, cosmic-ray mutates the module's source and
runs that module's targeted tests (:data:`TARGETS`); a mutant is *killed* when they fail.

Two things make every mutation visible to the tests:

- the work happens in a scratch copy of ``src``, ``tests`` and ``pyproject.toml`` (cosmic-ray
  edits files in place, so the real tree is never touched, even if it is interrupted);
- ``NUMBA_DISABLE_JIT=1``: the kernels run as plain Python, so no compiled code, and no
  on-disk numba cache, can stand between a mutated source and the test (with the JIT on, the
  tests' cache is keyed by a hash of the sources, tests/conftest.py, but compiling every
  mutant would take minutes each).

Operators: cosmic-ray's core set minus those that cannot tell anything here
(:data:`EXCLUDED_OPERATORS`): bitwise operators replacing float arithmetic (a TypeError, so
always killed), and ``RemoveDecorator`` (removing ``@jit`` changes nothing when the JIT is
disabled: equivalent by construction). Mutants inside a function's parameter or return
annotations are left out too: under ``from __future__ import annotations`` those are strings
that nothing evaluates (:func:`_function_annotations`). ``--sample N`` keeps a seeded random
sample of N mutants per module, for a score in bounded time (the full set of laws.py is about
700).

Results: ``DIR/<module>.sqlite`` (cosmic-ray's session; ``cr-report`` reads it) and a summary
line per module, ``killed / total`` and the surviving mutants. Survivors are either killed by
a new test or listed with a reason in tests/MUTANTS.md.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent

#: Module -> (source path, the tests that check it, fastest killers first).
TARGETS = {
    "laws": (
        "src/auvsmc/control/laws.py",
        [
            "tests/test_law_formulas.py",
            "tests/test_laws.py",
            # compiled vs interpreted: meaningless with the JIT off
            "--deselect tests/test_laws.py::test_interpreted_and_compiled_laws_agree",
        ],
    ),
    "surfaces": (
        "src/auvsmc/control/surfaces.py",
        ["tests/test_surface_formulas.py", "tests/test_law_formulas.py"],
    ),
    "plant": ("src/auvsmc/model/plant.py", ["tests/test_plant.py", "tests/test_rk4.py"]),
    "coefficients": (
        "src/auvsmc/model/coefficients.py",
        ["tests/test_coefficients.py", "tests/test_plant.py"],
    ),
    "metrics": ("src/auvsmc/sim/metrics.py", ["tests/test_metrics.py"]),
    "kernel": (
        "src/auvsmc/sim/kernel.py",
        [
            "tests/test_stop_reasons.py",
            "tests/test_controller_state.py",
            "tests/test_law_formulas.py",
            "tests/test_rk4.py",
            # the actuator paths of the loop (servo, delay, dead band, quantum, limits)
            "tests/test_actuators.py",
            "--deselect",
            "tests/test_actuators.py::test_warmup_makes_the_first_step_use_the_compiled_loop",
            # with the JIT off, the "compiled" engine is the same Python source without the
            # python engine's np.errstate: its overflow warning is an error under -W error
            "--deselect",
            "'tests/test_stop_reasons.py::test_non_finite_state_stops_diverged[compiled]'",
        ],
    ),
}

#: Operators left out (regular expressions on cosmic-ray's operator names); see above.
EXCLUDED_OPERATORS = r"_(RShift|LShift|BitOr|BitAnd|BitXor)$|^core/RemoveDecorator$"

CONFIG = """[cosmic-ray]
module-path = "{module}"
timeout = {timeout}
excluded-modules = []
test-command = "{python} -m pytest -x -q -p no:cacheprovider -p no:randomly {tests}"

[cosmic-ray.distributor]
name = "local"
"""


def _scratch_copy(work: Path) -> Path:
    tree = work / "tree"
    if tree.exists():
        shutil.rmtree(tree)
    tree.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", ".numba-cache")
    for name in ("src", "tests", "examples"):  # tests read examples/*.toml
        shutil.copytree(ROOT / name, tree / name, ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", tree / "pyproject.toml")
    return tree


Span = tuple[tuple[int, int], tuple[int, int]]


def _function_annotations(source: str) -> list[Span]:
    """(start, end) of every parameter and return annotation, as (line, column) pairs.

    Empty unless the module has ``from __future__ import annotations``: then these are strings
    that nothing evaluates (numba and the callers never read them; mypy checks them), so a
    mutation inside one, e.g. ``float | None`` -> ``float + None``, is equivalent by
    construction. Class-level annotations are kept: pydantic evaluates those.
    """
    import ast

    tree = ast.parse(source)
    lazy = any(
        isinstance(node, ast.ImportFrom)
        and node.module == "__future__"
        and any(alias.name == "annotations" for alias in node.names)
        for node in tree.body
    )
    spans: list[Span] = []
    for node in ast.walk(tree) if lazy else ():
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            a = node.args
            params = [*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg]
            notes = [p.annotation for p in params if p is not None and p.annotation is not None]
            notes += [node.returns] if node.returns is not None else []
            spans += [
                ((n.lineno, n.col_offset), (n.end_lineno or n.lineno, n.end_col_offset or 0))
                for n in notes
            ]
    return spans


def _select(session: Path, sample: int | None, seed: int, source: Path) -> tuple[int, int]:
    """Drop the excluded operators and the mutants inside function annotations of ``source``,
    then keep a random sample; (generated, kept)."""
    import random
    import re
    import sqlite3

    spans = _function_annotations(source.read_text())
    with sqlite3.connect(session) as db:
        rows = db.execute(
            "SELECT job_id, operator_name, start_pos_row, start_pos_col FROM mutation_specs"
        ).fetchall()
        keep = [
            job
            for job, op, row, col in rows
            if not re.search(EXCLUDED_OPERATORS, op)
            and not any(lo <= (row, col) < hi for lo, hi in spans)
        ]
        if sample is not None and sample < len(keep):
            keep = random.Random(seed).sample(sorted(keep), sample)
        kept = set(keep)
        drop = [(job,) for job, *_ in rows if job not in kept]
        db.executemany("DELETE FROM mutation_specs WHERE job_id = ?", drop)
        db.executemany("DELETE FROM work_items WHERE job_id = ?", drop)
    return len(rows), len(keep)


def _environment(tree: Path) -> dict[str, str]:
    return {
        **os.environ,
        "NUMBA_DISABLE_JIT": "1",
        "HYPOTHESIS_PROFILE": "mutants",
        "PYTHONPATH": str(tree / "src"),
    }


def _write_config(name: str, work: Path, timeout: float) -> Path:
    """cosmic-ray's configuration of one module, with the current :data:`TARGETS`."""
    module, tests = TARGETS[name]
    config = work / f"{name}.toml"
    config.write_text(
        CONFIG.format(module=module, timeout=timeout, python=sys.executable, tests=" ".join(tests))
    )
    return config


def _cosmic(tree: Path, *args: str) -> str:
    """Run one cosmic-ray command in the scratch tree; stop with its output if it fails."""
    done = subprocess.run(
        [str(BIN / "cosmic-ray"), *args],
        cwd=tree,
        env=_environment(tree),
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise SystemExit(f"cosmic-ray {args[0]} failed:\n{done.stdout}\n{done.stderr}")
    return done.stdout


def run_module(
    name: str, work: Path, timeout: float, sample: int | None = None, seed: int = 0
) -> tuple[int, int, list[str]]:
    """Mutate one module; return (killed, total, survivor descriptions)."""
    tree = _scratch_copy(work)
    config = _write_config(name, work, timeout)
    session = work / f"{name}.sqlite"
    session.unlink(missing_ok=True)
    _cosmic(tree, "init", str(config), str(session))
    generated, kept = _select(session, sample, seed, tree / TARGETS[name][0])
    print(f"{name}: {generated} mutants generated, {kept} kept", flush=True)
    _cosmic(tree, "baseline", str(config))
    _cosmic(tree, "exec", str(config), str(session))
    report = subprocess.run(
        [str(BIN / "cr-report"), "--show-diff", str(session)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    (work / f"{name}.report.txt").write_text(report)
    return _summary(session)


def rerun_survivors(name: str, work: Path, timeout: float) -> tuple[int, int, list[str]]:
    """Test the survivors of an earlier session again, with the current tests and TARGETS."""
    import sqlite3

    session = work / f"{name}.sqlite"
    tree = _scratch_copy(work)  # fresh sources too: an interrupted run may leave a mutant
    with sqlite3.connect(session) as db:
        db.execute("DELETE FROM work_results WHERE test_outcome = 'SURVIVED'")
    config = _write_config(name, work, timeout)  # TARGETS may have gained tests since
    # The unmutated tree must pass first: a test that fails anyway would "kill" every mutant.
    _cosmic(tree, "baseline", str(config))
    _cosmic(tree, "exec", str(config), str(session))
    return _summary(session)


def _summary(session: Path) -> tuple[int, int, list[str]]:
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome

    with use_db(str(session), WorkDB.Mode.open) as db:
        total = killed = 0
        survivors = []
        for item, result in db.completed_work_items:
            total += 1
            if result.test_outcome == TestOutcome.SURVIVED:
                mutation = item.mutations[0]
                survivors.append(
                    f"{mutation.module_path}:{mutation.start_pos[0]} {mutation.operator_name} "
                    f"#{mutation.occurrence}\n{result.diff}"
                )
            else:
                killed += 1
    return killed, total, survivors


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="*", default=list(TARGETS), choices=list(TARGETS))
    parser.add_argument("--work", type=Path, default=None, help="work directory (kept)")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds per mutant")
    parser.add_argument("--sample", type=int, default=None, help="mutants per module (all)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sample")
    parser.add_argument(
        "--rerun-survivors",
        action="store_true",
        help="test the survivors of the sessions in --work again with the current tests",
    )
    args = parser.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="auvsmc-mutants-"))
    work.mkdir(parents=True, exist_ok=True)
    for name in args.modules:
        if args.rerun_survivors:
            killed, total, survivors = rerun_survivors(name, work, args.timeout)
        else:
            killed, total, survivors = run_module(name, work, args.timeout, args.sample, args.seed)
        score = 100.0 * killed / total if total else 100.0
        print(
            f"{name}: {killed} / {total} killed ({score:.1f} %), {len(survivors)} survived",
            flush=True,
        )
        for text in survivors:
            print("  " + text.replace("\n", "\n    "))
    print(f"sessions and reports in {work}")


if __name__ == "__main__":
    main()
