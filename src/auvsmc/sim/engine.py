"""Running a controller on a scenario: :func:`simulate` (SPEC §4-§5)."""

from __future__ import annotations

import math
import warnings
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted
from auvsmc.control.controllers import SamplingWarning, SlidingModeController
from auvsmc.control.laws import LAW_NONE, N_STATE
from auvsmc.model.plant import STATE_NAMES
from auvsmc.model.scenario import PackedScenario, Scenario
from auvsmc.sim.kernel import (
    STATUS_DIVERGED,
    STATUS_OK,
    STATUS_SINGULAR_COS,
    LawInputs,
    LimitInputs,
    Outputs,
    PlantInputs,
    TimeInputs,
    closed_loop,
    measure,
)
from auvsmc.sim.result import SimulationResult

__all__ = [
    "KernelInputs",
    "Workspace",
    "kernel_inputs",
    "kernel_limits",
    "measurement_noise",
    "simulate",
]

# The measurement model of the loop, run by numpy on whole signals (the same additions, so the
# same bits as inside the kernel).
_measure = interpreted(measure)

Engine = Literal["auto", "compiled", "python"]
SeedLike = int | np.random.SeedSequence | None


def _seed_sequence(seed: SeedLike) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is not None and (not isinstance(seed, int | np.integer) or seed < 0):
        raise ValueError(f"seed: must be a non-negative integer or a SeedSequence, got {seed!r}")
    return np.random.SeedSequence(seed)


def measurement_noise(packed: PackedScenario, seed: SeedLike) -> NDArray[np.float64]:
    """Noise samples on ``[v, r, psi, x_n, y]`` at every ``t_k``, shape (N+1, 5) (F-ordered).

    Channel i draws from its own child ``SeedSequence`` (spawn order: v, r, psi, x_n, y), so
    adding noise on one channel never changes another channel's samples.
    """
    # One contiguous row per channel (drawn and scaled in place), returned transposed.
    noise = np.zeros((5, packed.n_samples))
    if not packed.noise_std.any():
        return noise.T
    parent = _seed_sequence(seed)
    for i, std in enumerate(packed.noise_std):
        if std > 0.0:
            # The child of spawn index i, built directly: spawn() would depend on how many
            # children the caller's SeedSequence had already given.
            child = np.random.SeedSequence(
                parent.entropy, spawn_key=(*parent.spawn_key, i), pool_size=parent.pool_size
            )
            np.random.default_rng(child).standard_normal(packed.n_samples, out=noise[i])
            noise[i] *= std
    return noise.T


def _python_kernel(ctrl: SlidingModeController) -> Any:
    loop = (
        interpreted(closed_loop)
        if not ctrl.has_own_law
        else interpreted(closed_loop, law_terms=ctrl.plugin_law_terms)
    )

    def run(*args: Any) -> Any:
        # The interpreter computes with numpy scalars, which warn on overflow where the
        # compiled loop (error_model="numpy") does not; either way the run ends "diverged".
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return loop(*args)

    return run


class Workspace:
    """Output arrays reused across runs of one length (batch runs that keep only metrics).

    Reusing them saves the page faults of fresh allocations (about a tenth of a run); the
    signals of a result computed into a workspace are overwritten by the next run.
    """

    def __init__(self) -> None:
        self.arrays: dict[tuple[int, int], Outputs] = {}

    def get(self, n: int, n_state: int) -> Outputs:
        """The output arrays of a run of ``n`` samples with ``n_state`` controller states."""
        key = (n, n_state)
        if key not in self.arrays:
            self.arrays[key] = Outputs(
                np.empty((n, 5)),
                np.empty((n, 2)),
                np.empty((n, 2)),
                np.empty((n, n_state)),
                np.empty((n, 2)),
                np.empty((n, 2)),
                np.empty((n, 2)),
                np.empty((n, 2)),
            )
        return self.arrays[key]


def simulate(
    scenario: Scenario,
    controller: SlidingModeController,
    seed: SeedLike = None,
    *,
    engine: Engine = "auto",
    workspace: Workspace | None = None,
) -> SimulationResult:
    """Run ``controller`` on ``scenario`` and return every signal of SPEC §5.

    Parameters
    ----------
    scenario : Scenario
        Test condition (see :func:`auvsmc.paper_scenario`).
    controller : SlidingModeController
        A controller (see :func:`auvsmc.controller`).
    seed : int or numpy.random.SeedSequence, optional
        Seed of the measurement noise; the same seed gives the same run. ``None`` draws fresh
        entropy, recorded in ``result.seed``.
    engine : {"auto", "compiled", "python"}
        ``compiled``: the numba loop (built-in laws only); ``python``: the same loop run by the
        interpreter (any law, slower); ``auto``: compiled when possible.
    workspace : Workspace, optional
        Reuse these output arrays (the result's signals then live only until the next run
        with the same workspace); default: fresh arrays.

    Warns
    -----
    SamplingWarning
        If ``scenario.ts`` is too coarse for the law (e.g. BLC with ``k Ts / Phi >= 1``).

    Returns
    -------
    SimulationResult
        Status ``ok``, or ``singular``/``diverged`` with the time, state and reason; the
        samples computed before a failure are kept.

    Examples
    --------
    >>> from auvsmc import controller, paper_scenario, simulate
    >>> res = simulate(paper_scenario(), controller("asmc"), seed=1)
    >>> res.status, len(res), round(float(res.t[-1]), 3)
    ('ok', 20001, 20.0)
    """
    use_python = _check_run(scenario, controller, engine)
    sequence = _seed_sequence(seed)
    inputs = kernel_inputs(scenario, controller, sequence, workspace)
    kernel = _python_kernel(controller) if use_python else closed_loop
    code, last = kernel(*inputs)
    return _assemble_result(
        scenario, controller, sequence, inputs, int(code), int(last), use_python
    )


