"""The lane engine's measurements, for ``bench_engine.py``: the L sweep, the 10,000-run batch
and what the kernel's time goes to.

* :func:`sweep`: runs/s of ``simulate_many`` (metrics only, one process) for every law on the
  paper scenario, on the scalar engine and on lanes of L = 1 ... 128, all in this run;
* :func:`torpedo_sweep`: the same for the torpedo family, on the REMUS 100 lawnmower survey of
  ``examples/remus_lawnmower.toml`` (every law and both baseline autopilots);
* :func:`big_batch`: 10,000 paper runs on 2 workers, scalar against lanes;
* :func:`transcendental_share`: the scalar kernel against the same kernel compiled with
  ``math.sin``/``cos``/``exp`` replaced by cheap polynomials (wrong values, the same loop):
  what the libm calls cost, which lanes cannot vectorize without a vector math library.
"""

from __future__ import annotations

import math
import time
import types
from typing import Any

import numba

import auvsmc
from auvsmc.sim.families import seed_sequence
from auvsmc.sim.paper_engine import closed_loop, pack_run

LANES = (1, 4, 16, 32, 64, 128)


#: Each cell of the sweep is the best of this many measurements (the machine is shared).
REPEATS = 3


def _rate(n: int, repeats: int = 1, **kwargs: Any) -> float:
    """Runs per second of one simulate_many call, the best of ``repeats``."""
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        frame = auvsmc.simulate_many(**kwargs)
        elapsed = time.perf_counter() - start
        assert len(frame) == n
        best = max(best, n / elapsed)
    return best


def sweep(quick: bool) -> None:
    """The L sweep: one process, every law, runs/s and the ratio to the scalar engine."""
    n = 16 if quick else 128
    duration = 1.0 if quick else 20.0
    sc = auvsmc.paper_scenario(duration=duration)
    settings = auvsmc.sim.metrics.MetricSettings(
        steady_start=min(15.0, duration / 2), chattering_start=min(12.0, duration / 2)
    )
    head = " | ".join(f"L = {lanes}" for lanes in LANES)
    rounds = f"best of {1 if quick else REPEATS} interleaved rounds"
    print(f"\n| law (runs/s, 1 process, {n} runs of {duration:g} s, {rounds}) | scalar | {head} |")
    print("|---|" + "---|" * (len(LANES) + 1))
    for name in auvsmc.controller_names():
        ctrl = auvsmc.controller(name)
        common = {"scenarios": sc, "controllers": ctrl, "seeds": n, "workers": 1}
        common["metrics"] = settings
        configs: list[dict[str, Any]] = [{"engine": "scalar"}] + [{"lanes": k} for k in LANES]
        best = _interleaved(common, configs, n, 1 if quick else REPEATS)
        scalar = best[0]
        cells = [f"{rate:.0f} ({rate / scalar:.2f}x)" for rate in best[1:]]
        print(f"| {name} | {scalar:.0f} | " + " | ".join(cells) + " |")
    _mixed(n, sc, settings)


def _interleaved(
    common: dict[str, Any], configs: list[dict[str, Any]], n: int, rounds: int
) -> list[float]:
    """The best runs/s of each config over interleaved rounds (a change of the machine's load
    falls on every column alike), after a warm-up of each."""
    for config in configs:
        _rate(2, **{**common, "seeds": 2, **config})  # compile or load the kernels
    best = [0.0] * len(configs)
    for _ in range(rounds):
        for i, config in enumerate(configs):
            best[i] = max(best[i], _rate(n, **common, **config))
    return best


TORPEDO_LANES = (1, 4, 16, 32)


