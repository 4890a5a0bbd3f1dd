"""Distributions of the [uncertainty] section against their closed-form moments."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from auvsmc.files.distributions import Choice, Normal, TruncatedNormal, Uniform

N = 4000


def _draws(dist, seed=1):
    rng = np.random.default_rng(seed)
    return np.array([dist.draw(rng) for _ in range(N)])


def _phi(x):
    return math.exp(-0.5 * x * x) / math.sqrt(2 * math.pi)


def _cdf(x):
    return 0.5 * (1 + math.erf(x / math.sqrt(2)))


def test_uniform_range_and_moments():
    x = _draws(Uniform(low=-0.8, high=-0.2))
    assert x.min() >= -0.8 and x.max() < -0.2
    # mean 0.5 (a + b), variance (b - a)^2 / 12; 5 standard errors
    assert abs(x.mean() + 0.5) < 5 * math.sqrt(0.36 / 12 / N)
    assert abs(x.var() - 0.36 / 12) < 0.1 * 0.36 / 12


def test_normal_moments():
    x = _draws(Normal(mean=0.5, std=0.1))
    assert abs(x.mean() - 0.5) < 5 * 0.1 / math.sqrt(N)
    assert abs(x.std() - 0.1) < 0.01


def test_truncated_normal_bounds_and_closed_form_mean():
    mu, sigma, lo, hi = 0.05, 0.04, 0.03, 0.2
    x = _draws(TruncatedNormal(mean=mu, std=sigma, low=lo, high=hi))
    assert x.min() >= lo and x.max() <= hi
    a, b = (lo - mu) / sigma, (hi - mu) / sigma
    z = _cdf(b) - _cdf(a)
    mean = mu + sigma * (_phi(a) - _phi(b)) / z
    var = sigma**2 * (1 + (a * _phi(a) - b * _phi(b)) / z - ((_phi(a) - _phi(b)) / z) ** 2)
    assert abs(x.mean() - mean) < 5 * math.sqrt(var / N)


def test_choice_takes_only_its_values_equally_often():
    x = _draws(Choice(values=(4.0, 5.0, 6.0)))
    values, counts = np.unique(x, return_counts=True)
    assert values.tolist() == [4.0, 5.0, 6.0]
    # binomial(N, 1/3): 5 standard deviations
    assert np.all(np.abs(counts - N / 3) < 5 * math.sqrt(N * 2 / 9))


def test_same_generator_same_draws():
    dist = Normal(mean=0.0, std=1.0)
    assert _draws(dist, seed=7).tolist() == _draws(dist, seed=7).tolist()


@pytest.mark.parametrize(
    ("cls", "kwargs", "field"),
    [
        (Uniform, {"low": 1.0, "high": 1.0}, "high"),
        (Normal, {"mean": 0.0, "std": 0.0}, "std"),
        (TruncatedNormal, {"mean": 0.0, "std": 1.0, "low": 2.0, "high": 1.0}, "high"),
        (Choice, {"values": ()}, "values"),
        (Normal, {"mean": math.nan, "std": 1.0}, "mean"),
    ],
)
def test_bad_parameters_name_the_field(cls, kwargs, field):
    with pytest.raises(ValidationError, match=field):
        cls(**kwargs)


def test_describe():
    assert Uniform(low=-0.8, high=-0.2).describe() == "uniform(-0.8, -0.2)"
