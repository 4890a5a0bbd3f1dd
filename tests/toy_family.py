"""A toy vehicle family: what a new family must provide, in one module and one registration.

The first-order Nomoto heading model ``r' = (K delta - r) / T``, ``psi' = r``, with the
cross-track drift ``y' = U sin psi`` at a constant speed ``U``: three states, one rudder
``delta``, one tracked output ``psi`` and one sliding surface ``s = (r - r_d) + lam (psi_m -
psi_d)``. The controller inverts the nominal model: ``delta = (T (r_d' - lam (r - r_d) + R) +
r) / K`` makes ``s' = R(s)`` on the exact plant, for any built-in reaching law ``R`` (run on
the law's first channel, with the second surface held at 0).

The module provides (docs/development.md lists it):

1. a :class:`~auvsmc.model.spec.ModelSpec` (names, units, labels, checks);
2. a scenario class (a pydantic model) whose fields are the family's file keys;
3. a compiled kernel over named tuples (no function with more than 8 parameters);
4. ``run(request) -> SimulationResult``: packing, kernel, result assembly by the spec;
5. an :class:`~auvsmc.sim.families.Episode` for the Gymnasium environment;
6. the one registration, :func:`auvsmc.sim.families.register_family`.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from auvsmc._jit import interpreted, jit, jit_inline
from auvsmc.control.controllers import SlidingModeController
from auvsmc.control.laws import LAW_NONE, law_terms
from auvsmc.model.spec import ModelSpec
from auvsmc.sim.families import Episode, Family, RunRequest, register_family
from auvsmc.sim.kernel import params_tuple
from auvsmc.sim.result import SimulationResult

TOY_SPEC = ModelSpec(
    family="toy-heading",
    title="first-order Nomoto heading model with one rudder (a test family)",
    states=("r", "psi", "y"),
    inputs=("delta",),
    input_keys=("rudder",),
    outputs=("psi",),
    surfaces=("s",),
    disturbances=(),
    units={"t": "s", "r": "rad/s", "psi": "rad", "y": "m", "s": "rad/s", "delta": "rad"},
    labels={"psi": "ψ (rad)", "delta": "δ (rad)", "s": "s (rad/s)"},
    symbols={"psi": "ψ", "delta": "δ"},
    time_label="t (s)",
    divergence_bound=1e6,
    singular_checks=(),
)

STATUS_OK, STATUS_DIVERGED = 0, 2


class ToyScenario(BaseModel):
    """The toy family's test condition: plant, reference ``psi_d = A sin(w t)``, noise."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    gain: float = Field(0.5, gt=0, description="Nomoto gain K (1/s)")
    time_constant: float = Field(2.0, gt=0, description="Nomoto time constant T (s)")
    speed: float = Field(1.0, gt=0, description="forward speed U (m/s)")
    amplitude: float = Field(0.5, ge=0, description="reference amplitude A (rad)")
    frequency: float = Field(0.5, ge=0, description="reference frequency w (rad/s)")
    psi0: float = Field(0.0, description="initial heading (rad)")
    noise_psi: float = Field(0.0, ge=0, description="std of the heading noise (rad)")
    max_angle: float = Field(math.inf, gt=0, description="rudder limit (rad)")
    ts: float = Field(0.01, gt=0, description="sample time (s)")
    duration: float = Field(20.0, gt=0, description="duration (s)")
    n_sub: int = Field(2, ge=1, description="RK4 steps per sample")

    @property
    def n_steps(self) -> int:
        return round(self.duration / self.ts)

    @property
    def n_samples(self) -> int:
        return self.n_steps + 1


class ToyLaw(NamedTuple):
    law: int
    params: NDArray[np.float64]
    state0: NDArray[np.float64]
    lam: float


class ToyPlant(NamedTuple):
    gain: float
    time_constant: float
    speed: float
    psi0: float
    max_angle: float
    bound: float


class ToyTimes(NamedTuple):
    #: psi_d, r_d, r_d' at every t_k.
    ref: NDArray[np.float64]
    noise: NDArray[np.float64]
    ts: float
    n_sub: int


