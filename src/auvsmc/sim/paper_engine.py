"""The paper's vehicle family as an engine: packing a scenario into the kernel's inputs,
running :func:`auvsmc.sim.kernel.closed_loop` and assembling the result (SPEC §4-§5, §9).

Everything here follows the paper family's spec (:data:`auvsmc.model.plant.PAPER_SPEC`): the
signals of a run are named by it, and the kernel's arrays are sized by it. The family registers
itself in :mod:`auvsmc.sim.paper_family`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import interpreted
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import LAW_NONE, N_STATE
from auvsmc.errors import InputError
from auvsmc.model.plant import PAPER_SPEC, STATE_NAMES
from auvsmc.model.scenario import PackedScenario, Scenario
from auvsmc.model.units import spec_view
from auvsmc.sim.families import RunRequest, SeedLike, seed_sequence
from auvsmc.sim.kernel import (
    STATUS_DIVERGED,
    STATUS_OK,
    STATUS_SINGULAR_COS,
    LawInputs,
    LimitInputs,
    NominalInputs,
    Outputs,
    TimeInputs,
    closed_loop,
    measure,
)
from auvsmc.sim.result import SimulationResult
from auvsmc.sim.workspace import Workspace

__all__ = [
    "PackedRun",
    "StopRecord",
    "fill_measurement_noise",
    "kernel_limits",
    "measurement_noise",
    "pack_run",
    "run_outcome",
    "run_paper",
    "sampling_warnings",
    "saturation_note",
]

# The measurement model of the loop, run by numpy on whole signals (the same additions, so the
# same bits as inside the kernel).
_measure = interpreted(measure)


def measurement_noise(packed: PackedScenario, seed: SeedLike) -> NDArray[np.float64]:
    """Noise samples on ``[v, r, psi, x_n, y]`` at every ``t_k``, shape (N+1, 5) (F-ordered).

    Channel i draws from its own child ``SeedSequence`` (spawn order: v, r, psi, x_n, y), so
    adding noise on one channel never changes another channel's samples.
    """
    # One contiguous row per channel (drawn and scaled in place), returned transposed.
    noise = np.zeros((5, packed.n_samples))
    fill_measurement_noise(packed, seed, noise)
    return noise.T


def fill_measurement_noise(
    packed: PackedScenario, seed: SeedLike, out: NDArray[np.float64]
) -> None:
    """:func:`measurement_noise` into ``out``, shape (5, N+1), zeros on entry (a lane's rows
    of the lane engine's noise array)."""
    if not packed.noise_std.any():
        return
    parent = seed_sequence(seed)
    for i, std in enumerate(packed.noise_std):
        if std > 0.0:
            # The child of spawn index i, built directly: spawn() would depend on how many
            # children the caller's SeedSequence had already given.
            child = np.random.SeedSequence(
                parent.entropy, spawn_key=(*parent.spawn_key, i), pool_size=parent.pool_size
            )
            np.random.default_rng(child).standard_normal(packed.n_samples, out=out[i])
            out[i] *= std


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


class PackedRun(NamedTuple):
    """The five arguments of :func:`auvsmc.sim.kernel.closed_loop`, in its order."""

    law: LawInputs
    plant: NominalInputs
    times: TimeInputs
    limits: LimitInputs
    out: Outputs


def pack_run(
    scenario: Scenario,
    controller: SlidingModeController,
    sequence: np.random.SeedSequence,
    workspace: Workspace | None = None,
) -> PackedRun:
    """The kernel's inputs for one run: the controller, the packed scenario, the noise drawn
    from ``sequence`` and the output arrays (of ``workspace`` if given)."""
    p = scenario.packed
    state0 = np.asarray(controller.initial_state(), dtype=np.float64)
    n_state = state0.shape[0]
    if n_state != len(controller.state_names) or n_state > N_STATE:
        raise InputError(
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
    out = (workspace or Workspace()).get(("paper", p.n_samples, n_state), _outputs(p, n_state))
    return PackedRun(
        law, NominalInputs(p.coef_nominal, p.x0, p.drag, p.thruster_fold), times, limits, out
    )


def _outputs(p: PackedScenario, n_state: int) -> Callable[[], Outputs]:
    def make() -> Outputs:
        n, n_in = p.n_samples, len(PAPER_SPEC.inputs)
        return Outputs(
            np.empty((n, len(STATE_NAMES))),
            np.empty((n, len(PAPER_SPEC.surfaces))),
            np.empty((n, n_in)),
            np.empty((n, n_state)),
            np.empty((n, len(PAPER_SPEC.disturbances))),
            np.empty((n, n_in)),
            np.empty((n, n_in)),
            np.empty((n, n_in)),
        )

    return make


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
    inputs: PackedRun,
    code: int,
    last: int,
    use_python: bool,
) -> SimulationResult:
    """The :class:`SimulationResult` of a finished kernel run: signals, status and message."""
    p = scenario.packed
    out, noise = inputs.out, inputs.times.noise
    m = last + 1
    t: NDArray[np.float64] = (np.arange(m) * p.ts).astype(np.float64)
    spec = PAPER_SPEC
    signals: dict[str, NDArray[np.float64]] = {"t": t}
    for i, name in enumerate(spec.states):
        signals[name] = out.x[:m, i]
    measured = _measure(out.x[:m].T, noise[:m].T)
    for output in spec.outputs:
        signals[spec.measured(output)] = getattr(measured, output)
    # ref_grid holds each output's desired value and its two derivatives.
    for j, output in enumerate(spec.outputs):
        signals[spec.desired(output)] = p.ref_grid[:m, 3 * j]
    for output in spec.outputs:
        signals[spec.error(output)] = signals[output] - signals[spec.desired(output)]
    for i, name in enumerate(spec.surfaces):
        signals[name] = out.s[:m, i]
    for i, name in enumerate(spec.inputs):
        signals[name] = out.held[:m, i]
    for i, name in enumerate(controller.state_names):
        signals[name] = out.state[:m, i]
    for i, name in enumerate(spec.disturbances):
        signals[name] = out.d[:m, i]
    # The rudders as actuators (SPEC §9), after the signals of SPEC §5. The kernel writes the
    # positions only when they can differ from the rudders, the flags only when a limit exists.
    rudders = scenario.rudders
    positions = out.held if rudders.ideal else out.delta_act
    limited = not rudders.ideal or min(*rudders.max_angle, *rudders.max_rate) < math.inf
    saturated = out.saturated if limited else np.zeros((m, len(spec.inputs)))
    for i, name in enumerate(spec.inputs):
        signals[spec.position(name)] = positions[:m, i]
    for i, name in enumerate(spec.inputs):
        signals[spec.saturated(name)] = saturated[:m, i]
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
        spec=spec_view(PAPER_SPEC, scenario.vehicle),  # SPEC §10b-c: the scenario's units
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

    ``x`` is the kernel's state array (its row ``last + 1`` holds a diverged state); ``psi_m``
    is read from ``signals``.
    """
    psi_m = signals[PAPER_SPEC.measured("psi")]
    return run_outcome(
        label,
        p,
        StopRecord(
            code,
            last,
            x[last],
            x[last + 1] if code == STATUS_DIVERGED else x[last],
            float(psi_m[-1]),
            float(psi_m[-2]) if len(psi_m) > 1 else math.nan,
        ),
    )


class StopRecord(NamedTuple):
    """How a run ended, as its message needs it (the scalar kernel's arrays or a lane's)."""

    #: The kernel's stop code.
    code: int
    #: Index of the last complete sample.
    last: int
    #: The state ``[v, r, psi, x_n, y]`` at the last sample.
    x_last: NDArray[np.float64]
    #: The diverged state after it (:data:`~auvsmc.sim.kernel.STATUS_DIVERGED`; else unused).
    x_diverged: NDArray[np.float64]
    #: The measured heading at the last sample and at the one before.
    psi_m_last: float
    psi_m_before: float


def run_outcome(
    label: str, p: PackedScenario, stop: StopRecord
) -> tuple[str, float | None, dict[str, float] | None, str]:
    """``(status, failure_time, failure_state, message)`` of a run's :class:`StopRecord`."""
    code, last = stop.code, stop.last
    t_last = float(last * p.ts)  # the result's t[-1], np.arange(m) * ts
    if code == STATUS_OK:
        return "ok", None, None, f"{label}: reached t = {t_last:g}"
    if code == STATUS_DIVERGED:
        failure_time = float((last + 1) * p.ts)
        state = {name: float(stop.x_diverged[i]) for i, name in enumerate(STATE_NAMES)}
        return (
            "diverged",
            failure_time,
            state,
            f"{label}: diverged at t = {failure_time:g}: state not finite or beyond "
            f"{p.divergence_bound:g}; state {_listing(state)}; samples up to t = {t_last:g} "
            "kept",
        )
    failure_time = t_last
    state = {name: float(stop.x_last[i]) for i, name in enumerate(STATE_NAMES)}
    psi_m = stop.psi_m_last
    if not math.isfinite(psi_m):
        # cos of a non-finite measured heading is NaN, which the |cos| check catches: the
        # measurement (state plus noise) diverged, B_n is not the problem.
        return (
            "diverged",
            failure_time,
            state,
            f"{label}: diverged at t = {failure_time:g}: measured heading psi_m = "
            f"{psi_m} is not finite; state {_listing(state)}; samples up to "
            f"t = {t_last:g} kept",
        )
    if code == STATUS_SINGULAR_COS:
        # The code says which check fired; the value is shown for the reader.
        cos_psi = abs(math.cos(psi_m))
        reason = f"|cos psi_m| = {cos_psi:.6g} < {p.singular_tol:g} at psi_m = {psi_m:.6g}"
    else:
        reason = (
            f"cos psi_m changed sign since t = {failure_time - p.ts:g} (psi_m "
            f"{stop.psi_m_before:.6g} -> {psi_m:.6g} crossed +-pi/2)"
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
    return saturation_note(saturated.mean(axis=0))


def saturation_note(share: NDArray[np.float64]) -> str:
    """:func:`_saturation_note` of each rudder's share of samples at a limit."""
    rudders = [
        f"{name} {100 * value:.0f} %"
        for name, value in zip(PAPER_SPEC.inputs, share, strict=True)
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


def run_paper(request: RunRequest) -> SimulationResult:
    """One simulation of the paper family: pack, run the kernel, assemble the result."""
    scenario, ctrl, sequence, workspace, use_python = request
    inputs = pack_run(scenario, ctrl, sequence, workspace)
    kernel = _python_kernel(ctrl) if use_python else closed_loop
    code, last = kernel(*inputs)
    return _assemble_result(scenario, ctrl, sequence, inputs, int(code), int(last), use_python)


def sampling_warnings(scenario: Scenario) -> list[str]:
    """The rudder model's doubts about the scenario's sampling (SPEC §9)."""
    return list(scenario.rudders.sampling_warnings(scenario.ts, scenario.n_sub))


def _entropy(sequence: np.random.SeedSequence) -> int | None:
    entropy = sequence.entropy
    return int(entropy) if isinstance(entropy, int | np.integer) else None