def _check_run(scenario: Scenario, controller: SlidingModeController, engine: Engine) -> bool:
    """Validate the arguments of :func:`simulate`, warn about the sampling; True: interpreted."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected a Scenario, got {type(scenario).__name__}")
    if not isinstance(controller, SlidingModeController):
        raise TypeError(
            f"controller: expected a SlidingModeController, got {type(controller).__name__}"
        )
    if engine not in ("auto", "compiled", "python"):
        raise ValueError(f"engine: must be 'auto', 'compiled' or 'python', got {engine!r}")
    own_law = controller.has_own_law
    if engine == "compiled" and own_law:
        raise ValueError(
            f"engine: 'compiled' needs a built-in law; {type(controller).__name__} writes its "
            "own reach/rate in plain Python, use engine='python' or 'auto'"
        )
    for reason in controller.sampling_warnings(scenario.ts):
        warnings.warn(reason, SamplingWarning, stacklevel=3)
    for reason in scenario.rudders.sampling_warnings(scenario.ts, scenario.n_sub):
        warnings.warn(reason, SamplingWarning, stacklevel=3)
    return engine == "python" or own_law


class KernelInputs(NamedTuple):
    """The five arguments of :func:`auvsmc.sim.kernel.closed_loop`, in its order."""

    law: LawInputs
    plant: PlantInputs
    times: TimeInputs
    limits: LimitInputs
    out: Outputs


def kernel_inputs(
    scenario: Scenario,
    controller: SlidingModeController,
    sequence: np.random.SeedSequence,
    workspace: Workspace | None = None,
) -> KernelInputs:
    """The kernel's inputs for one run: the controller, the packed scenario, the noise drawn
    from ``sequence`` and the output arrays (of ``workspace`` if given)."""
    p = scenario.packed
    state0 = np.asarray(controller.initial_state(), dtype=np.float64)
    n_state = state0.shape[0]
    if n_state != len(controller.state_names) or n_state > N_STATE:
        raise ValueError(
            f"{type(controller).__name__}: initial_state() must have one entry per state name "
            f"and at most {N_STATE}, got {n_state} for {controller.state_names}"
        )
    law = LawInputs(
        LAW_NONE if controller.law_id is None else int(controller.law_id),
        controller.padded_parameters(),
        state0,
        int(controller.adaptation_mode),
        np.asarray(controller.lam, dtype=np.float64),
    )
    times = TimeInputs(p.table, p.ref_table, measurement_noise(p, sequence), p.ts, p.n_sub)
    limits = kernel_limits(p)
    out = (workspace or Workspace()).get(p.n_samples, n_state)
    return KernelInputs(law, PlantInputs(p.coef_nominal, p.u, p.x0), times, limits, out)


def kernel_limits(p: PackedScenario) -> LimitInputs:
    """The rudders' actuator model and the stop criteria of a packed scenario."""
    return LimitInputs(
        p.delta_max,
        p.rate_max,
        p.singular_tol,
        p.divergence_bound,
        p.time_constant,
        p.delay,
        p.dead_band,
        p.quantum,
    )


