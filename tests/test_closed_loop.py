"""The closed loop (SPEC §2-§5): S' = R(S), the paper's scenario, noise, disturbance, failures,
the compiled and interpreted paths, and input validation."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from tests.closed_forms import blc_sliding

from auvsmc import (
    AdaptiveSMC,
    BoundaryLayerSMC,
    ChannelNoise,
    InitialState,
    Noise,
    OceanCurrent,
    ParameterVariation,
    Reference,
    RudderLimits,
    SamplingWarning,
    Scenario,
    SineDisturbance,
    SlidingModeController,
    SmoothRampTerm,
    SmoothStepTerm,
    StepDisturbance,
    controller,
    paper_scenario,
    plant_coefficients,
    simulate,
)
from auvsmc.model.coefficients import HYDRODYNAMIC_NAMES, TABLE1
from auvsmc.sim.engine import measurement_noise

U = 3.0
LAM = 5.0
BUILTIN = ["asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"]


def nominal(ts: float, duration: float, **fields) -> Scenario:
    """Exact nominal plant: no variation, no disturbance, no noise."""
    return Scenario(variation=None, disturbances=(), noise=None, ts=ts, duration=duration, **fields)


def sliding(res) -> np.ndarray:
    return np.vstack([res.s_1, res.s_2])


# --- S' = R(S) on the exact nominal plant ----------------------------------------------------


def _asmc_ode_error(ctrl: AdaptiveSMC, ts: float, duration: float = 1.0) -> float:
    res = simulate(nominal(ts, duration), ctrl)
    assert res.status == "ok"
    eps, omega = ctrl.eps, ctrl.omega
    alpha, beta = ctrl.alpha, ctrl.beta

    def rhs(t: float, z: np.ndarray) -> list[float]:
        # Written from eqs. (26), (28), (29) (independent of the law kernels).
        s, k = z[:2], z[2:]
        n = [math.hypot(s[0], s[1])] * 2 if ctrl.norm == "euclidean" else [abs(s[0]), abs(s[1])]
        den = [beta[i] + math.exp(-alpha[i] * n[i]) for i in range(2)]
        return [
            *(-k[i] * (s[i] + eps) / den[i] for i in range(2)),
            *(omega * (s[i] + eps) ** 2 / den[i] for i in range(2)),
        ]

    # The controller's law agrees with the hand-written right-hand side.
    z = np.array([0.3, -1.0, 0.5, 2.0])
    np.testing.assert_allclose(ctrl.reach((0.3, -1.0), (0.5, 2.0)), rhs(0.0, z)[:2], rtol=1e-13)
    np.testing.assert_allclose(ctrl.rate((0.3, -1.0), (0.5, 2.0)), rhs(0.0, z)[2:], rtol=1e-13)

    z0 = [res.s_1[0], res.s_2[0], res.k_hat_1[0], res.k_hat_2[0]]
    assert z0[2:] == list(ctrl.k_hat0)
    sol = solve_ivp(rhs, (0.0, duration), z0, t_eval=res.t, rtol=1e-10, atol=1e-12)
    assert sol.success
    # Error relative to the signal's scale (|S| up to 3.6, Khat up to about 6 here).
    err_s = np.max(np.abs(sliding(res) - sol.y[:2])) / max(1.0, np.max(np.abs(sol.y[:2])))
    k_hat = np.vstack([res.k_hat_1, res.k_hat_2])
    err_k = np.max(np.abs(k_hat - sol.y[2:])) / max(1.0, np.max(np.abs(sol.y[2:])))
    return max(err_s, err_k)


@pytest.mark.parametrize(
    "ctrl",
    [
        AdaptiveSMC(),
        AdaptiveSMC(norm="channel"),
        AdaptiveSMC(k_hat0=(1.0, 2.0)),
        AdaptiveSMC(adaptation="continuous"),
    ],
    ids=["euclidean", "channel", "k_hat0", "continuous"],
)
def test_asmc_sliding_dynamics_follow_reaching_law(ctrl: AdaptiveSMC) -> None:
    fine = _asmc_ode_error(ctrl, 1e-4)
    coarse = _asmc_ode_error(ctrl, 1e-3)
    # The zero-order hold leaves an O(Ts) error.
    assert fine < 5e-3
    assert coarse < 5e-2
    assert coarse / fine > 5.0


@pytest.mark.parametrize(("k", "phi"), [((8.0, 8.0), 0.1), ((3.0, 12.0), 0.5)])
def test_blc_sliding_dynamics_closed_form(k: tuple[float, float], phi: float) -> None:
    errors = []
    for ts in (1e-3, 1e-4):
        res = simulate(nominal(ts, 1.0), BoundaryLayerSMC(k=k, phi=phi))
        assert res.status == "ok"
        expected = np.vstack(
            [
                blc_sliding(res.t, res.s_1[0], k[0], phi),
                blc_sliding(res.t, res.s_2[0], k[1], phi),
            ]
        )
        errors.append(np.max(np.abs(sliding(res) - expected)))
    coarse, fine = errors
    assert fine < 2e-3
    assert coarse / fine > 5.0


def test_blc_inside_layer_decays_exponentially() -> None:
    # Start inside the layer: s1(0) = y_dot - y_d' + lam e1 = (3 sin psi0) - 2 + 5 (y0 - 0).
    psi0 = 0.0
    y0 = 0.41  # s1(0) = -2 + 2.05 = 0.05
    sc = nominal(1e-4, 0.5, initial_state=InitialState(psi=psi0, y=y0, r=1.0))
    res = simulate(sc, controller("blc"))
    assert res.s_1[0] == pytest.approx(0.05, abs=1e-12)
    assert res.s_2[0] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(res.s_1, 0.05 * np.exp(-80.0 * res.t), rtol=0, atol=2e-4)
    # s2 starts on the surface and stays within the O(Ts) drift of the zero-order hold.
    assert np.max(np.abs(res.s_2)) < 2e-4


@pytest.mark.parametrize("name", ["bartoszewicz-1", "bartoszewicz-2"])
def test_bartoszewicz_sliding_dynamics_before_reaching(name: str) -> None:
    ctrl = controller(name)
    k1, k2, s0 = ctrl.k1[0], ctrl.k2[0], ctrl.s0[0]

    def rhs(t: float, s: np.ndarray) -> list[float]:
        return [-k1 * s0 / (s0 + abs(s[0])) * s[0] - k2 * math.copysign(1.0, s[0])]

    def hit_zero(t: float, s: np.ndarray) -> float:
        return s[0]

    hit_zero.terminal = True  # type: ignore[attr-defined]
    duration = 3.0
    errors = []
    for ts in (1e-3, 1e-4):
        res = simulate(nominal(ts, duration), ctrl)
        assert res.status == "ok"
        worst = 0.0
        for s_sim in (res.s_1, res.s_2):
            sol = solve_ivp(
                rhs,
                (0.0, duration),
                [s_sim[0]],
                events=hit_zero,
                dense_output=True,
                rtol=1e-10,
                atol=1e-12,
            )
            t_reach = sol.t_events[0][0]
            assert t_reach < duration - 0.1
            before = res.t < t_reach - 0.01  # the sign term is discontinuous at s = 0
            worst = max(worst, np.max(np.abs(s_sim[before] - sol.sol(res.t[before])[0])))
            # After the first sign change: quasi-sliding band |s| <= (k1 s0 + k2) Ts.
            first = np.flatnonzero(np.sign(s_sim) != np.sign(s_sim[0]))[0]
            assert abs(res.t[first] - t_reach) < 20 * ts
            assert np.max(np.abs(s_sim[first:])) <= (k1 * s0 + k2) * ts
        errors.append(worst)
    coarse, fine = errors
    assert fine < 2e-3
    assert coarse / fine > 5.0


# --- the proposed controller on the paper's scenario -----------------------------------------


def test_asmc_settles_at_minus_eps() -> None:
    res = simulate(
        paper_scenario(noise=False, disturbance=False, variation=False), controller("asmc")
    )
    assert res.status == "ok"
    tail = res.t >= 18.0 - 1e-9
    # S -> -eps (not 0): the equilibrium of S' = R(S).
    for s in (res.s_1, res.s_2):
        assert abs(s[-1] + 0.05) < 0.01
        assert np.all(np.abs(s[tail] + 0.05) < 0.015)
    # Errors -> -eps / lam = -0.01.
    np.testing.assert_allclose(res.e_y[tail], -0.01, rtol=0, atol=2e-3)
    np.testing.assert_allclose(res.e_psi[tail], -0.01, rtol=0, atol=2e-3)
    # ... and they are clearly away from 0 (the offset is real).
    assert np.all(res.e_y[tail] < -0.005)
    assert np.all(res.e_psi[tail] < -0.005)


def test_asmc_gain_never_decreases_in_full_paper_scenario() -> None:
    res = simulate(paper_scenario(), controller("asmc"), seed=2024)
    assert res.status == "ok"
    assert len(res) == 20001
    assert res.k_hat_1[0] == 0.0 and res.k_hat_2[0] == 0.0  # Khat(0) = 0 [choice]
    assert np.all(np.diff(res.k_hat_1) >= 0.0)
    assert np.all(np.diff(res.k_hat_2) >= 0.0)
    assert res.k_hat_1[-1] > 0.0 and res.k_hat_2[-1] > 0.0


def test_asmc_euler_adaptation_uses_khat_k_then_updates() -> None:
    # Khat_{k+1} = Khat_k + Ts * omega (s_k + eps)^2 / (beta + exp(-alpha ||S_k||)).
    ts = 1e-3
    res = simulate(nominal(ts, 0.05), controller("asmc"))
    s = sliding(res)
    norm = np.hypot(s[0], s[1])
    for i, (alpha, beta) in enumerate([(0.05, 0.1), (1.0, 0.2)]):
        rate = 3.0 * (s[i] + 0.05) ** 2 / (beta + np.exp(-alpha * norm))
        k = res[f"k_hat_{i + 1}"]
        np.testing.assert_allclose(np.diff(k), ts * rate[:-1], rtol=1e-12, atol=0)


# --- noise, seeds ----------------------------------------------------------------------------


def test_same_seed_same_run_different_seed_different_noise() -> None:
    sc = paper_scenario(duration=2.0)
    a = simulate(sc, controller("asmc"), seed=7)
    b = simulate(sc, controller("asmc"), seed=7)
    c = simulate(sc, controller("asmc"), seed=8)
    assert a.names == b.names
    for name in a.names:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a.y_m - a.y, c.y_m - c.y)
    assert not np.array_equal(a.psi_m - a.psi, c.psi_m - c.psi)
    # The recorded seed repeats the run, also for a fresh-entropy run.
    d = simulate(sc, controller("asmc"))
    e = simulate(sc, controller("asmc"), seed=d.seed)
    np.testing.assert_array_equal(d.y_m, e.y_m)
    np.testing.assert_array_equal(d.delta_b, e.delta_b)
    assert a.settings["seed"] == 7


def test_measured_noise_matches_40_db() -> None:
    res = simulate(paper_scenario(), controller("asmc"), seed=123)
    n = len(res)
    t = np.arange(n) * 1e-3
    var_y = np.mean((2.0 * np.sin(t)) ** 2) / 1e4
    var_psi = np.mean(np.sin(t) ** 2) / 1e4
    assert var_y == pytest.approx(2e-4, rel=0.02)  # SPEC: "for y: about 2e-4"
    tol = 4.0 * math.sqrt(2.0 / n)  # chi-square: relative sd of a mean square is sqrt(2/N)
    noise_y = res.y_m - res.y
    noise_psi = res.psi_m - res.psi
    assert np.mean(noise_y**2) / var_y == pytest.approx(1.0, abs=tol)
    assert np.mean(noise_psi**2) / var_psi == pytest.approx(1.0, abs=tol)
    # Zero mean, white, independent channels (within sampling error 4/sqrt(N)).
    bound = 4.0 / math.sqrt(n)
    assert abs(np.mean(noise_y)) / math.sqrt(var_y) < bound
    assert abs(np.corrcoef(noise_y[1:], noise_y[:-1])[0, 1]) < bound
    assert abs(np.corrcoef(noise_psi[1:], noise_psi[:-1])[0, 1]) < bound
    assert abs(np.corrcoef(noise_y, noise_psi)[0, 1]) < bound
    # v and r are measured clean: no noise on them in the scenario's tables.
    np.testing.assert_array_equal(res.scenario.packed.noise_std[[0, 1, 3]], 0.0)
    noise = measurement_noise(res.scenario.packed, 123)
    np.testing.assert_array_equal(noise[:, [0, 1, 3]], 0.0)
    np.testing.assert_allclose(noise[:, 4], noise_y, rtol=0, atol=1e-15)


def test_noise_only_enters_the_measurement() -> None:
    # With noise, the true outputs differ from the measured ones, and without noise they agree.
    clean = simulate(paper_scenario(noise=False, duration=1.0), controller("blc"))
    np.testing.assert_array_equal(clean.y_m, clean.y)
    np.testing.assert_array_equal(clean.psi_m, clean.psi)
    np.testing.assert_array_equal(clean.e_y, clean.y - clean.y_d)
    noisy = simulate(paper_scenario(duration=1.0), controller("blc"), seed=1)
    assert np.all(noisy.y_m != noisy.y)
    np.testing.assert_array_equal(noisy.e_y, noisy.y - noisy.y_d)  # true errors


# --- disturbance -----------------------------------------------------------------------------


def test_disturbance_active_exactly_on_5_to_10() -> None:
    res = simulate(paper_scenario(noise=False), controller("blc"))
    k = np.arange(len(res))
    t_exact = k / 1000.0
    on = (t_exact >= 5.0) & (t_exact < 10.0)
    assert on.sum() == 5000
    np.testing.assert_array_equal(res.d_v[on], 0.5)
    np.testing.assert_array_equal(res.d_v[~on], 0.0)
    np.testing.assert_array_equal(res.d_r, res.d_v)  # matched, both channels
    assert res.d_v[k == 5000][0] == 0.5 and res.d_v[k == 4999][0] == 0.0
    assert res.d_v[k == 9999][0] == 0.5 and res.d_v[k == 10000][0] == 0.0


def test_disturbance_moves_the_plant() -> None:
    # Same run with and without the step: identical before t = 5, different after.
    a = simulate(paper_scenario(noise=False, duration=6.0), controller("asmc"))
    b = simulate(paper_scenario(noise=False, disturbance=False, duration=6.0), controller("asmc"))
    before = a.t < 5.0 - 1e-9
    np.testing.assert_array_equal(a.v[before], b.v[before])
    # At t = 5 itself the last RK4 step [4.999, 5] already saw the step at its end stage
    # (t = 5 is inside [5, 10)): at most h/6 * 0.5 of v, one stage's share.
    k5 = int(np.flatnonzero(np.isclose(a.t, 5.0))[0])
    assert abs(a.v[k5] - b.v[k5]) <= 1e-3 / 6 * 0.5 * (1 + 1e-6)
    assert np.max(np.abs(a.v[a.t > 5.1] - b.v[a.t > 5.1])) > 1e-3


# --- an independent simulator of the whole loop ----------------------------------------------


def _ref(t: float) -> tuple[float, ...]:
    sn, cs = math.sin(t), math.cos(t)
    return 2 * sn, 2 * cs, -2 * sn, sn, cs, -sn


def _table1_matrices(factor: float) -> tuple[np.ndarray, np.ndarray]:
    h = {name: getattr(TABLE1, name) * factor for name in HYDRODYNAMIC_NAMES}
    m, iz, xg = h["m"], h["Iz"], h["xG"]
    M = np.array([[m - h["Yvdot"], m * xg - h["Yrdot"]], [m * xg - h["Nvdot"], iz - h["Nrdot"]]])
    F = np.array([[h["Yv"], h["Yr"] - m], [h["Nv"], h["Nr"] - m * xg]])
    G = np.array([[h["Yds"], h["Ydb"]], [h["Nds"], h["Ndb"]]])
    return np.linalg.solve(M, F), np.linalg.solve(M, G)


CURRENT = (0.1, -0.2)  # ocean current (earth frame), enters the kinematics (6)-(7) only


def _independent_loop(law, khat0, coef_at, nominal_ab, dist_at, noise, x0, ts, n, n_sub):
    """The loop of SPEC §2-§4 written from the equations, in plain numpy."""
    A0, B0 = nominal_ab
    h = ts / n_sub
    x = np.array(x0, dtype=float)
    khat = np.array(khat0, dtype=float)
    log_x, log_s, log_d, log_k = [], [], [], []

    def f(t: float, x: np.ndarray, delta: np.ndarray) -> np.ndarray:
        A, B = coef_at(t)
        v, r, psi = x[0], x[1], x[2]
        acc = U * A @ [v, r] + U**2 * B @ delta + dist_at(t, psi, B)
        return np.array(
            [
                acc[0],
                acc[1],
                r,
                U * math.cos(psi) - v * math.sin(psi) + CURRENT[0],
                U * math.sin(psi) + v * math.cos(psi) + CURRENT[1],
            ]
        )

    for k in range(n + 1):
        t = k * ts
        log_x.append(x.copy())
        log_k.append(khat.copy())
        v, r, psi, _, y = x + noise[k]
        yd, yd1, yd2, pd, pd1, pd2 = _ref(t)
        ydot = U * math.sin(psi) + v * math.cos(psi)
        s = np.array([ydot - yd1 + LAM * (y - yd), r - pd1 + LAM * (psi - pd)])
        R, rate = law(s, khat)
        c, sn = math.cos(psi), math.sin(psi)
        An = np.array(
            [[A0[0, 0] * U * c - r * sn, U * c + A0[0, 1] * U * c], [A0[1, 0] * U, A0[1, 1] * U]]
        )
        Bn = np.array(
            [[B0[0, 0] * U**2 * c, B0[0, 1] * U**2 * c], [B0[1, 0] * U**2, B0[1, 1] * U**2]]
        )
        Nr = np.array([yd2 - LAM * (ydot - yd1), pd2 - LAM * (r - pd1)])
        delta = np.linalg.solve(Bn, Nr - An @ [v, r] + R)
        log_s.append(s)
        log_d.append(delta)
        if k == n:
            break
        khat = khat + ts * rate
        for j in range(n_sub):
            tj = t + j * h
            k1 = f(tj, x, delta)
            k2 = f(tj + h / 2, x + h / 2 * k1, delta)
            k3 = f(tj + h / 2, x + h / 2 * k2, delta)
            k4 = f(tj + h, x + h * k3, delta)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(log_x), np.array(log_s), np.array(log_d), np.array(log_k)


def _asmc_law(s, khat):
    den = np.array([0.1, 0.2]) + np.exp(-np.array([0.05, 1.0]) * math.hypot(*s))
    return -khat * (s + 0.05) / den, 3.0 * (s + 0.05) ** 2 / den


def _blc_law(s, khat):
    return -8.0 * np.clip(s / 0.1, -1.0, 1.0), np.zeros(0)


def _bart2_law(s, khat):
    return -15.0 * 1.0 / (1.0 + np.abs(s)) * s - 0.2 * np.sign(s), np.zeros(0)


@pytest.mark.parametrize("case", ["matrices-acc", "table1-rudder", "matrices-output"])
@pytest.mark.parametrize("name", ["asmc", "blc", "bartoszewicz-2"])
def test_loop_matches_independent_simulator(name: str, case: str) -> None:
    ts, duration, n_sub = 1e-3, 0.3, 2
    entry = case.split("-")[1]
    entry = {"acc": "acceleration", "rudder": "rudder", "output": "output"}[entry]
    table1 = case.startswith("table1")
    disturbances = (
        StepDisturbance(
            amplitude=0.5, start=0.10025, stop=0.20025, entry=entry, channels=(1.0, -0.5)
        ),
        SineDisturbance(
            amplitude=0.3, omega=7.0, phase=0.2, start=0.05, entry=entry, channels=(0.0, 1.0)
        ),
    )
    sc = Scenario(
        coefficients="table1" if table1 else "printed",
        variation=ParameterVariation(target="table1" if table1 else "matrices"),
        disturbances=disturbances,
        noise=Noise(
            y=ChannelNoise(std=0.01), psi=ChannelNoise(snr_db=30.0), v=ChannelNoise(std=0.002)
        ),
        ts=ts,
        duration=duration,
        n_sub=n_sub,
        initial_state=InitialState(v=0.1, r=-0.2, psi=-0.4, x_n=0.3, y=0.6),
        current=OceanCurrent(x=CURRENT[0], y=CURRENT[1]),
    )
    ctrl = controller(name)
    res = simulate(sc, ctrl, seed=99)
    assert res.status == "ok"
    noise = measurement_noise(sc.packed, 99)

    if table1:
        nominal_ab = _table1_matrices(1.0)

        def coef_at(t):
            return _table1_matrices(1.0 + 0.5 * math.sin(0.5 * t))
    else:
        pc = plant_coefficients()
        nominal_ab = (np.array(pc.A), np.array(pc.B))

        def coef_at(t):
            f = 1.0 + 0.5 * math.sin(0.5 * t)
            return nominal_ab[0] * f, nominal_ab[1] * f

    def dist_at(t, psi, B):
        w = np.zeros(2)
        if 0.10025 <= t < 0.20025:
            w += 0.5 * np.array([1.0, -0.5])
        if t >= 0.05:
            w += 0.3 * math.sin(7.0 * t + 0.2) * np.array([0.0, 1.0])
        if entry == "acceleration":
            return w
        if entry == "rudder":
            return U**2 * B @ w
        return np.array([w[0] / math.cos(psi), w[1]])

    law = {"asmc": _asmc_law, "blc": _blc_law, "bartoszewicz-2": _bart2_law}[name]
    x, s, d, k = _independent_loop(
        law,
        ctrl.initial_state(),
        coef_at,
        nominal_ab,
        dist_at,
        noise,
        InitialState(v=0.1, r=-0.2, psi=-0.4, x_n=0.3, y=0.6).as_array(),
        ts,
        sc.n_steps,
        n_sub,
    )
    got_x = np.column_stack([res.v, res.r, res.psi, res.x_n, res.y])
    np.testing.assert_allclose(got_x, x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sliding(res).T, s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.column_stack([res.delta_s, res.delta_b]), d, rtol=1e-9, atol=1e-9)
    if name == "asmc":
        np.testing.assert_allclose(
            np.column_stack([res.k_hat_1, res.k_hat_2]), k, rtol=0, atol=1e-9
        )
    # The logged disturbance is the acceleration-entry value at t_k.
    if entry == "acceleration":
        logged = np.array([dist_at(t, 0.0, None) for t in res.t])
        np.testing.assert_allclose(np.column_stack([res.d_v, res.d_r]), logged, atol=1e-15)


def test_noise_channels_are_independent_streams() -> None:
    # Adding noise on one channel does not change another channel's samples.
    base = Scenario(noise=Noise(psi=None), duration=1.0)
    more = Scenario(noise=Noise(v=ChannelNoise(std=0.01)), duration=1.0)
    a = measurement_noise(base.packed, 42)
    b = measurement_noise(more.packed, 42)
    np.testing.assert_array_equal(a[:, 4], b[:, 4])
    assert np.all(a[:, 2] == 0.0) and np.all(b[:, 2] != 0.0)
    assert np.std(b[:, 0]) == pytest.approx(0.01, rel=0.2)


def test_rudder_saturation_and_rate_limit() -> None:
    free = simulate(paper_scenario(noise=False, duration=2.0), controller("blc"))
    assert np.max(np.abs(free.delta_s)) > 0.2  # the limits below do bind
    limits = RudderLimits(max_angle=(0.2, 0.3), max_rate=(5.0, 50.0))
    res = simulate(paper_scenario(noise=False, duration=2.0, rudders=limits), controller("blc"))
    assert res.status == "ok"
    assert np.max(np.abs(res.delta_s)) <= 0.2 and np.max(np.abs(res.delta_b)) <= 0.3
    assert np.max(np.abs(res.delta_s)) == pytest.approx(0.2)
    assert np.max(np.abs(np.diff(res.delta_s))) <= 5.0 * 1e-3 * (1 + 1e-12)
    assert np.max(np.abs(np.diff(res.delta_b))) <= 50.0 * 1e-3 * (1 + 1e-12)
    assert np.max(np.abs(np.diff(res.delta_s))) == pytest.approx(5.0 * 1e-3)


# --- failures keep their samples -------------------------------------------------------------


def test_singular_at_start() -> None:
    sc = paper_scenario(noise=False, initial_state=InitialState(psi=math.pi / 2))
    res = simulate(sc, controller("asmc"))
    assert res.status == "singular"
    assert not res.ok
    assert len(res) == 1
    assert res.failure_time == 0.0
    assert "singular" in res.message and "t = 0" in res.message
    assert res.failure_state is not None and res.failure_state["psi"] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("name", BUILTIN)
def test_singular_during_run_keeps_samples(name: str) -> None:
    # psi_d = sin t reaches 1 rad; with |cos psi| < 0.6 declared singular, the run stops when
    # |psi_m| passes acos(0.6) = 0.927.
    tol = 0.6
    sc = paper_scenario(noise=False, disturbance=False, variation=False, singular_tol=tol)
    res = simulate(sc, controller(name))
    assert res.status == "singular"
    assert res.failure_time is not None and 0.5 < res.failure_time < 20.0
    n = len(res)
    assert n == round(res.failure_time / 1e-3) + 1
    assert res.t[-1] == pytest.approx(res.failure_time)
    assert f"t = {res.failure_time:g}" in res.message
    cos = np.abs(np.cos(res.psi_m))
    assert cos[-1] < tol
    assert np.all(cos[:-1] >= tol)
    # Every sample computed so far is kept, for every signal; the rudders are finite before.
    for signal in res.names:
        assert len(res[signal]) == n
    assert np.all(np.isfinite(res.delta_s[:-1])) and np.all(np.isfinite(res.delta_b[:-1]))
    assert res.failure_state == pytest.approx(
        {"v": res.v[-1], "r": res.r[-1], "psi": res.psi[-1], "x_n": res.x_n[-1], "y": res.y[-1]}
    )
    # The same run up to just before the failure is identical to a run that stops there.
    short = simulate(
        paper_scenario(
            noise=False,
            disturbance=False,
            variation=False,
            singular_tol=tol,
            duration=round(res.failure_time - 0.1, 3),
        ),
        controller(name),
    )
    assert short.status == "ok"
    np.testing.assert_array_equal(short.y, res.y[: len(short)])


@pytest.mark.parametrize("name", BUILTIN)
def test_singular_by_reference_driving_psi_to_half_pi(name: str) -> None:
    # A smooth heading reference from 0 to 2 rad (through pi/2), y_d a smooth ramp: the
    # controller tracks psi_d and the run stops where psi crosses pi/2.
    ref = Reference(
        y=(SmoothRampTerm(slope=3.0, start=0.0, rise=2.0),),
        psi=(SmoothStepTerm(height=2.0, start=0.5, rise=3.0),),
    )
    sc = nominal(1e-3, 5.0, reference=ref, initial_state=InitialState(psi=0.0, y=0.0))
    res = simulate(sc, controller(name))
    assert res.status == "singular", res.message
    assert abs(math.cos(res.psi_m[-1])) < 1e-3
    assert np.all(np.abs(np.cos(res.psi_m[:-1])) >= 1e-3)
    assert f"t = {res.failure_time:g}" in res.message
    # psi_d = 2 q((t - 0.5) / 3), q(z) = 10 z^3 - 15 z^4 + 6 z^5, equals pi/2 at:
    z = brentq(lambda z: 2 * (10 * z**3 - 15 * z**4 + 6 * z**5) - math.pi / 2, 0.0, 1.0)
    assert res.failure_time == pytest.approx(0.5 + 3 * z, abs=0.05)
    assert len(res) == round(res.failure_time / 1e-3) + 1


def test_diverged_keeps_samples() -> None:
    bound = 1.0
    sc = paper_scenario(divergence_bound=bound)
    res = simulate(sc, controller("blc"), seed=1)
    assert res.status == "diverged"
    assert res.failure_time is not None
    n = len(res)
    assert n >= 2
    assert res.failure_time == pytest.approx(n * 1e-3)
    assert f"t = {res.failure_time:g}" in res.message and "diverged" in res.message
    states = np.column_stack([res.v, res.r, res.psi, res.x_n, res.y])
    assert np.all(np.abs(states) <= bound)  # every kept sample is within the bound
    assert max(abs(v) for v in res.failure_state.values()) > bound  # the offending state is not
    for signal in res.names:
        assert len(res[signal]) == n
    # The kept samples equal those of the same run without the tight bound.
    free = simulate(paper_scenario(), controller("blc"), seed=1)
    np.testing.assert_array_equal(free.y[:n], res.y)


class NaNAfter(SlidingModeController):
    """BLC whose reaching term becomes NaN once s1 is within 0.2 of the surface."""

    def reach(self, s, state):
        r1, r2 = (-8.0 * max(-1.0, min(1.0, si / 0.1)) for si in s)
        return (math.nan if abs(s[0]) < 0.2 else r1), r2


def test_diverged_non_finite() -> None:
    sc = nominal(1e-3, 1.0)
    res = simulate(sc, NaNAfter())
    assert res.status == "diverged"
    ref = simulate(sc, controller("blc"))
    k_nan = int(np.flatnonzero(np.abs(ref.s_1) < 0.2)[0])  # first sample with a NaN command
    # The NaN command is applied on [t_k, t_k+1), so x_{k+1} is not finite: k+1 samples kept.
    assert len(res) == k_nan + 1
    assert res.failure_time == pytest.approx((k_nan + 1) * 1e-3)
    assert "nan" in res.message.lower()
    assert np.isnan(res.delta_s[-1])
    np.testing.assert_array_equal(res.y, ref.y[: k_nan + 1])
    assert np.all(np.isfinite(res.y))


# --- compiled and interpreted paths ----------------------------------------------------------


def _short_scenario() -> Scenario:
    # Everything on (variation, disturbance inside the window, noise) over 0.5 s.
    return Scenario(disturbances=(StepDisturbance(start=0.2, stop=0.4),), duration=0.5)


@pytest.mark.parametrize(
    "ctrl",
    [controller(n) for n in BUILTIN] + [AdaptiveSMC(adaptation="continuous", norm="channel")],
    ids=[*BUILTIN, "asmc-continuous"],
)
def test_compiled_and_interpreted_agree(ctrl: SlidingModeController) -> None:
    sc = _short_scenario()
    rc = simulate(sc, ctrl, seed=5, engine="compiled")
    rp = simulate(sc, ctrl, seed=5, engine="python")
    assert rc.engine == "compiled" and rp.engine == "python"
    assert rc.status == rp.status == "ok"
    assert rc.names == rp.names
    for name in rc.names:
        np.testing.assert_allclose(rp[name], rc[name], rtol=1e-9, atol=1e-9, err_msg=name)


class PythonBLC(SlidingModeController):
    """A plain-Python boundary-layer law (law_id None)."""

    k: tuple[float, float] = (8.0, 8.0)
    phi: float = 0.1

    def reach(self, s, state):
        return tuple(-self.k[i] * max(-1.0, min(1.0, s[i] / self.phi)) for i in range(2))


class PythonASMC(SlidingModeController):
    """A plain-Python adaptive law with state, reproducing the ASMC."""

    state_names = ("k_hat_1", "k_hat_2")

    def initial_state(self):
        return np.zeros(2)

    def reach(self, s, state):
        n = math.hypot(s[0], s[1])
        return tuple(
            -state[i] * (s[i] + 0.05) / (b + math.exp(-a * n))
            for i, (a, b) in enumerate([(0.05, 0.1), (1.0, 0.2)])
        )

    def rate(self, s, state):
        n = math.hypot(s[0], s[1])
        return tuple(
            3.0 * (s[i] + 0.05) ** 2 / (b + math.exp(-a * n))
            for i, (a, b) in enumerate([(0.05, 0.1), (1.0, 0.2)])
        )


@pytest.mark.parametrize(("user", "builtin"), [(PythonBLC(), "blc"), (PythonASMC(), "asmc")])
def test_plain_python_controller_matches_compiled(user, builtin: str) -> None:
    sc = _short_scenario()
    rp = simulate(sc, user, seed=3)
    rc = simulate(sc, controller(builtin), seed=3, engine="compiled")
    assert rp.engine == "python"
    assert rp.status == "ok"
    for name in rc.names:
        np.testing.assert_allclose(rp[name], rc[name], rtol=1e-9, atol=1e-9, err_msg=name)
    with pytest.raises(ValueError, match="engine"):
        simulate(sc, user, engine="compiled")


def test_plain_python_controller_without_reach_fails() -> None:
    with pytest.raises(NotImplementedError, match="reach"):
        simulate(nominal(1e-3, 0.01), SlidingModeController())


# --- result layout ---------------------------------------------------------------------------


def test_result_signals_and_grid() -> None:
    res = simulate(paper_scenario(duration=1.0), controller("asmc"), seed=0)
    expected = [
        "t",
        "v",
        "r",
        "psi",
        "x_n",
        "y",
        "y_m",
        "psi_m",
        "y_d",
        "psi_d",
        "e_y",
        "e_psi",
        "s_1",
        "s_2",
        "delta_s",
        "delta_b",
        "k_hat_1",
        "k_hat_2",
        "d_v",
        "d_r",
        "delta_s_act",
        "delta_b_act",
        "saturated_s",
        "saturated_b",
    ]
    assert list(res.names) == expected
    assert len(res) == 1001
    np.testing.assert_allclose(res.t, np.arange(1001) * 1e-3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.y_d, 2 * np.sin(res.t), atol=1e-15)
    np.testing.assert_allclose(res.psi_d, np.sin(res.t), atol=1e-15)
    assert res.v[0] == 0.0 and res.r[0] == 0.0 and res.x_n[0] == 0.0
    assert res.psi[0] == -math.pi / 6 and res.y[0] == 0.8
    blc = simulate(paper_scenario(duration=1.0), controller("blc"), seed=0)
    assert "k_hat_1" not in blc.names


# --- bad input -------------------------------------------------------------------------------


def test_bad_controller_parameters() -> None:
    with pytest.raises(ValueError, match="phi"):
        controller("blc", phi=-1)
    with pytest.raises(ValueError, match="eps"):
        controller("asmc", eps=0.0)
    with pytest.raises(ValueError, match="bogus"):
        controller("blc", bogus=1.0)


def test_unknown_controller_lists_allowed_names() -> None:
    with pytest.raises(ValueError, match="nope") as info:
        controller("nope")
    for name in BUILTIN:
        assert name in str(info.value)


def test_bad_scenario() -> None:
    with pytest.raises(ValueError, match=r"duration|ts"):
        Scenario(ts=0.3, duration=1.0)
    with pytest.raises(ValueError, match="ts"):
        Scenario(ts=-1e-3)
    with pytest.raises(ValueError, match="engine"):
        simulate(nominal(1e-3, 0.01), controller("blc"), engine="fortran")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="seed"):
        simulate(nominal(1e-3, 0.01), controller("blc"), seed=-1)


def test_python_engine_is_really_interpreted() -> None:
    import numba

    from auvsmc._jit import interpreted
    from auvsmc.sim.kernel import closed_loop

    fn = interpreted(closed_loop)
    seen: set[int] = set()

    def walk(f) -> None:
        if id(f) in seen:
            return
        seen.add(id(f))
        assert not isinstance(f, numba.core.registry.CPUDispatcher), f
        for name in f.__code__.co_names:
            g = f.__globals__.get(name)
            if callable(g) and hasattr(g, "__code__"):
                walk(g)
            assert not isinstance(g, numba.core.registry.CPUDispatcher), name

    walk(fn)
    assert len(seen) > 5  # the loop, the laws, the surfaces, the plant, the signals


# --- the recorded settings repeat the run (SPEC §5) ------------------------------------------


@pytest.mark.parametrize("name", BUILTIN)
def test_settings_repeat_the_run(name: str) -> None:
    import json

    from auvsmc import CONTROLLERS

    res = simulate(paper_scenario(duration=1.0), controller(name))
    settings = json.loads(json.dumps(res.settings))  # plain data, JSON round trip
    scenario = Scenario.model_validate(settings["scenario"])
    params = dict(settings["controller"])
    classes = {cls.name: cls for cls, _ in CONTROLLERS.values()}
    ctrl = classes[params.pop("controller")](**params)
    assert ctrl == res.controller
    again = simulate(scenario, ctrl, seed=settings["seed"])
    for signal in res.names:
        np.testing.assert_array_equal(again[signal], res[signal])


@pytest.mark.parametrize("name", ["bartoszewicz-1", "bartoszewicz-2"])
def test_settings_name_accepted_by_registry(name: str) -> None:
    params = dict(controller(name).settings())
    assert controller(params.pop("controller"), **params) == controller(name)


def test_sampling_warnings_name_the_discrete_loop_gain() -> None:
    # BLC: k Ts / Phi = 8 * 0.02 / 0.1 = 1.6 >= 1 warns; the paper's Ts = 1e-3 (0.08) does not.
    coarse = paper_scenario(duration=0.2, ts=0.02)
    with pytest.warns(SamplingWarning, match=r"k Ts / Phi = 1\.6"):
        simulate(coarse, controller("blc"), seed=0)
    # Bartoszewicz case 2: k1 Ts = 15 * 0.1 = 1.5 >= 1.
    with pytest.warns(SamplingWarning, match=r"k1 Ts = 1\.5"):
        simulate(paper_scenario(duration=0.2, ts=0.1), controller("bartoszewicz-2"), seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(paper_scenario(duration=0.2), controller("blc"), seed=0)
        simulate(coarse, controller("asmc"), seed=0)  # no known limit for the adaptive law


def test_copied_scenario_recomputes_its_tables() -> None:
    import pickle

    sc = paper_scenario(duration=1.0)
    simulate(sc, controller("blc"), seed=0)
    short = sc.model_copy(update={"duration": 0.5, "noise": None})
    res = simulate(short, controller("blc"), seed=0)
    assert len(res) == 501
    np.testing.assert_array_equal(res.y_m, res.y)  # the copy has no noise
    assert len(pickle.dumps(sc)) < 20_000  # the cached tables stay behind


def test_subclass_of_a_builtin_law_runs_its_own_reach() -> None:
    class Silent(BoundaryLayerSMC):
        def reach(self, s, state):  # type: ignore[no-untyped-def]
            return 0.0, 0.0

    sc = paper_scenario(duration=0.5, noise=False)
    own = simulate(sc, Silent(), seed=0)
    blc = simulate(sc, controller("blc"), seed=0)
    assert own.engine == "python"
    assert not np.allclose(own.delta_s, blc.delta_s)
    with pytest.raises(ValueError, match="compiled"):
        simulate(sc, Silent(), engine="compiled")


def test_one_state_plug_in_keeps_its_second_slot_still() -> None:
    class Counter(SlidingModeController):
        state_names = ("count",)

        def reach(self, s, state):  # type: ignore[no-untyped-def]
            assert state[1] == 0.0
            return -5.0 * s[0], -5.0 * s[1]

        def rate(self, s, state):  # type: ignore[no-untyped-def]
            return 1.0, 1.0

    res = simulate(paper_scenario(duration=0.2, noise=False), Counter(), seed=0)
    assert res.ok
    assert res["count"][-1] == pytest.approx(0.2, rel=1e-9)  # c_k = k Ts (forward Euler)


def test_failed_run_metrics_are_nan_not_flattering() -> None:
    from auvsmc.sim.metrics import control_effort, iae

    sc = paper_scenario(duration=2.0, noise=False, initial_state=InitialState(psi=1.5707))
    res = simulate(sc, controller("blc"), seed=0)
    assert res.status == "singular"
    assert math.isnan(iae(res, "y"))
    effort = control_effort(res, "delta_s")
    assert all(math.isnan(v) for v in effort.values())  # one sample: no effort to measure


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"duration": 1e-10}, "at least one sample"),
        ({"noise": {"x_n": {"std": 0.1}}}, "does not measure x_n"),
        (
            {"disturbances": ({"kind": "step"}, {"kind": "step", "start": 9, "stop": 9})},
            "after start",
        ),
    ],
)
def test_more_bad_scenarios(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        Scenario(**kwargs)


def test_slowly_varying_current_moves_the_vehicle_with_the_water() -> None:
    # Rudders pinned at ~0, v = r = 0 and psi held: x_n' = u cos psi0 + c_x(t), y' = u sin psi0
    # + c_y(t) with c_y = 0.1 + 0.3 sin(0.5 t): y(t) = y0 + (u sin psi0 + 0.1) t
    # + 0.3 (1 - cos 0.5 t) / 0.5 in closed form.
    psi0, u = 0.3, 3.0
    current = OceanCurrent(x=-0.2, y=0.1, amplitude_y=0.3, omega=0.5)
    sc = Scenario(
        variation=None,
        disturbances=(),
        noise=None,
        duration=2.0,
        current=current,
        initial_state=InitialState(v=0.0, r=0.0, psi=psi0, x_n=0.0, y=0.5),
        rudders=RudderLimits(max_angle=(1e-300, 1e-300)),
    )
    res = simulate(sc, controller("blc"), seed=0)
    t = res.t
    np.testing.assert_allclose(res.x_n, (u * math.cos(psi0) - 0.2) * t, atol=1e-12)
    expected_y = 0.5 + (u * math.sin(psi0) + 0.1) * t + 0.3 * (1 - np.cos(0.5 * t)) / 0.5
    np.testing.assert_allclose(res.y, expected_y, atol=1e-12)
    np.testing.assert_allclose(res.v, 0.0, atol=1e-250)  # the dynamics do not see the water
