"""Engine benchmark: one table, every number measured in this run, ratios against auvsmc.

Rows (per 20 s paper run unless said):

* auvsmc compiled: ``auvsmc.simulate`` on the paper scenario (variation + disturbance + 40 dB
  noise), noise generation and result included; and the same with a first-order rudder servo
  (T = 0.05 on both rudders, SPEC §9);
* hand-written numba loop: ``benchmarks/handwritten.py``, the same run specialised by hand,
  noise generated the same way (the baseline of the 2x target);
* auvsmc plain-Python path: ``simulate(..., engine="python")``;
* scipy ``solve_ivp`` (RK45, ``max_step = Ts``) and python-control ``input_output_response``
  (an ``nlsys``, same solver settings) on the same closed loop *without* noise and with the
  controller evaluated continuously (neither can hold a zero-order hold); their right-hand
  side calls auvsmc's compiled plant and law functions, which favours them.

Then ``simulate_many`` throughput at 1 and 2 workers and the peak memory of the batch, and the
lane engine's measurements (``benchmarks/lane_sweep.py``): runs/s for L = 1 ... 128 lanes per
batch against the scalar engine, for every law; 10,000 runs on 2 workers, scalar against lanes,
with peak memory; and the kernel's share of time in libm's sin/cos/exp.

Usage: ``python benchmarks/bench_engine.py [--quick] [--lanes]`` (``--quick``: tiny sizes, to
prove the script works; ``--lanes``: the lane engine's tables only; docs/performance.md comes
from a full run).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import resource
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# This process single-threaded, as the workers are: an OpenBLAS thread woken by one BLAS call
# spins for a while, and on 2 cores it takes one from the runs being timed (before numpy).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import auvsmc
import lane_sweep
import soa_rk4
from auvsmc.control.laws import law_terms
from auvsmc.control.surfaces import (
    Measured,
    NominalModel,
    control_from_reaching,
    sliding_variables,
)
from auvsmc.model.inputs import (
    current_at,
    disturbance_components,
    disturbance_on_plant,
    reference_at,
)
from auvsmc.model.plant import Forcing, effective_coefficients, plant_derivative
from auvsmc.sim.batch import CHUNK_SIZE
from auvsmc.sim.engine import measurement_noise
from handwritten import simulate_handwritten

CONTROLLERS = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")


def median_time(fn: Callable[[], Any], repeats: int) -> float:
    fn()  # warm-up (compilation, caches)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def closed_loop_rhs(
    scenario: auvsmc.Scenario, ctrl: auvsmc.SlidingModeController
) -> tuple[Callable[[float, np.ndarray], np.ndarray], np.ndarray]:
    """Continuous-time closed loop (controller inside the RHS, no noise), for ODE solvers."""
    p = scenario.packed
    lam1, lam2 = ctrl.lam
    law = ctrl.law_id
    params = ctrl._params()
    nominal = tuple(p.coef_nominal)
    scratch = np.empty(p.variation_tables.omega.shape[0] + 15)
    coef = np.empty(8)
    ref = np.empty(6)
    stateful = len(ctrl.state_names) > 0

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        v, r, psi, y = z[0], z[1], z[2], z[4]
        c0, c1 = (z[5], z[6]) if stateful else (0.0, 0.0)
        reference_at(t, p.ref_terms, ref)
        rt = tuple(ref)
        s1, s2, y_dot = sliding_variables(Measured(v, r, psi, y), rt, (lam1, lam2), p.u)
        r1, r2, d0, d1 = law_terms(law, s1, s2, c0, c1, params)
        ds, db = control_from_reaching(
            Measured(v, r, psi, y), y_dot, rt, (lam1, lam2), NominalModel(nominal, p.u), (r1, r2)
        )
        effective_coefficients(t, p.variation_tables, scratch, coef)
        acc_v, acc_r, out_y, out_psi = disturbance_components(t, p.dist_terms, coef, p.u)
        dv, dr = disturbance_on_plant(acc_v, acc_r, out_y, out_psi, psi)
        cx, cy = current_at(t, p.current)
        dx = plant_derivative(v, r, psi, (ds, db), tuple(coef), p.u, Forcing(dv, dr, cx, cy))
        return np.array([*dx, d0, d1]) if stateful else np.array(dx)

    z0 = np.concatenate([p.x0, ctrl.initial_state()])
    rhs(0.0, z0)  # compile the functions' Python entry points before anything is timed
    return rhs, z0


def time_scipy(scenario: auvsmc.Scenario, ctrl: auvsmc.SlidingModeController) -> float:
    from scipy.integrate import solve_ivp

    rhs, z0 = closed_loop_rhs(scenario, ctrl)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, scenario.duration), z0, method="RK45", max_step=scenario.ts)
    elapsed = time.perf_counter() - start
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return elapsed


def time_control(scenario: auvsmc.Scenario, ctrl: auvsmc.SlidingModeController) -> float:
    import control

    rhs, z0 = closed_loop_rhs(scenario, ctrl)
    sys_ = control.nlsys(
        lambda t, x, u, params: rhs(t, x),
        None,
        inputs=0,
        outputs=None,
        states=len(z0),
        name="closed_loop",
    )
    t_grid = np.arange(scenario.n_steps + 1) * scenario.ts
    start = time.perf_counter()
    control.input_output_response(
        sys_, t_grid, 0, X0=z0, solve_ivp_method="RK45", solve_ivp_kwargs={"max_step": scenario.ts}
    )
    return time.perf_counter() - start


def batch_rate(n_runs: int, workers: int) -> tuple[float, float]:
    sc = auvsmc.paper_scenario()
    ctrl = auvsmc.controller("asmc")
    start = time.perf_counter()
    # Small batches get small chunks, so that every worker has work.
    chunk = min(CHUNK_SIZE, max(1, n_runs // (2 * workers)))
    frame = auvsmc.simulate_many(sc, ctrl, seeds=n_runs, workers=workers, chunk_size=chunk)
    elapsed = time.perf_counter() - start
    assert len(frame) == n_runs and (frame["status"] == "ok").all()
    return n_runs / elapsed, elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes (CI smoke test)")
    parser.add_argument("--lanes", action="store_true", help="the lane engine's tables only")
    args = parser.parse_args()
    quick = args.quick
    if args.lanes:
        lanes(quick)
        return
    duration = 0.5 if quick else 20.0
    repeats = 3 if quick else 31
    scenario = auvsmc.paper_scenario(duration=duration)
    clean = auvsmc.paper_scenario(duration=duration, noise=False)
    # The same run with a first-order servo on both rudders (SPEC §9).
    servo_scenario = auvsmc.paper_scenario(
        duration=duration, rudders=auvsmc.RudderLimits(time_constant=(0.05, 0.05))
    )
    print(
        f"# auvsmc engine benchmark, {datetime.date.today()}, {platform.machine()}, "
        f"{platform.processor() or platform.platform()}, Python {platform.python_version()}"
    )
    print(
        f"# per run of {duration:g} s (Ts = 1e-3, RK4); medians of {repeats}; ratio = time / "
        f"auvsmc compiled (same controller)\n"
    )
    rows: list[tuple[str, str, float, float]] = []
    hand_ratio: dict[str, float] = {}
    for name in CONTROLLERS:
        ctrl = auvsmc.controller(name)
        t_auv = median_time(lambda ctrl=ctrl: auvsmc.simulate(scenario, ctrl, seed=1), repeats)

        def handwritten(name: str = name) -> None:
            noise = measurement_noise(scenario.packed, 1)
            simulate_handwritten(name, noise[:, 4], noise[:, 2])

        t_hand = median_time(handwritten, repeats)
        hand_ratio[name] = t_auv / t_hand
        rows.append((name, "auvsmc compiled", t_auv, 1.0))
        t_servo = median_time(
            lambda ctrl=ctrl: auvsmc.simulate(servo_scenario, ctrl, seed=1), repeats
        )
        rows.append(
            (name, "auvsmc compiled, servo T = 0.05 (target <= 1.3)", t_servo, t_servo / t_auv)
        )
        rows.append((name, "hand-written numba loop", t_hand, t_hand / t_auv))
        t_py = median_time(
            lambda ctrl=ctrl: auvsmc.simulate(scenario, ctrl, seed=1, engine="python"), 1
        )
        rows.append((name, "auvsmc plain-Python path", t_py, t_py / t_auv))
        if name in ("asmc", "blc"):
            t_sp = time_scipy(clean, ctrl)
            rows.append((name, "scipy solve_ivp RK45, max_step=Ts, no noise", t_sp, t_sp / t_auv))
            t_ct = time_control(clean, ctrl)
            rows.append(
                (name, "python-control input_output_response, no noise", t_ct, t_ct / t_auv)
            )
    print("| controller | engine | time per run | ratio to auvsmc |")
    print("|---|---|---|---|")
    for name, engine, seconds, ratio in rows:
        shown = f"{seconds * 1e3:.2f} ms" if seconds < 1 else f"{seconds:.2f} s"
        print(f"| {name} | {engine} | {shown} | {ratio:.2f} |")
    worst = max(hand_ratio.values())
    print(f"\nauvsmc / hand-written, worst controller: {worst:.2f} (target <= 2)")

    n_batch = 40 if quick else 2000
    n_big = 100 if quick else 10_000
    print("\n| simulate_many (asmc, paper scenario, metrics only) | runs | time | runs/s |")
    print("|---|---|---|---|")
    for workers in (1, 2):
        rate, elapsed = batch_rate(n_batch, workers)
        print(
            f"| {workers} worker{'s' if workers > 1 else ''} | {n_batch} | {elapsed:.1f} s | "
            f"{rate:.0f} |"
        )
    rate, elapsed = batch_rate(n_big, 2)
    print(f"| 2 workers | {n_big} | {elapsed:.1f} s | {rate:.0f} |")
    self_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(
        f"\npeak memory: this process {self_mb:.0f} MB, largest worker {child_mb:.0f} MB "
        f"(2 workers: at most {self_mb + 2 * child_mb:.0f} MB together)"
    )
    lanes(quick)


def lanes(quick: bool) -> None:
    """The lane engine's tables (benchmarks/lane_sweep.py), with the machine's header."""
    print(
        f"# auvsmc lane engine, {datetime.date.today()}, {platform.machine()}, "
        f"{platform.processor() or platform.platform()}, Python {platform.python_version()}"
    )
    lane_sweep.sweep(quick)
    lane_sweep.torpedo_sweep(quick)
    lane_sweep.transcendental_share(quick)
    soa_rk4.measure(quick)
    lane_sweep.big_batch(quick)


if __name__ == "__main__":
    main()
