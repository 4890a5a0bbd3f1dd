"""Tuning benchmark: 100 trials x 16 samples of a 20 s paper run, against the same 1,600 runs
through ``simulate_many``.

Measured in this run, with the same number of workers:

* ``tune`` (BLC, ``examples/tune_blc_weighted.toml``: the paper scenario with the parameter
  variation and the disturbance drawn per sample; seeded TPE), with the default SQLite storage
  in a temporary directory: the trial loop (first ask to last tell) and the whole call (checks,
  storage, pool start, holdout-free outputs);
* the same loop on optuna's in-memory storage (what the RDB costs);
* ``simulate_many`` of the same 1,600 runs: the 16 drawn scenarios x the 100 tuned
  controllers (one noise seed), in one call.

Ratio: tune loop / simulate_many (target <= 1.3). The machine's load changes every number;
the ratios are measured in the same minute.

Usage: ``python benchmarks/bench_tune.py [--trials N] [--samples N] [--workers N]``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import optuna

import auvsmc
from auvsmc.files.fieldpaths import assign
from auvsmc.model.scenario import Scenario
from auvsmc.tuning import load_settings, tune
from auvsmc.tuning.evaluate import Evaluator
from auvsmc.tuning.results import tuned_values

FILE = Path(__file__).resolve().parent.parent / "examples" / "tune_blc_weighted.toml"


def _timed_tune(**kwargs: Any) -> tuple[float, float, Any]:
    marks: dict[str, float] = {}

    def ready(_settings: Any) -> None:
        marks["start"] = time.perf_counter()

    def progress(*_args: Any) -> None:
        marks["end"] = time.perf_counter()

    start = time.perf_counter()
    _, frame = tune(FILE, on_ready=ready, progress=progress, **kwargs)
    total = time.perf_counter() - start
    return marks["end"] - marks["start"], total, frame


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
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
    with tempfile.TemporaryDirectory() as tmp:
        # Warm the kernel cache and start the fork server (first use is not the subject).
        tune(FILE, trials=2, samples=2, holdout=0, workers=args.workers)
        loop, total, frame = _timed_tune(out=Path(tmp) / "t", workers=args.workers, **budget)
        memory, _, _ = _timed_tune(workers=args.workers, **budget)
    spec, settings, _, _ = load_settings(FILE, budget)
    evaluator = Evaluator(spec, settings)
    doc = spec.document()
    scenarios = []
    for index in range(args.samples):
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
    auvsmc.simulate_many(scenarios, controllers, seeds=[0], workers=args.workers)
    batch = time.perf_counter() - start
    print(f"simulate_many, {runs:,} runs:            {batch:7.2f} s  ({runs / batch:,.0f} runs/s)")
    print(f"tune, trial loop, SQLite storage:   {loop:7.2f} s  ratio {loop / batch:.2f}")
    print(f"tune, whole call (checks, outputs): {total:7.2f} s  ratio {total / batch:.2f}")
    print(f"tune, trial loop, in-memory storage: {memory:6.2f} s  ratio {memory / batch:.2f}")
    per_trial = (loop - batch) / args.trials * 1000
    print(f"\noverhead per trial (SQLite loop - simulate_many) / trials: {per_trial:.0f} ms")


if __name__ == "__main__":
    main()