def _assemble_result(
    scenario: Scenario,
    controller: SlidingModeController,
    sequence: np.random.SeedSequence,
    inputs: KernelInputs,
    code: int,
    last: int,
    use_python: bool,
) -> SimulationResult:
    """The :class:`SimulationResult` of a finished kernel run: signals, status and message."""
    p = scenario.packed
    out, noise = inputs.out, inputs.times.noise
    m = last + 1
    t: NDArray[np.float64] = (np.arange(m) * p.ts).astype(np.float64)
    signals: dict[str, NDArray[np.float64]] = {"t": t}
    for i, name in enumerate(STATE_NAMES):
        signals[name] = out.x[:m, i]
    _, _, psi_m, y_m = _measure(out.x[:m].T, noise[:m].T)
    signals["y_m"] = y_m
    signals["psi_m"] = psi_m
    signals["y_d"] = p.ref_grid[:m, 0]
    signals["psi_d"] = p.ref_grid[:m, 3]
    signals["e_y"] = signals["y"] - signals["y_d"]
    signals["e_psi"] = signals["psi"] - signals["psi_d"]
    signals["s_1"] = out.s[:m, 0]
    signals["s_2"] = out.s[:m, 1]
    signals["delta_s"] = out.delta[:m, 0]
    signals["delta_b"] = out.delta[:m, 1]
    for i, name in enumerate(controller.state_names):
        signals[name] = out.state[:m, i]
    signals["d_v"] = out.d[:m, 0]
    signals["d_r"] = out.d[:m, 1]
    # The rudders as actuators (SPEC §9), after the signals of SPEC §5. The kernel writes the
    # positions only when they can differ from the rudders, the flags only when a limit exists.
    rudders = scenario.rudders
    positions = out.delta if rudders.ideal else out.delta_act
    limited = not rudders.ideal or min(*rudders.max_angle, *rudders.max_rate) < math.inf
    saturated = out.saturated if limited else np.zeros((m, 2))
    signals["delta_s_act"] = positions[:m, 0]
    signals["delta_b_act"] = positions[:m, 1]
    signals["saturated_s"] = saturated[:m, 0]
    signals["saturated_b"] = saturated[:m, 1]
    status, failure_time, failure_state, message = _outcome(
        controller.display_name, p, code, last, out.x, signals
    )
    if limited:
        message += _saturation_note(saturated[:m])
    return SimulationResult(
        signals=signals,
        status=status,
        message=message,
        scenario=scenario,
        controller=controller,
        seed=_entropy(sequence),
        spawn_key=tuple(sequence.spawn_key),
        engine="python" if use_python else "compiled",
        failure_time=failure_time,
        failure_state=failure_state,
    )


def _outcome(
    label: str,
    p: PackedScenario,
    code: int,
    last: int,
    x: NDArray[np.float64],
    signals: dict[str, NDArray[np.float64]],
) -> tuple[str, float | None, dict[str, float] | None, str]:
    """``(status, failure_time, failure_state, message)`` of the kernel's status ``code``.

    ``x`` is the kernel's state array (its row ``last + 1`` holds a diverged state); ``t`` and
    ``psi_m`` are read from ``signals``.
    """
    t, psi_m = signals["t"], signals["psi_m"]
    if code == STATUS_OK:
        return "ok", None, None, f"{label}: reached t = {t[-1]:g}"
    if code == STATUS_DIVERGED:
        failure_time = float((last + 1) * p.ts)
        state = {name: float(x[last + 1, i]) for i, name in enumerate(STATE_NAMES)}
        return (
            "diverged",
            failure_time,
            state,
            f"{label}: diverged at t = {failure_time:g}: state not finite or beyond "
            f"{p.divergence_bound:g}; state {_listing(state)}; samples up to t = {t[-1]:g} kept",
        )
    failure_time = float(t[-1])
    state = {name: float(x[last, i]) for i, name in enumerate(STATE_NAMES)}
    if not math.isfinite(float(psi_m[-1])):
        # cos of a non-finite measured heading is NaN, which the |cos| check catches: the
        # measurement (state plus noise) diverged, B_n is not the problem.
        return (
            "diverged",
            failure_time,
            state,
            f"{label}: diverged at t = {failure_time:g}: measured heading psi_m = "
            f"{float(psi_m[-1])} is not finite; state {_listing(state)}; samples up to "
            f"t = {t[-1]:g} kept",
        )
    if code == STATUS_SINGULAR_COS:
        # The code says which check fired; the value is shown for the reader.
        cos_psi = abs(math.cos(float(psi_m[-1])))
        reason = (
            f"|cos psi_m| = {cos_psi:.6g} < {p.singular_tol:g} at psi_m = {float(psi_m[-1]):.6g}"
        )
    else:
        reason = (
            f"cos psi_m changed sign since t = {failure_time - p.ts:g} (psi_m "
            f"{float(psi_m[-2]):.6g} -> {float(psi_m[-1]):.6g} crossed +-pi/2)"
        )
    return (
        "singular",
        failure_time,
        state,
        f"{label}: singular at t = {failure_time:g}: {reason}, so B_n (eq. 18) cannot be "
        f"inverted; state {_listing(state)}",
    )


#: A run whose rudders sit at a limit for more than this share of its samples says so.
SATURATED_MOST = 0.5


def _saturation_note(saturated: NDArray[np.float64]) -> str:
    """The message's warning when a rudder sits at a limit for most of the run (else empty)."""
    if saturated.shape[0] == 0:
        return ""
    share = saturated.mean(axis=0)
    rudders = [
        f"{name} {100 * value:.0f} %"
        for name, value in zip(("delta_s", "delta_b"), share, strict=True)
        if value > SATURATED_MOST
    ]
    if not rudders:
        return ""
    return (
        f"; warning: rudders at a limit (saturation or rate) for most of the run "
        f"({', '.join(rudders)} of the samples): the vehicle follows the limits, not the law"
    )


def _listing(state: dict[str, float]) -> str:
    return ", ".join(f"{k}={v:.4g}" for k, v in state.items())


def _entropy(sequence: np.random.SeedSequence) -> int | None:
    entropy = sequence.entropy
    return int(entropy) if isinstance(entropy, int | np.integer) else None