def torpedo_sweep(quick: bool) -> None:
    """The torpedo family's sweep: one process, REMUS 100's lawnmower survey (600 s at Ts =
    0.02 s; 60 s with ``quick``), every law and the two baselines, scalar against lanes."""
    import warnings
    from pathlib import Path

    warnings.simplefilter("ignore")
    spec = auvsmc.load(Path(__file__).resolve().parent.parent / "examples" / "remus_lawnmower.toml")
    sc = spec.scenario
    if quick:
        sc = sc.model_copy(update={"duration": 60.0})
    n = 4 if quick else 32
    rounds = 1 if quick else REPEATS
    head = " | ".join(f"L = {lanes}" for lanes in TORPEDO_LANES)
    print(
        f"\n| REMUS 100 lawnmower (runs/s, 1 process, {n} runs of {sc.duration:g} s, best of "
        f"{rounds} interleaved rounds) | scalar | {head} |"
    )
    print("|---|" + "---|" * (len(TORPEDO_LANES) + 1))
    rows = [(name, sc, ctrl) for name, ctrl in spec.controllers.items()]
    for autopilot in ("integral-smc", "mss-pid"):
        baseline = sc.model_copy(
            update={"heading": sc.heading.model_copy(update={"autopilot": autopilot})}
        )
        rows.append((autopilot, baseline, spec.controllers["blc"]))
    configs: list[dict[str, Any]] = [{"engine": "scalar"}] + [{"lanes": k} for k in TORPEDO_LANES]
    for name, scenario, ctrl in rows:
        common = {
            "scenarios": scenario, "controllers": ctrl, "seeds": n, "workers": 1,
            "metrics": spec.metrics,
        }  # fmt: skip
        best = _interleaved(common, configs, n, rounds)
        cells = [f"{rate:.1f} ({rate / best[0]:.2f}x)" for rate in best[1:]]
        print(f"| {name} | {best[0]:.1f} | " + " | ".join(cells) + " |")
    _torpedo_wide(spec, sc, 8 if quick else 128, rounds)


def _torpedo_wide(spec: Any, sc: Any, n: int, rounds: int) -> None:
    """ASMC on the survey with more runs than the sweep, for batches of 64 and 128 lanes."""
    wide = (16, 64, 128)
    configs: list[dict[str, Any]] = [{"engine": "scalar"}] + [{"lanes": k} for k in wide]
    common = {
        "scenarios": sc, "controllers": spec.controllers["asmc"], "seeds": n, "workers": 1,
        "metrics": spec.metrics,
    }  # fmt: skip
    best = _interleaved(common, configs, n, rounds)
    head = " | ".join(f"L = {k}" for k in wide)
    print(f"\n| asmc, {n} runs of {sc.duration:g} s (runs/s) | scalar | {head} |")
    print("|---|" + "---|" * (len(wide) + 1))
    cells = [f"{rate:.1f} ({rate / best[0]:.2f}x)" for rate in best[1:]]
    print(f"| asmc | {best[0]:.1f} | " + " | ".join(cells) + " |")


def _mixed(n: int, sc: auvsmc.Scenario, settings: Any) -> None:
    """Batches that mix the nine laws, and lanes that each have a scenario of their own (no
    table shared), against ASMC's uniform batches: what divergence between lanes and unshared
    tables cost."""
    from auvsmc.model.parts import InitialState

    names = auvsmc.controller_names()
    laws = [auvsmc.controller(names[i % len(names)]) for i in range(n)]
    own = [
        sc.model_copy(update={"initial_state": InitialState(y=0.8 + 1e-3 * i)}) for i in range(n)
    ]
    for s in own:
        _ = s.packed  # build the tables before the clock starts, as a study's cache has them
    print("\n| batch of 16 lanes (1 process) | runs/s |")
    print("|---|---|")
    for label, scenarios, controllers in (
        ("asmc, one shared scenario", sc, auvsmc.controller("asmc")),
        ("the nine laws mixed in every batch", sc, laws),
        ("asmc, every lane its own scenario", own, auvsmc.controller("asmc")),
    ):
        seeds = 1 if isinstance(scenarios, list) or isinstance(controllers, list) else n
        rate = _rate(
            n,
            REPEATS,
            scenarios=scenarios,
            controllers=controllers,
            seeds=seeds,
            workers=1,
            metrics=settings,
            lanes=16,
        )
        print(f"| {label} | {rate:.0f} |")


