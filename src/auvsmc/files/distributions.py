"""Distributions of uncertain values in a Monte Carlo study (the ``[uncertainty]`` section).

Each is a small validated model, written in a scenario file as an inline table with a
``dist`` key::

    [uncertainty]
    "initial_state.psi" = { dist = "uniform", low = -0.8, high = -0.2 }
    "disturbances.0.amplitude" = { dist = "normal", mean = 0.5, std = 0.1 }
    "controllers.blc.phi" = { dist = "truncnormal", mean = 0.05, std = 0.02, low = 0.01,
                              high = 0.1 }
    "noise.y.snr_db" = { dist = "choice", values = [30, 40, 50] }

Draws come from a :class:`numpy.random.Generator` given by the study, so that a study is
reproducible from one seed (see :mod:`auvsmc.studies.study`).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, Field, model_validator

from auvsmc.errors import InputError
from auvsmc.model.bounds import STRICT_NUMBERS, FromList

__all__ = ["Choice", "Distribution", "Normal", "TruncatedNormal", "Uniform"]


class _Dist(BaseModel):
    model_config = STRICT_NUMBERS

    def draw(self, rng: np.random.Generator) -> float:
        """One value drawn with ``rng``."""
        raise NotImplementedError

    def describe(self) -> str:
        """A short text such as ``uniform(-0.8, -0.2)``, for reports."""
        args = ", ".join(
            f"{v:g}" if isinstance(v, float) else str(v)
            for k, v in self.model_dump().items()
            if k != "dist"
        )
        return f"{self.model_dump()['dist']}({args})"


class _Bounded(_Dist):
    """A distribution on ``[low, high]``: ordered, and a finite width (a draw over it
    overflows otherwise)."""

    @model_validator(mode="after")
    def _ordered(self) -> _Bounded:
        low, high = getattr(self, "low"), getattr(self, "high")  # noqa: B009
        if not high > low:
            raise InputError(f"high: must be > low = {low:g}, got {high:g}")
        if not math.isfinite(high - low):
            raise InputError(
                f"high - low: must be finite (a draw over it overflows), got [{low:g}, {high:g}]"
            )
        return self


class Uniform(_Bounded):
    """Uniform on ``[low, high)``."""

    dist: Literal["uniform"] = "uniform"
    low: float = Field(description="lower bound (the field's unit)")
    high: float = Field(description="upper bound, > low (the field's unit)")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


class Normal(_Dist):
    """Normal with mean ``mean`` and standard deviation ``std``."""

    dist: Literal["normal"] = "normal"
    mean: float = Field(description="mean (the field's unit)")
    std: float = Field(gt=0, description="standard deviation (> 0)")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.mean, self.std))


class TruncatedNormal(_Bounded):
    """Normal with ``mean`` and ``std`` truncated to ``[low, high]`` (``scipy.stats.truncnorm``).

    ``mean`` and ``std`` are those of the normal before truncation.
    """

    dist: Literal["truncnormal"] = "truncnormal"
    mean: float = Field(description="mean before truncation (the field's unit)")
    std: float = Field(gt=0, description="standard deviation before truncation (> 0)")
    low: float = Field(description="lower truncation bound (the field's unit)")
    high: float = Field(description="upper truncation bound, > low (the field's unit)")

    def draw(self, rng: np.random.Generator) -> float:
        # scipy.stats on the first draw: importing it costs a second, which every command
        # (and ``auvsmc --help``) would otherwise pay.
        from scipy import stats

        a = (self.low - self.mean) / self.std
        b = (self.high - self.mean) / self.std
        value = stats.truncnorm.rvs(a, b, loc=self.mean, scale=self.std, random_state=rng)
        return float(value)


class Choice(_Dist):
    """One of ``values``, each equally likely."""

    dist: Literal["choice"] = "choice"
    values: Annotated[tuple[float, ...], FromList] = Field(
        min_length=1, description="values to choose from"
    )

    def draw(self, rng: np.random.Generator) -> float:
        return float(self.values[int(rng.integers(len(self.values)))])


#: Any distribution of the ``[uncertainty]`` section, chosen by its ``dist`` key.
Distribution = Annotated[Uniform | Normal | TruncatedNormal | Choice, Field(discriminator="dist")]
