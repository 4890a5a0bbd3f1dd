"""Metrics of SPEC §6 against closed forms, on synthetic results."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import Scenario, SimulationResult
from auvsmc.sim import metrics as mt

TS = 1e-3


def make(t_end: float = 20.0, ts: float = TS, **signals) -> SimulationResult:
    n = round(t_end / ts)
    t = np.arange(n + 1) * ts
    base = {name: np.zeros(n + 1) for name in ("e_y", "e_psi", "s_1", "s_2", "delta_s", "delta_b")}
    for name, value in signals.items():
        base[name] = np.broadcast_to(value(t) if callable(value) else value, t.shape).astype(float)
    return SimulationResult(signals={"t": t, **base}, status="ok", message="synthetic")


@pytest.mark.parametrize("c", [0.3, -0.7])
def test_integral_errors_of_a_constant(c: float) -> None:
    T = 20.0
    res = make(T, e_y=c, e_psi=2 * c)
    assert mt.iae(res, "y") == pytest.approx(abs(c) * T, rel=1e-12)
    assert mt.ise(res, "y") == pytest.approx(c * c * T, rel=1e-12)
    assert mt.itae(res, "y") == pytest.approx(abs(c) * T * T / 2, rel=1e-12)
    assert mt.iae(res, "psi") == pytest.approx(2 * abs(c) * T, rel=1e-12)
    assert mt.rms(res, "y") == pytest.approx(abs(c), rel=1e-12)
    assert mt.rms(res, "psi", (15.0, 20.0)) == pytest.approx(2 * abs(c), rel=1e-12)
    # Window [a, b]: IAE = |c| (b - a), ITAE = |c| (b^2 - a^2) / 2.
    assert mt.iae(res, "y", (4.0, 9.0)) == pytest.approx(abs(c) * 5.0, rel=1e-9)
    assert mt.itae(res, "y", (4.0, 9.0)) == pytest.approx(abs(c) * (81 - 16) / 2, rel=1e-9)


def test_integral_errors_of_a_sine() -> None:
    # e = sin t on [0, 2 pi]: IAE = 4, ISE = pi, ITAE = int t |sin t| = pi + 3 pi = 4 pi.
    T = 2 * math.pi
    res = make(T, ts=T / 20000, e_y=np.sin)
    assert mt.iae(res, "y") == pytest.approx(4.0, rel=1e-6)
    assert mt.ise(res, "y") == pytest.approx(math.pi, rel=1e-6)
    assert mt.itae(res, "y") == pytest.approx(4 * math.pi, rel=1e-6)


def test_rms_of_a_sine_over_the_steady_window() -> None:
    # Window [15, 20] of sin(2 pi t): 5 whole periods, RMS = 1/sqrt(2).
    res = make(20.0, e_y=lambda t: np.sin(2 * np.pi * t))
    assert mt.rms(res, "y") == pytest.approx(1 / math.sqrt(2), rel=1e-3)


def test_convergence_time_of_exponential() -> None:
    # |e| = exp(-t) <= 0.05 from t = ln 20 on.
    res = make(20.0, e_y=lambda t: np.exp(-t), e_psi=lambda t: -2.0 * np.exp(-2.0 * t))
    expected_y = math.log(20.0)
    got = mt.convergence_time(res, "y")
    assert expected_y <= got <= expected_y + TS + 1e-12
    expected_psi = math.log(40.0) / 2.0  # 2 exp(-2t) <= 0.05
    got = mt.convergence_time(res, "psi")
    assert expected_psi <= got <= expected_psi + TS + 1e-12
    # Another tolerance: exp(-t) <= 0.01 from ln 100.
    got = mt.convergence_time(res, "y", tol=0.01)
    assert math.log(100.0) <= got <= math.log(100.0) + TS + 1e-12


def test_convergence_time_needs_the_whole_interval_to_disturbance() -> None:
    def profile(t: np.ndarray) -> np.ndarray:
        e = np.exp(-t)
        e[(t >= 3.0) & (t < 3.5)] = 0.2  # a late excursion: convergence only after it
        e[t >= 5.0] = 1.0  # after the disturbance onset: ignored
        return e

    res = make(20.0, e_y=profile)
    assert mt.convergence_time(res, "y", until=5.0) == pytest.approx(3.5, abs=1e-9)
    # Without a scenario there is no disturbance onset: the window runs to T, and the
    # excursion after t = 5 means the error never settles.
    assert mt.convergence_time(res, "y") == math.inf
    # With the paper scenario, t_dist is its step's start (5); without disturbances, T.
    paper = SimulationResult(
        signals=res.signals, status="ok", message="", scenario=Scenario(duration=20.0)
    )
    assert mt.disturbance_onset(paper) == 5.0
    assert mt.convergence_time(paper, "y") == pytest.approx(3.5, abs=1e-9)
    calm = SimulationResult(
        signals=res.signals,
        status="ok",
        message="",
        scenario=Scenario(duration=20.0, disturbances=()),
    )
    assert mt.disturbance_onset(calm) == 20.0
    # Always inside: 0.
    assert mt.convergence_time(make(20.0, e_y=0.01), "y") == 0.0
    # Outside right before the onset: never converged.
    never = make(20.0, e_y=lambda t: np.where(t > 4.9, 1.0, 0.0))
    assert mt.convergence_time(never, "y") == math.inf
    # A run that stopped before the onset: NaN.
    assert math.isnan(mt.convergence_time(make(4.0, e_y=0.0), "y", until=5.0))


def test_reaching_time() -> None:
    # s = cos t with Ts = 0.01: the first sample with |cos t| <= 1e-3 is t = 1.57.
    res = make(3.0, ts=0.01, s_1=np.cos, s_2=lambda t: -np.cos(t))
    assert mt.reaching_time(res, 1) == pytest.approx(1.57, abs=1e-9)
    assert mt.reaching_time(res, 2) == pytest.approx(1.57, abs=1e-9)
    # Coarser grid, Ts = 0.1: |cos| never below 1e-3; the sign changes at the sample 1.6.
    res = make(3.0, ts=0.1, s_1=np.cos)
    assert mt.reaching_time(res, 1) == pytest.approx(1.6, abs=1e-9)
    # Looser tolerance: |cos t| <= 0.1 first at t = 1.5 (cos 1.5 = 0.0707).
    assert mt.reaching_time(res, 1, tol=0.1) == pytest.approx(1.5, abs=1e-9)
    # Never reaching: inf.
    assert mt.reaching_time(make(3.0, s_1=lambda t: 1.0 + t), 1) == math.inf
    with pytest.raises(ValueError, match="index"):
        mt.reaching_time(res, 3)


def test_control_effort() -> None:
    res = make(10.0, delta_s=0.2, delta_b=lambda t: 0.3 * t)
    eff = mt.control_effort(res, "delta_s")
    assert eff["effort"] == pytest.approx(0.04 * 10.0, rel=1e-12)
    assert eff["max_abs"] == pytest.approx(0.2)
    assert eff["max_rate"] == pytest.approx(0.0, abs=1e-12)
    eff = mt.control_effort(res, "delta_b")
    # Held rudder: sum over k < N of (0.3 k Ts)^2 Ts = 0.09 Ts^3 (N-1) N (2N-1) / 6.
    n = 10_000
    assert eff["effort"] == pytest.approx(0.09 * TS**3 * (n - 1) * n * (2 * n - 1) / 6, rel=1e-9)
    assert eff["effort"] == pytest.approx(0.09 * 10.0**3 / 3, rel=1e-3)  # -> int_0^T delta^2
    assert eff["max_abs"] == pytest.approx(3.0, rel=1e-12)
    assert eff["max_rate"] == pytest.approx(0.3, rel=1e-9)
    with pytest.raises(ValueError, match="rudder"):
        mt.control_effort(res, "delta_x")


@pytest.mark.parametrize(("amplitude", "freq"), [(0.1, 2.0), (0.5, 5.0), (0.02, 10.0)])
def test_chattering_index_of_square_wave(amplitude: float, freq: float) -> None:
    # A square wave +-a at frequency f switches 2 f times per unit time by 2a each:
    # total variation per unit time = 4 a f. Phase chosen so no switch sits on a sample or
    # at the window edges.
    def square(t: np.ndarray) -> np.ndarray:
        return np.where(np.sin(2 * np.pi * freq * t + 0.1) >= 0, amplitude, -amplitude)

    res = make(20.0, delta_s=square, delta_b=lambda t: 0.7 * square(t) + 3.0)
    assert mt.chattering_index(res, "delta_s") == pytest.approx(4 * amplitude * freq, rel=1e-9)
    assert mt.chattering_index(res, "delta_b") == pytest.approx(2.8 * amplitude * freq, rel=1e-9)
    # Other window: [0, 10] has 2 f 10 switches.
    assert mt.chattering_index(res, "delta_s", (0.0, 10.0)) == pytest.approx(
        4 * amplitude * freq, rel=1e-9
    )


def test_chattering_index_of_smooth_signal() -> None:
    # delta = sin t over [12, 20]: total variation = int |cos t| dt over the window.
    res = make(20.0, delta_s=np.sin)
    a, b = 12.0, 20.0
    # Closed form of the total variation of sin on [a, b]: sum of |sin| jumps between extrema.
    ext = (
        [a]
        + [math.pi / 2 + k * math.pi for k in range(3, 7) if a < math.pi / 2 + k * math.pi < b]
        + [b]
    )
    tv = sum(abs(math.sin(ext[i + 1]) - math.sin(ext[i])) for i in range(len(ext) - 1))
    assert mt.chattering_index(res, "delta_s") == pytest.approx(tv / (b - a), rel=1e-6)


def test_high_frequency_content() -> None:
    slow = make(20.0, delta_s=np.sin, delta_b=lambda t: 0.01 * np.sin(2 * np.pi * 10.0 * t))
    assert mt.high_frequency_content(slow, "delta_s").share < 1e-3
    assert mt.high_frequency_content(slow, "delta_b").share > 0.999
    # Mixed: equal-amplitude 0.25 Hz and 5 Hz sines carry equal power: share ~ 1/2.
    mixed = make(20.0, delta_s=lambda t: np.sin(2 * np.pi * 0.25 * t) + np.sin(2 * np.pi * 5.0 * t))
    assert mt.high_frequency_content(mixed, "delta_s").share == pytest.approx(0.5, abs=0.01)
    # The constant part is removed: a constant plus a fast sine is all high frequency.
    offset = make(20.0, delta_s=lambda t: 5.0 + 0.01 * np.sin(2 * np.pi * 10.0 * t))
    assert mt.high_frequency_content(offset, "delta_s").share > 0.999
    # High-frequency amplitude: RMS of the fast part, a / sqrt(2).
    assert mt.high_frequency_content(slow, "delta_b").amplitude == pytest.approx(
        0.01 / math.sqrt(2), rel=0.02
    )
    assert mt.high_frequency_content(slow, "delta_s").amplitude < 1e-3 * 0.7


def test_noise_sensitivity_and_adaptive_gain() -> None:
    def square(a: float):
        return lambda t: np.where(np.sin(2 * np.pi * 3.0 * t + 0.1) >= 0, a, -a)

    noisy = make(20.0, delta_s=square(0.3))
    clean = make(20.0, delta_s=square(0.1))
    assert mt.noise_sensitivity(noisy, clean, "delta_s") == pytest.approx(3.0, rel=1e-9)
    assert mt.noise_sensitivity(noisy, make(20.0), "delta_s") == math.inf

    res = make(20.0)
    assert all(math.isnan(v) for v in mt.adaptive_gain(res, 1).values())
    t = res.t
    k = np.minimum(t, 4.0)
    with_gain = SimulationResult(
        signals={**res.signals, "k_hat_1": k, "k_hat_2": 2 * k}, status="ok", message=""
    )
    assert mt.adaptive_gain(with_gain, 1) == {"final": 4.0, "max": 4.0}
    assert mt.adaptive_gain(with_gain, 2) == {"final": 8.0, "max": 8.0}


def test_windows_not_covered_give_nan() -> None:
    short = make(10.0, e_y=1.0, delta_s=1.0)
    assert math.isnan(mt.rms(short, "y", (15.0, 20.0)))
    assert math.isnan(mt.chattering_index(short, "delta_s", (12.0, 20.0)))
    assert math.isnan(mt.high_frequency_content(short, "delta_s", (12.0, 20.0)).share)
    # A 20-s scenario that stopped at t = 10: the default windows [15, T], [12, T] are not
    # covered.
    stopped = SimulationResult(
        signals=short.signals, status="diverged", message="", scenario=Scenario(duration=20.0)
    )
    assert math.isnan(mt.rms(stopped, "y"))
    assert math.isnan(mt.chattering_index(stopped, "delta_s"))
    assert math.isnan(mt.high_frequency_content(stopped, "delta_s").amplitude)
    with pytest.raises(ValueError, match="channel"):
        mt.iae(short, "x")


def test_summary_contains_every_metric() -> None:
    res = make(20.0, e_y=0.5, e_psi=-0.25)
    row = mt.summary(res)
    assert row["status"] == "ok"
    assert row["iae_y"] == pytest.approx(10.0, rel=1e-12)
    assert row["ise_psi"] == pytest.approx(0.0625 * 20.0, rel=1e-12)
    assert row["rms_psi"] == pytest.approx(0.25, rel=1e-12)
    assert row["convergence_time_psi"] == math.inf
    for key in (
        "reaching_time_s1",
        "effort_s",
        "max_rate_b",
        "chattering_s",
        "hf_share_b",
        "k_hat_1_final",
        "k_hat_2_max",
    ):
        assert key in row


def test_default_windows_end_at_the_run_duration() -> None:
    # A 30-s run: SPEC §6 RMS over [15, T] = [15, 30], chattering over [12, T] = [12, 30].
    res = make(
        30.0,
        e_y=lambda t: np.where(t > 20.0, 1.0, 0.0),
        delta_s=lambda t: np.where(np.sin(2 * np.pi * 2.0 * t + 0.1) >= 0, 0.1, -0.1) * (t > 20.0),
    )
    assert mt.rms(res, "y") == pytest.approx(math.sqrt(10.0 / 15.0), rel=1e-3)
    assert mt.chattering_index(res, "delta_s") > 0.0


def test_high_frequency_content_matches_scipy_periodogram() -> None:
    # Independent estimate: scipy's Hann periodogram of the mean-removed window [12, 20].
    from scipy.signal import periodogram

    rng = np.random.default_rng(5)
    res = make(
        20.0,
        delta_s=lambda t: (
            np.sin(t) + 0.05 * rng.standard_normal(t.size) + 0.5 * np.sin(2 * np.pi * 3.0 * t)
        ),
    )
    m = (res.t >= 12.0 - 1e-9) & (res.t <= 20.0 + 1e-9)
    d = res.delta_s[m]
    f, p = periodogram(d - d.mean(), fs=1.0 / TS, window="hann", detrend=False)
    share = p[f > 1.0].sum() / p.sum()
    amplitude = math.sqrt(p[f > 1.0].sum() * (f[1] - f[0]))
    assert mt.high_frequency_content(res, "delta_s").share == pytest.approx(share, rel=1e-9)
    assert mt.high_frequency_content(res, "delta_s").amplitude == pytest.approx(amplitude, rel=1e-9)
    assert 0.05 < share < 0.95  # a non-trivial mix


def test_default_windows_on_a_short_scenario_give_nan() -> None:
    short = SimulationResult(
        signals=make(10.0, e_y=1.0).signals,
        status="ok",
        message="",
        scenario=Scenario(duration=10.0),
    )
    assert math.isnan(mt.rms(short, "y"))
    assert math.isnan(mt.chattering_index(short, "delta_s"))
    row = mt.summary(short)
    assert math.isnan(row["rms_y"])


def _with(res: SimulationResult, **fields: object) -> SimulationResult:
    """The same signals under another status or scenario."""
    return SimulationResult(
        signals=res.signals,
        status=str(fields.get("status", res.status)),
        message="",
        scenario=fields.get("scenario"),  # type: ignore[arg-type]
    )


def test_control_effort_of_a_singular_run_leaves_out_the_failed_sample() -> None:
    # delta_k = 0.1 k on t_k = 0.1 k, k = 0..9, then the failed sample t = 1 (no command, NaN).
    # Held rudder: effort = sum_{k<9} (0.1 k)^2 0.1 = 0.001 * 204; |delta| <= 0.9; rate 1.
    t = np.arange(11) * 0.1
    delta = np.append(0.1 * np.arange(10), np.nan)
    res = make(1.0, ts=0.1, delta_s=np.nan_to_num(delta, nan=0.0))
    singular = SimulationResult(
        signals={**res.signals, "t": t, "delta_s": delta}, status="singular", message=""
    )
    eff = mt.control_effort(singular, "delta_s")
    assert eff["effort"] == pytest.approx(0.001 * 204, rel=1e-12)
    assert eff["max_abs"] == pytest.approx(0.9, rel=1e-12)
    assert eff["max_rate"] == pytest.approx(1.0, rel=1e-9)
    # Singular at t = 0 or at t = Ts: fewer than two commands, no effort.
    for n in (1, 2):
        short = SimulationResult(
            signals={"t": t[:n], "delta_s": np.append(delta[: n - 1], np.nan)},
            status="singular",
            message="",
        )
        assert all(math.isnan(v) for v in mt.control_effort(short, "delta_s").values())


def test_adaptive_gain_of_an_empty_run_is_nan() -> None:
    empty = np.empty(0)
    res = SimulationResult(signals={"t": empty, "k_hat_1": empty}, status="diverged", message="")
    assert all(math.isnan(v) for v in mt.adaptive_gain(res, 1).values())


def test_summary_keys_are_the_summary_columns() -> None:
    row = mt.summary(make(20.0))
    assert tuple(row) == mt.summary_columns()
    # SPEC §6 names: one suffix per rudder (s, b), "_act" for the rudder positions.
    for key in ("effort_s", "max_rate_b", "hf_amplitude_s", "chattering_s_act", "hf_share_b_act"):
        assert key in row


def test_metric_settings_reach_their_metrics() -> None:
    # A 0.5-long run without a scenario: the windows end at its last sample, t = 0.5.
    res = make(
        0.5,
        e_y=lambda t: np.exp(-10.0 * t),
        delta_s=lambda t: np.where(np.sin(2 * np.pi * 20.0 * t + 0.1) >= 0, 0.1, -0.1),
    )
    settings = mt.MetricSettings(
        steady_start=0.3, chattering_start=0.1, tolerance=0.01, disturbance_onset=0.4
    )
    row = settings.summary(res)
    # RMS over [0.3, 0.5]: the root mean square of the 201 samples exp(-10 k Ts), k = 300..500.
    t = np.arange(300, 501) * TS
    assert row["rms_y"] == pytest.approx(math.sqrt(np.mean(np.exp(-20.0 * t))), rel=1e-12)
    # exp(-10 t) <= 0.01 from t = ln(100) / 10 = 0.4605...: after the onset 0.4, never.
    assert row["convergence_time_y"] == math.inf
    early = mt.MetricSettings(tolerance=0.05, disturbance_onset=0.4).summary(res)
    assert math.log(20.0) / 10 <= early["convergence_time_y"] <= math.log(20.0) / 10 + TS
    # Square wave +-0.1 at 20 Hz over [0.1, 0.5]: 4 a f = 8 rad per unit time.
    assert row["chattering_s"] == pytest.approx(8.0, rel=1e-9)
    assert row["hf_share_s"] > 0.99
    # Above 30 Hz, between the fundamental and the third harmonic: all but the fundamental's
    # share of a square wave's power, 1 - 8 / pi^2 (Fourier series; window leakage aside).
    third = mt.MetricSettings(chattering_start=0.1, cutoff=30.0).summary(res)
    assert third["hf_share_s"] == pytest.approx(1.0 - 8.0 / math.pi**2, abs=0.01)


def test_metric_settings_windows_end_at_the_scenario_duration() -> None:
    # A 20-long scenario that stopped at t = 10: the windows [5, 20] and [2, 20] are not
    # covered, so the run does not rank as if it had lasted 10.
    res = make(10.0, e_y=1.0, delta_s=np.sin)
    stopped = _with(res, status="diverged", scenario=Scenario(duration=20.0))
    settings = mt.MetricSettings(steady_start=5.0, chattering_start=2.0)
    row = settings.summary(stopped)
    assert math.isnan(row["rms_y"]) and math.isnan(row["chattering_s"])
    # Without the scenario the same signals end at 10 and are covered.
    row = settings.summary(res)
    assert row["rms_y"] == pytest.approx(1.0, rel=1e-12)
    assert np.isfinite(row["chattering_s"])
