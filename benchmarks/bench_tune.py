"""Tuning benchmark: 100 trials x 16 samples of a 20 s paper run, against the same 1,600 runs
through ``simulate_many``.

Measured in this run, with the same number of workers:

* ``tune`` (BLC, ``examples/tune_blc_weighted.toml``: the paper scenario with the parameter
  variation and the disturbance drawn per sample; seeded TPE), with the default SQLite storage
  in a temporary directory: the trial loop (first ask to last tell) and the whole call (checks,
  storage, pool start, holdout-free outputs);
* the same loop on optuna's in-memory storage (what the RDB costs);
* ``simulate_many`` of the same 1,600 runs: the 16 drawn scenarios x the 100 tuned
  controllers (one noise seed), in one call, with the same work per run as a trial's: the
  file's ``[metrics]`` windows, sampling warnings off in the workers (``tune`` reports them
  once, not per run), and chunks of 50 runs so that both workers finish together (the default
  250 leaves one worker idle for up to a chunk at the end, which would flatter ``tune``).

Ratio: tune loop / simulate_many (target <= 1.3). The machine's load changes every number:
each is measured in ``--rounds`` interleaved rounds and the least time counts.

Usage: ``python benchmarks/bench_tune.py [--trials N] [--samples N] [--workers N] [--rounds N]``.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import auvsmc
from auvsmc.files.fieldpaths import assign
from auvsmc.model.scenario import Scenario

# optuna, pandas and auvsmc.tuning are imported in the functions: every worker process imports
# this script (multiprocessing imports the main module in its children), and those imports
# would add a second or two to the start of each pool, in the tuning and the baseline alike.

FILE = Path(__file__).resolve().parent.parent / "examples" / "tune_blc_weighted.toml"
#: Runs per task of the simulate_many baseline: 32 tasks for 1,600 runs.
BASELINE_CHUNK = 50


def _timed_tune(**kwargs: Any) -> tuple[float, float, Any]:
    from auvsmc.tuning import tune

    marks: dict[str, float] = {}

    def ready(_settings: Any) -> None:
        marks["start"] = time.perf_counter()

    def progress(*_args: Any) -> None:
        marks["end"] = time.perf_counter()

    start = time.perf_counter()
    _, frame = tune(FILE, on_ready=ready, progress=progress, **kwargs)
    total = time.perf_counter() - start
    return marks["end"] - marks["start"], total, frame


def _baseline(frame: Any, trials: int, samples: int, workers: int) -> float:
    """Seconds of ``simulate_many`` over the drawn samples x the tuned controllers."""
    from auvsmc.tuning import load_settings
    from auvsmc.tuning.evaluate import Evaluator
    from auvsmc.tuning.results import tuned_values

    spec, settings, _, _ = load_settings(FILE, {"trials": trials, "samples": samples})
    evaluator = Evaluator(spec, settings)
    doc = spec.document()
    scenarios = []
    for index in range(samples):
        _, drawn = evaluator.study.sample(index)
        body = {k: v for k, v in assign(doc, drawn).items() if k != "controllers"}
        scenarios.append(Scenario.model_validate(body))
    base = spec.controllers[settings.controller]
    controllers = []
    for _, row in frame.iterrows():
        values = tuned_values({p.name: row[p.name] for p in settings.space}, settings)
        params = assign(doc, values)["controllers"][settings.controller]
        controllers.append(type(base).model_validate(params))
    start = time.perf_counter()
    auvsmc.simulate_many(
        scenarios,
        controllers,
        seeds=[0],
        workers=workers,
        metrics=spec.metrics,
        chunk_size=min(BASELINE_CHUNK, math.ceil(trials * samples / workers)),
    )
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=2, help="repeats; the least time counts")
    args = parser.parse_args()
    import optuna

    from auvsmc.tuning import tune

    # Sampling warnings of the runs, in the workers (the fork server inherits the variable).
    os.environ["PYTHONWARNINGS"] = "ignore::UserWarning:auvsmc.sim.batch"
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"# auvsmc {auvsmc.__version__} tuning benchmark, {datetime.date.today()}, "
        f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, "
        f"{os.cpu_count()} cores, load average {load:.1f} at the start"
    )
    budget = {"trials": args.trials, "samples": args.samples, "holdout": 0}
    runs = args.trials * args.samples
    print(
        f"{args.trials} trials x {args.samples} samples = {runs:,} runs of 20 s, "
        f"{args.workers} workers\n"
    )
    # Warm the kernel cache and start the fork server (first use is not the subject).
    _, frame = tune(FILE, trials=2, samples=2, holdout=0, workers=args.workers)
    _baseline(frame, 2, 2, args.workers)
    times: dict[str, list[float]] = {"batch": [], "loop": [], "total": [], "memory": []}
    for _ in range(args.rounds):
        with tempfile.TemporaryDirectory() as tmp:
            loop, total, frame = _timed_tune(out=Path(tmp) / "t", workers=args.workers, **budget)
        times["loop"].append(loop)
        times["total"].append(total)
        times["batch"].append(_baseline(frame, args.trials, args.samples, args.workers))
        times["memory"].append(_timed_tune(workers=args.workers, **budget)[0])
    for key, values in times.items():
        print(f"{key:>6}: " + ", ".join(f"{v:.2f}" for v in values) + " s")
    batch, loop, total, memory = (min(times[k]) for k in ("batch", "loop", "total", "memory"))
    print(f"\nleast of {args.rounds} rounds each:")
    print(
        f"simulate_many, {runs:,} runs:              {batch:7.2f} s  ({runs / batch:,.0f} runs/s)"
    )
    print(f"tune, trial loop, SQLite storage:     {loop:7.2f} s  ratio {loop / batch:.2f}")
    print(f"tune, whole call (checks, outputs):   {total:7.2f} s  ratio {total / batch:.2f}")
    print(f"tune, trial loop, in-memory storage:  {memory:7.2f} s  ratio {memory / batch:.2f}")
    per_trial = (loop - batch) / args.trials * 1000
    print(f"overhead per trial (SQLite loop - simulate_many) / trials: {per_trial:.0f} ms")
    end_load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average {end_load:.1f} at the end")


if __name__ == "__main__":
    main()