def big_batch(quick: bool) -> None:
    """10,000 paper runs (ASMC, seeds 0 ..) on 2 workers, scalar and lanes, and peak memory."""
    n = 200 if quick else 10_000
    sc = auvsmc.paper_scenario()
    ctrl = auvsmc.controller("asmc")
    print(f"\n| {n} paper runs, 2 workers, metrics only | time | runs/s | ratio |")
    print("|---|---|---|---|")
    rates = {}
    for engine in ("scalar", "lanes"):
        start = time.perf_counter()
        frame = auvsmc.simulate_many(sc, ctrl, seeds=n, workers=2, engine=engine)
        elapsed = time.perf_counter() - start
        assert len(frame) == n and (frame["status"] == "ok").all()
        rates[engine] = n / elapsed
        ratio = rates[engine] / rates["scalar"]
        print(f"| {engine} | {elapsed:.1f} s | {rates[engine]:.0f} | {ratio:.2f}x |")
    # Memory: bench_study.py samples a study's processes (this process's own peak is the
    # sweep's, and the pool's workers are not its children but the fork server's).
    print("\npeak memory of a 10,000-run study: benchmarks/bench_study.py")


def _cheap_math() -> types.ModuleType:
    """``math`` with sin, cos and exp replaced by cheap polynomials (wrong, but branch-free)."""
    cheap = types.ModuleType("cheap_math")
    for name in dir(math):
        setattr(cheap, name, getattr(math, name))

    @numba.njit(inline="always")
    def sin(x: float) -> float:
        return x - x * x * x / 6.0

    @numba.njit(inline="always")
    def cos(x: float) -> float:
        return 1.0 - 0.5 * x * x

    @numba.njit(inline="always")
    def exp(x: float) -> float:
        return 1.0 + x + 0.5 * x * x

    cheap.sin, cheap.cos, cheap.exp = sin, cos, exp
    return cheap


def _variant(fn: Any, replacements: dict[str, Any], memo: dict[int, Any]) -> Any:
    """``fn`` (a numba dispatcher) compiled again with some globals replaced, in it and in
    every dispatcher it calls (not cached)."""
    py = fn.py_func
    if id(py) in memo:
        return memo[id(py)]
    scope = dict(py.__globals__)
    for name in py.__code__.co_names:
        obj = scope.get(name)
        if name in replacements:
            scope[name] = replacements[name]
        elif isinstance(obj, numba.core.registry.CPUDispatcher):
            scope[name] = _variant(obj, replacements, memo)
    clone = types.FunctionType(py.__code__, scope, py.__name__, py.__defaults__, py.__closure__)
    skip = ("cache", "boundscheck", "nopython")
    options = {k: v for k, v in fn.targetoptions.items() if k not in skip}
    memo[id(py)] = numba.njit(**options)(clone)
    return memo[id(py)]


def _best(fn: Any, args: Any, repeats: int) -> float:
    fn(*args)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - start)
    return min(times)


def transcendental_share(quick: bool) -> None:
    """The scalar kernel with and without its libm calls (ASMC and BLC, the paper scenario
    without noise so that the cheap variant stays on a comparable path)."""
    repeats = 3 if quick else 21
    duration = 1.0 if quick else 20.0
    sc = auvsmc.paper_scenario(duration=duration, noise=False)
    cheap = _variant(closed_loop, {"math": _cheap_math()}, {})
    head = f"kernel, one {duration:g} s run | libm sin/cos/exp | cheap polynomials | libm share"
    print(f"\n| {head} |")
    print("|---|---|---|---|")
    for name in ("asmc", "blc"):
        ctrl = auvsmc.controller(name)
        args = pack_run(sc, ctrl, seed_sequence(0))
        cheap_args = pack_run(sc, ctrl, seed_sequence(0))
        # Interleaved: the least of each over the same stretch of the machine's load.
        real = fake = math.inf
        for _ in range(3):
            real = min(real, _best(closed_loop, args, repeats // 3))
            fake = min(fake, _best(cheap, cheap_args, repeats // 3))
        share = 1.0 - fake / real
        print(f"| {name} | {real * 1e3:.2f} ms | {fake * 1e3:.2f} ms | {100 * share:.0f} % |")