class ToyOutputs(NamedTuple):
    x: NDArray[np.float64]
    s: NDArray[np.float64]
    delta: NDArray[np.float64]
    saturated: NDArray[np.float64]
    state: NDArray[np.float64]


@jit_inline
def toy_derivative(
    x: tuple[float, float, float], delta: float, plant: ToyPlant
) -> tuple[float, float, float]:
    """``(r', psi', y')`` of the Nomoto model."""
    r, psi, _ = x
    return ((plant.gain * delta - r) / plant.time_constant, r, plant.speed * math.sin(psi))


@jit_inline
def _rk4(
    x: tuple[float, float, float], delta: float, plant: ToyPlant, h: float
) -> tuple[float, float, float]:
    k1 = toy_derivative(x, delta, plant)
    x2 = (x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1], x[2] + 0.5 * h * k1[2])
    k2 = toy_derivative(x2, delta, plant)
    x3 = (x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1], x[2] + 0.5 * h * k2[2])
    k3 = toy_derivative(x3, delta, plant)
    x4 = (x[0] + h * k3[0], x[1] + h * k3[1], x[2] + h * k3[2])
    k4 = toy_derivative(x4, delta, plant)
    return (
        x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        x[2] + h / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
    )


@jit_inline
def toy_control(
    law: ToyLaw, plant: ToyPlant, r: float, psi_m: float, ref: NDArray[np.float64], c0: float
) -> tuple[float, float, float]:
    """``(s, delta_c, c0')``: the surface, the inverted nominal model and the law's rate."""
    p = params_tuple(law.params)
    psi_d, r_d, r_d_dot = ref[0], ref[1], ref[2]
    s = (r - r_d) + law.lam * (psi_m - psi_d)
    reach, _, rate0, _ = law_terms(law.law, s, 0.0, c0, 0.0, p)
    delta = (plant.time_constant * (r_d_dot - law.lam * (r - r_d) + reach) + r) / plant.gain
    return s, delta, rate0


@jit
def toy_loop(law: ToyLaw, plant: ToyPlant, times: ToyTimes, out: ToyOutputs) -> tuple[int, int]:
    """The toy family's closed loop: sample, control, saturate, hold, RK4."""
    n = out.x.shape[0]
    n_state = law.state0.shape[0]
    c0 = law.state0[0] if n_state > 0 else 0.0
    x = (0.0, plant.psi0, 0.0)
    h = times.ts / times.n_sub
    for k in range(n):
        out.x[k, 0], out.x[k, 1], out.x[k, 2] = x
        if n_state > 0:
            out.state[k, 0] = c0
        s, cmd, rate0 = toy_control(law, plant, x[0], x[1] + times.noise[k], times.ref[k], c0)
        delta = max(-plant.max_angle, min(plant.max_angle, cmd))
        out.s[k, 0] = s
        out.delta[k, 0] = delta
        out.saturated[k, 0] = 1.0 if delta != cmd else 0.0
        if k == n - 1:
            break
        c0 += times.ts * rate0
        for _ in range(times.n_sub):
            x = _rk4(x, delta, plant, h)
        if not (abs(x[0]) <= plant.bound and abs(x[1]) <= plant.bound and abs(c0) <= plant.bound):
            return STATUS_DIVERGED, k
    return STATUS_OK, n - 1


def _reference(sc: ToyScenario) -> NDArray[np.float64]:
    t = np.arange(sc.n_samples) * sc.ts
    a, w = sc.amplitude, sc.frequency
    return np.column_stack([a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)])


def _noise(sc: ToyScenario, sequence: np.random.SeedSequence) -> NDArray[np.float64]:
    if sc.noise_psi == 0.0:
        return np.zeros(sc.n_samples)
    return sc.noise_psi * np.random.default_rng(sequence).standard_normal(sc.n_samples)


def _law(ctrl: SlidingModeController) -> ToyLaw:
    law = LAW_NONE if ctrl.law_id is None else int(ctrl.law_id)
    state0 = np.asarray(ctrl.initial_state(), dtype=np.float64)[:1]
    return ToyLaw(law, ctrl.padded_parameters(), state0, float(ctrl.lam[0]))


