"""Independent checks of the scenario's inputs: SNR noise, random disturbance, variation.

- Noise given as an SNR (SPEC §4): ``std = sqrt(mean(ref^2) / 10^(SNR / 10))`` with the mean
  square over the sample grid, computed here with numpy from the paper's reference
  ``y_d = 2 sin t``, ``psi_d = sin t``, at 20, 30, 40 and 60 dB; the realised noise's SNR.
- :class:`~auvsmc.model.parts.RandomDisturbance` against its definition (a random-phase
  multisine ``std sqrt(2/n) sum_j sin(omega_j t + phi_j)``): its samples, its variance
  ``std^2`` and its band limit (no spectral content above ``bandwidth``).
- Parameter variation with several oscillators against the closed form of eq. (39),
  ``p_j (1 + offset_j + a_j sin(omega_j t + phase_j))``, coefficient by coefficient.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import controller, paper_scenario, simulate
from auvsmc.model.coefficients import MATRIX_NAMES, plant_coefficients
from auvsmc.model.inputs import TABLE_COEF
from auvsmc.model.parts import (
    ChannelNoise,
    CoefficientVariation,
    Noise,
    ParameterVariation,
    RandomDisturbance,
)


@pytest.mark.parametrize("snr_db", [20.0, 30.0, 40.0, 60.0])
def test_snr_gives_the_standard_deviation_of_its_definition(snr_db: float) -> None:
    ts, duration = 1e-3, 20.0
    noise = Noise(y=ChannelNoise(snr_db=snr_db), psi=ChannelNoise(snr_db=snr_db))
    sc = paper_scenario(duration=duration, ts=ts).model_copy(update={"noise": noise})
    t = np.arange(round(duration / ts) + 1) * ts
    for channel, amplitude in (("y", 2.0), ("psi", 1.0)):
        power = np.mean((amplitude * np.sin(t)) ** 2)
        want = math.sqrt(power / 10.0 ** (snr_db / 10.0))
        index = ("v", "r", "psi", "x_n", "y").index(channel)
        assert sc.packed.noise_std[index] == pytest.approx(want, rel=1e-12), channel
    # The noise the controller measures has that standard deviation, so that SNR.
    res = simulate(sc, controller("asmc"), seed=3)
    assert res.ok, res.message
    for channel, amplitude in (("y", 2.0), ("psi", 1.0)):
        realised = res[f"{channel}_m"] - res[channel]
        want = math.sqrt(np.mean((amplitude * np.sin(t)) ** 2) / 10.0 ** (snr_db / 10.0))
        # 20001 samples: the sample std is within about 1 % (3 sigma of 1 / sqrt(2 N)).
        assert np.std(realised) == pytest.approx(want, rel=0.016), channel
        snr = 10.0 * math.log10(np.mean((amplitude * np.sin(t)) ** 2) / np.mean(realised**2))
        assert snr == pytest.approx(snr_db, abs=0.15), channel


def _random_signal(d: RandomDisturbance, t: np.ndarray) -> np.ndarray:
    """The definition: frequencies uniform on (0, bandwidth], phases uniform on [0, 2 pi),
    drawn in that order from ``default_rng(seed)``; amplitude ``std sqrt(2 / n)``."""
    rng = np.random.default_rng(d.seed)
    omega = rng.uniform(0.0, d.bandwidth, d.components)
    phase = rng.uniform(0.0, 2.0 * np.pi, d.components)
    amp = d.std * np.sqrt(2.0 / d.components)
    return amp * np.sin(np.outer(t, omega) + phase).sum(axis=1)


@pytest.mark.parametrize(
    ("std", "bandwidth", "components", "seed"), [(0.5, 5.0, 32, 0), (0.2, 2.0, 64, 7)]
)
def test_random_disturbance_follows_its_definition(
    std: float, bandwidth: float, components: int, seed: int
) -> None:
    ts, duration = 0.01, 400.0
    dist = RandomDisturbance(std=std, bandwidth=bandwidth, components=components, seed=seed)
    sc = paper_scenario(
        noise=False, variation=False, duration=duration, ts=ts, disturbances=(dist,)
    )
    res = simulate(sc, controller("asmc"), seed=0)
    assert res.ok, res.message
    want = _random_signal(dist, res.t)
    # Acceleration entry on both channels: d_v = d_r = the signal, sample by sample.
    np.testing.assert_allclose(res.d_v, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.d_r, want, rtol=0, atol=1e-12)

    # Variance std^2: each sinusoid of amplitude std sqrt(2/n) has mean square std^2 / n. Over
    # 400 time units the cross terms of distinct frequencies average out to a few percent.
    assert np.var(res.d_v) == pytest.approx(std**2, rel=0.15)
    assert abs(np.mean(res.d_v)) < 0.1 * std

    # Band limit: with a Hann window, the power above 1.1 x bandwidth is a negligible part.
    x = res.d_v * np.hanning(len(res.d_v))
    power = np.abs(np.fft.rfft(x)) ** 2
    omega = 2.0 * np.pi * np.fft.rfftfreq(len(x), d=ts)
    assert power[omega > 1.1 * bandwidth].sum() < 1e-6 * power.sum()
    # ... while content does reach up to the band edge (the highest drawn frequency).
    assert power[omega > 0.5 * bandwidth].sum() > 1e-3 * power.sum()


def test_random_disturbance_window_and_channels() -> None:
    dist = RandomDisturbance(std=0.3, start=0.5, stop=1.5, channels=(1.0, 0.0), seed=4)
    sc = paper_scenario(noise=False, variation=False, duration=2.0, ts=0.01, disturbances=(dist,))
    res = simulate(sc, controller("asmc"), seed=0)
    inside = (res.t >= 0.5) & (res.t < 1.5)
    np.testing.assert_allclose(res.d_v[inside], _random_signal(dist, res.t[inside]), atol=1e-12)
    assert np.all(res.d_v[~inside] == 0.0)
    assert np.all(res.d_r == 0.0)


def test_ensemble_variance_at_a_fixed_time_is_std_squared() -> None:
    # Over seeds, each term's phase is uniform, so at any fixed t the variance is exactly std^2
    # (n terms of variance (std^2 2/n) / 2); 400 seeds give it within about 15 %.
    std = 0.4
    values = [
        _random_signal(RandomDisturbance(std=std, seed=s), np.array([3.7]))[0] for s in range(400)
    ]
    assert np.var(values) == pytest.approx(std**2, rel=0.2)
    # ... and the package draws exactly these values.
    for s in (0, 1, 399):
        dist = RandomDisturbance(std=std, seed=s)
        sc = paper_scenario(
            noise=False, variation=False, duration=0.1, ts=0.1, disturbances=(dist,)
        )
        d0 = simulate(sc, controller("asmc"), seed=0).d_v[0]
        assert d0 == pytest.approx(_random_signal(dist, np.array([0.0]))[0], abs=1e-12)


def test_variation_with_several_oscillators_is_the_closed_form() -> None:
    ts, n_sub = 0.01, 2
    per = {
        "a11": CoefficientVariation(amplitude=0.3, omega=2.0, phase=0.4, offset=0.1),
        "b22": CoefficientVariation(amplitude=-0.2, omega=0.7, phase=-1.0, offset=0.0),
        "a21": CoefficientVariation(amplitude=0.5, omega=2.0, phase=0.4, offset=-0.2),
    }
    variation = ParameterVariation(
        amplitude=0.25, omega=1.3, phase=0.1, offset=0.05,
        coefficients=("a11", "a12", "b11", "b22", "a21"), per_coefficient=per,
    )  # fmt: skip
    sc = paper_scenario(noise=False, disturbance=False, duration=3.0, ts=ts, n_sub=n_sub)
    sc = sc.model_copy(update={"variation": variation})
    table = sc.packed.table
    # Rows are the RK4 nodes: t = i h / 2 with h = ts / n_sub.
    t = np.arange(table.shape[0]) * ts / n_sub / 2.0
    nominal = dict(zip(MATRIX_NAMES, plant_coefficients("printed").as_array(), strict=True))
    for j, name in enumerate(MATRIX_NAMES):
        var = per.get(name)
        if var is not None:
            a, w, ph, off = var.amplitude, var.omega, var.phase, var.offset
        elif name in ("a12", "b11"):
            a, w, ph, off = 0.25, 1.3, 0.1, 0.05
        else:  # not varied
            a, w, ph, off = 0.0, 0.0, 0.0, 0.0
        want = nominal[name] * (1.0 + off + a * np.sin(w * t + ph))
        np.testing.assert_allclose(table[:, TABLE_COEF + j], want, rtol=1e-12, atol=1e-15)


def test_variation_of_the_true_plant_changes_the_run_but_not_the_controller_model() -> None:
    # The controller keeps the nominal model (SPEC §4): only the true plant varies, so a
    # variation changes the trajectory, and a variation of zero amplitude changes nothing.
    base = paper_scenario(noise=False, disturbance=False, duration=2.0)
    zero = base.model_copy(update={"variation": ParameterVariation(amplitude=0.0)})
    none = base.model_copy(update={"variation": None})
    a = simulate(zero, controller("blc"), seed=0)
    b = simulate(none, controller("blc"), seed=0)
    c = simulate(base, controller("blc"), seed=0)
    np.testing.assert_array_equal(a.y, b.y)
    assert np.max(np.abs(c.y - b.y)) > 1e-6
