"""Torpedo-family benchmark: the cost of a REMUS 100 lawnmower run per simulated second.

One row per controller of ``examples/remus_lawnmower.toml`` (the nine reaching laws) and per
baseline autopilot (PythonVehicleSimulator's integral SMC, MSS's heading PID): the median of
``repeats`` runs of the file's 600 s survey at Ts = 0.02 s (guidance, reference model, heading
law, rudder servo, RK4; noise, result and path metrics' inputs included), and the ratio to the
paper's 20 s ASMC run measured in the same run, per simulated second of each.

Usage: ``python benchmarks/bench_torpedo.py [--quick]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import auvsmc


def _median_time(scenario: object, ctrl: object, repeats: int) -> float:
    auvsmc.simulate(scenario, ctrl, seed=0)  # compiled (or loaded) before timing
    times = []
    for i in range(repeats):
        start = time.perf_counter()
        auvsmc.simulate(scenario, ctrl, seed=i)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repeats, to prove it works")
    repeats = 3 if parser.parse_args().quick else 21
    warnings.simplefilter("ignore")
    root = Path(__file__).resolve().parent.parent
    spec = auvsmc.load(root / "examples" / "remus_lawnmower.toml")
    sc = spec.scenario
    paper = auvsmc.paper_scenario()
    per_paper_second = _median_time(paper, auvsmc.controller("asmc"), repeats) / paper.duration
    print(f"# REMUS 100 lawnmower, {sc.duration:g} s at Ts = {sc.ts:g} s; medians of {repeats}")
    print("| controller | time per run | per simulated second | ratio to the paper's ASMC |")
    print("|---|---|---|---|")
    rows = [(name, sc, ctrl) for name, ctrl in spec.controllers.items()]
    for autopilot in ("integral-smc", "mss-pid"):
        baseline = auvsmc.TorpedoScenario(
            **{**sc.model_dump(), "heading": {"autopilot": autopilot}}
        )
        rows.append((autopilot, baseline, spec.controllers["blc"]))
    for name, scenario, ctrl in rows:
        run = _median_time(scenario, ctrl, repeats)
        per_second = run / sc.duration
        print(
            f"| {name} | {run * 1e3:.1f} ms | {per_second * 1e6:.1f} us "
            f"| {per_second / per_paper_second:.3f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
