"""Study benchmark: 10,000 paper runs on the local process pool and on a local Dask cluster.

Every number is measured in this run, on the same study (the paper scenario, SPEC §4, with
its four controllers, 2,500 noise samples each), with the same number of workers:

* ``simulate_many``: the batch API without storage (the baseline of the study overhead), on
  the scalar engine (every run with its signals, then ``summary``) and on the lane engine
  (the default: metrics summed in the loop);
* ``run_study`` on the default process pool: chunks stored to a Parquet dataset as they finish;
* ``run_study`` on a local ``dask.distributed`` cluster (``--dask``), its start-up counted
  separately.

Ratios: study / simulate_many (what storing and resumability cost), lanes / scalar and Dask /
process pool (the Dask overhead); and the peak memory of this process and of the largest
worker. The tables of the pool and of Dask must be identical; the script checks it.

Usage: ``python benchmarks/bench_study.py [--quick] [--workers N]`` (``--quick``: 200 runs).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
import threading
import time
from pathlib import Path

# This process single-threaded, as the workers are: an OpenBLAS thread woken by one BLAS call
# spins for a while, and on 2 cores it takes one from the runs being timed (before numpy).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import pandas as pd

import auvsmc
from auvsmc.files.scenario_file import loads, paper_file
from auvsmc.studies.storage import read_results
from auvsmc.studies.study import Study, dask_executor, run_study


class PeakMemory:
    """The largest memory this process and all its descendants (the fork server and the
    workers) take together: the sum of their proportional set sizes, sampled every 0.2 s from
    /proc while the block runs (Linux)."""

    def __init__(self) -> None:
        self.peak_mb = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def __enter__(self) -> PeakMemory:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    def _sample(self) -> None:
        while not self._stop.wait(0.2):
            total = sum(_pss_kb(pid) for pid in _family(os.getpid()))
            self.peak_mb = max(self.peak_mb, total / 1024)


def _family(pid: int) -> list[int]:
    """``pid`` and its descendants, from /proc/PID/task/*/children."""
    out, todo = [], [pid]
    while todo:
        current = todo.pop()
        out.append(current)
        for task in Path(f"/proc/{current}/task").glob("*"):
            try:
                todo += [int(c) for c in (task / "children").read_text().split()]
            except OSError:
                continue
    return out


def _pss_kb(pid: int) -> int:
    # The proportional set size: a page shared by n processes counts 1/n in each, so the sum
    # over the processes is the memory they take together.
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="200 runs (CI smoke test)")
    parser.add_argument("--workers", type=int, default=2, help="workers of both pools")
    args = parser.parse_args()
    samples = 50 if args.quick else 2500
    chunk = 25 if args.quick else 250  # quick: still several chunks per worker
    spec = loads(paper_file())
    study = Study(spec, runs=samples)
    workers = args.workers
    print(
        f"# auvsmc {auvsmc.__version__} study benchmark, {datetime.date.today()}, "
        f"{platform.processor() or platform.machine()}, Python {platform.python_version()}"
    )
    print(
        f"{study.n_runs:,} runs of the paper scenario (4 controllers x {samples:,} noise "
        f"samples), {workers} workers\n"
    )
    with tempfile.TemporaryDirectory() as tmp:
        # Warm the kernel cache of this machine (first-use compilation is not the subject).
        auvsmc.simulate_many(spec.scenario, list(spec.controllers.values()), seeds=2, workers=1)
        batch = {}
        for engine in ("scalar", "lanes"):
            start = time.perf_counter()
            auvsmc.simulate_many(
                spec.scenario,
                list(spec.controllers.values()),
                seeds=range(samples),
                workers=workers,
                chunk_size=chunk,
                engine=engine,
            )
            batch[engine] = time.perf_counter() - start
        t_batch = batch["lanes"]

        start = time.perf_counter()
        with PeakMemory() as memory:
            run_study(study, Path(tmp) / "pool.parquet", workers=workers, chunk_size=chunk)
        t_pool = time.perf_counter() - start

        start = time.perf_counter()
        with dask_executor(workers=workers) as executor:
            t_up = time.perf_counter() - start
            start = time.perf_counter()
            run_study(
                study,
                Path(tmp) / "dask.parquet",
                executor=executor,
                chunk_size=chunk,
                max_pending=2 * workers,
            )
            t_dask = time.perf_counter() - start
        pool = read_results(Path(tmp) / "pool.parquet")
        dask = read_results(Path(tmp) / "dask.parquet")
        pd.testing.assert_frame_equal(pool, dask)

    n = study.n_runs
    rows = [
        ("simulate_many, scalar engine", batch["scalar"], f"{batch['scalar'] / t_batch:.2f}"),
        ("simulate_many (no storage)", t_batch, "1.00"),
        ("run_study, process pool", t_pool, f"{t_pool / t_batch:.2f}"),
        ("run_study, local Dask", t_dask, f"{t_dask / t_batch:.2f}"),
    ]
    print("| path | time (s) | runs/s | time / simulate_many |")
    print("|---|---:|---:|---:|")
    for name, seconds, ratio in rows:
        print(f"| {name} | {seconds:.1f} | {n / seconds:,.0f} | {ratio} |")
    print(
        f"\nDask overhead: {t_dask / t_pool:.2f}x the process pool "
        f"(plus {t_up:.1f} s to start the cluster)"
    )
    print("tables of the process pool and of Dask: identical")
    print(f"lanes: {batch['scalar'] / t_batch:.2f}x the scalar engine's throughput")
    print(
        f"peak memory of run_study on the process pool: {memory.peak_mb:.0f} MB, this process, "
        f"its fork server and its {workers} workers together (the sum of their PSS)"
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