def run_toy(request: RunRequest) -> SimulationResult:
    """One simulation of the toy family, its signals named by :data:`TOY_SPEC`."""
    sc, ctrl, sequence, _, use_python = request
    law = _law(ctrl)
    plant = ToyPlant(
        sc.gain, sc.time_constant, sc.speed, sc.psi0, sc.max_angle, TOY_SPEC.divergence_bound
    )
    ref, noise = _reference(sc), _noise(sc, sequence)
    # One surface: a law's state on its first channel only (e.g. K̂1, w1) is the toy's.
    n, n_state = sc.n_samples, min(law.state0.shape[0], 1)
    out = ToyOutputs(
        np.empty((n, 3)), np.empty((n, 1)), np.empty((n, 1)), np.empty((n, 1)),
        np.empty((n, n_state)),
    )  # fmt: skip
    kernel = interpreted(toy_loop) if use_python else toy_loop
    code, last = kernel(law, plant, ToyTimes(ref, noise, sc.ts, sc.n_sub), out)
    m = int(last) + 1
    spec = TOY_SPEC
    signals: dict[str, NDArray[np.float64]] = {"t": np.arange(m) * sc.ts}
    for i, name in enumerate(spec.states):
        signals[name] = out.x[:m, i]
    signals[spec.measured("psi")] = out.x[:m, 1] + noise[:m]
    signals[spec.desired("psi")] = ref[:m, 0]
    signals[spec.error("psi")] = signals["psi"] - signals[spec.desired("psi")]
    signals["s"] = out.s[:m, 0]
    signals["delta"] = out.delta[:m, 0]
    for i, name in enumerate(ctrl.state_names[:n_state]):
        signals[name] = out.state[:m, i]
    signals[spec.position("delta")] = out.delta[:m, 0]
    signals[spec.saturated("delta")] = out.saturated[:m, 0]
    status = "ok" if code == STATUS_OK else "diverged"
    end = float(signals["t"][-1])
    return SimulationResult(
        signals=signals,
        status=status,
        message=f"{ctrl.display_name}: {status} at t = {end:g}",
        scenario=sc,
        controller=ctrl,
        seed=int(sequence.entropy) if isinstance(sequence.entropy, int) else None,
        engine="python" if use_python else "compiled",
        failure_time=None if status == "ok" else (m) * sc.ts,
        spec=spec,
    )


class ToyEpisode(Episode):
    """The toy plant stepped one sample per call (the environment's view)."""

    def __init__(self, sc: ToyScenario, sequence: np.random.SeedSequence) -> None:
        self.sc, self.ref, self.noise = sc, _reference(sc), _noise(sc, sequence)
        self.plant = ToyPlant(
            sc.gain, sc.time_constant, sc.speed, sc.psi0, sc.max_angle, TOY_SPEC.divergence_bound
        )
        self.state = np.array([0.0, sc.psi0, 0.0])
        self.rudders = np.zeros(1)
        self.k = 0

    def step(self, command: NDArray[np.float64]) -> None:
        delta = max(-self.sc.max_angle, min(self.sc.max_angle, float(command[0])))
        x: Any = tuple(self.state)
        for _ in range(self.sc.n_sub):
            x = _rk4(x, delta, self.plant, self.sc.ts / self.sc.n_sub)
        self.state[:] = x
        self.rudders[0] = delta
        self.k += 1

    def observe(self, lam: tuple[float, ...]) -> NDArray[np.float64]:
        r, psi, y = self.state
        psi_m = psi + self.noise[self.k]
        psi_d, r_d, _ = self.ref[self.k]
        return np.array([psi_m - psi_d, (r - r_d) + lam[0] * (psi_m - psi_d), r, psi_m, y])

    def reference(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.ref[self.k])

    @property
    def done(self) -> bool:
        return self.k >= self.sc.n_steps


TOY_FAMILY = register_family(
    Family(
        spec=TOY_SPEC,
        scenario_type=ToyScenario,
        run=run_toy,
        episode=ToyEpisode,
    )
)
