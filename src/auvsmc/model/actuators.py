"""The rudders as actuators (SPEC §9): limits, servo lag, delay, dead band and quantisation.

:class:`RudderLimits` is the scenario's model of the two rudders; it is ideal by default (the
paper's rudders: no limit, no lag). The compiled functions below are the actuator's equations,
shared by the simulation loop (:mod:`auvsmc.sim.kernel`) and the real-time controller
(:mod:`auvsmc.interfaces.realtime`). Per rudder, at each controller sample, from the command
``delta_c``:

1. quantise: ``q = quantum round(delta_c / quantum)`` (skipped for ``quantum = 0``);
2. dead band: ``q = 0`` if ``|q| < dead_band``;
3. delay: ``u_k = q_(k - delay)`` (whole samples; 0 before the first command arrives);
4. saturate: ``u_k = clip(u_k, -max_angle, max_angle)``, held over the sample.

With ``time_constant = 0`` the rudder is ``u_k`` through the per-sample rate limit (as before
the servo existed, bit for bit). With ``time_constant = T > 0`` the servo position ``delta_a``
is a state, ``delta_a' = clip((u_k - delta_a) / T, -max_rate, max_rate)``, ``delta_a(0) = 0``,
integrated with the plant by the same RK4 at every stage (:func:`servo_rate`).
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, StrictInt, model_validator

from auvsmc._jit import jit_inline
from auvsmc.errors import InputError
from auvsmc.model.bounds import FromList, PositiveOrInfinite, StrictModel

__all__ = [
    "MAX_DELAY",
    "MIN_TIME_CONSTANT_STEPS",
    "RudderLimits",
    "apply_rate_limit",
    "command_to_input",
    "saturate",
    "servo_rate",
]

#: Longest transport delay of the rudders, in controller samples.
MAX_DELAY = 10_000
#: Shortest servo time constant, in RK4 steps ``h = ts / n_sub``. Far below the step (RK4 is
#: unstable beyond ``h / T = 2.79``) a servo is an ideal rudder, ``time_constant = 0``, that the
#: arithmetic cannot integrate: ``1 / T`` overflows for ``T`` near 1e-308.
MIN_TIME_CONSTANT_STEPS = 1e-3

NonNegative = Annotated[float, Field(ge=0)]
Delay = Annotated[StrictInt, Field(ge=0, le=MAX_DELAY)]


class RudderLimits(StrictModel):
    """The two rudders (stern ``s``, bow ``b``) as actuators (SPEC §9); default: ideal.

    Every field is a pair, one value per rudder. Time is in the scenario's unit: normalized
    (the paper's, SPEC §1) or seconds for an SI vehicle (SPEC §10b).

    Parameters
    ----------
    max_angle : (float, float)
        Saturation of the position (rad, > 0; ``inf``: none).
    max_rate : (float, float)
        Limit of the rudder's speed (rad per time unit, > 0; ``inf``: none). With an
        ideal servo a limit per sample, ``|delta_k - delta_k-1| <= max_rate Ts``.
    time_constant : (float, float)
        First-order servo time constant T (time: normalized or s, >= 0); 0: ideal, the rudder is
        the command.
    delay : (int, int)
        Transport delay of the command, whole controller samples (0 ... 10000).
    dead_band : (float, float)
        A command below this magnitude gives 0 (rad, >= 0, at most ``max_angle``).
    quantum : (float, float)
        The command is rounded to a multiple of this (rad, >= 0, at most ``max_angle``; 0:
        none).
    """

    max_angle: Annotated[tuple[PositiveOrInfinite, PositiveOrInfinite], FromList] = Field(
        (math.inf, math.inf),
        description="saturation of the rudder position, stern and bow (rad, > 0; inf: none)",
    )
    max_rate: Annotated[tuple[PositiveOrInfinite, PositiveOrInfinite], FromList] = Field(
        (math.inf, math.inf),
        description="limit of the rudder speed (rad per time unit, > 0; inf: none)",
    )
    time_constant: Annotated[tuple[NonNegative, NonNegative], FromList] = Field(
        (0.0, 0.0),
        description="first-order servo time constant T (time: normalized or s, >= 0; 0: ideal)",
    )
    delay: Annotated[tuple[Delay, Delay], FromList] = Field(
        (0, 0), description="transport delay of the command (whole controller samples, 0..10000)"
    )
    dead_band: Annotated[tuple[NonNegative, NonNegative], FromList] = Field(
        (0.0, 0.0), description="a command below this magnitude gives 0 (rad, 0..max_angle)"
    )
    quantum: Annotated[tuple[NonNegative, NonNegative], FromList] = Field(
        (0.0, 0.0), description="the command is rounded to a multiple of this (rad, 0..max_angle)"
    )

    @model_validator(mode="after")
    def _within_the_range(self) -> RudderLimits:
        for name in ("dead_band", "quantum"):
            for i, value in enumerate(getattr(self, name)):
                if value > self.max_angle[i]:
                    raise InputError(
                        f"{name}[{i}]: must be at most max_angle[{i}] = {self.max_angle[i]:g} "
                        f"rad, got {value:g}"
                    )
        return self

    @property
    def ideal(self) -> bool:
        """True without servo, delay, dead band and quantisation (only the limits apply)."""
        return (
            max(self.time_constant) == 0.0
            and max(self.delay) == 0
            and max(self.dead_band) == 0.0
            and max(self.quantum) == 0.0
        )

    def step_errors(self, ts: float, n_sub: int = 1) -> list[str]:
        """Servo time constants too small for the RK4 step ``h = ts / n_sub`` (empty: none):
        each must be 0 or at least :data:`MIN_TIME_CONSTANT_STEPS` ``h``."""
        shortest = MIN_TIME_CONSTANT_STEPS * ts / n_sub
        return [
            f"rudders.time_constant.{i}: must be 0 (an ideal servo) or at least "
            f"{shortest:g} = h / {1 / MIN_TIME_CONSTANT_STEPS:g} (h = ts / n_sub, the RK4 "
            f"step), got {tau:g}"
            for i, tau in enumerate(self.time_constant)
            if 0.0 < tau < shortest
        ]

    def sampling_warnings(self, ts: float, n_sub: int = 1) -> list[str]:
        """Reasons why the RK4 step is too coarse for the servo (empty: none).

        The servo's pole ``-1/T`` is integrated by RK4 at every stage with the step
        ``h = ts / n_sub``; below ``T = 2 h`` the step is a large part of the lag (RK4 loses
        accuracy, and it is unstable beyond ``h / T = 2.79``). The fix is a finer step: raise
        ``n_sub``.
        """
        h = ts / n_sub
        out = []
        for i, tau in enumerate(self.time_constant):
            if 0.0 < tau < 2.0 * h:
                out.append(
                    f"rudders.time_constant[{i}] = {tau:g} < 2 h = {2.0 * h:g} (RK4 step h = "
                    f"ts / n_sub): the servo is stiff for RK4 at this step; use n_sub >= "
                    f"{math.ceil(2.0 * ts / tau)}"
                )
        return out


@jit_inline
def saturate(value: float, limit: float) -> float:
    """``clip(value, -limit, limit)``."""
    return min(max(value, -limit), limit)


@jit_inline
def command_to_input(command: float, quantum: float, dead_band: float) -> float:
    """Steps 1-2 of the chain: the quantised command, zero inside the dead band."""
    q = command
    if quantum > 0.0:
        steps = command / quantum
        # A quantum finer than the float spacing (5e-324) can put command / quantum beyond the
        # float range: it rounds nothing a double holds, so the command stays as it is (the
        # product would be inf).
        if math.isfinite(steps):
            q = quantum * np.rint(steps)
    if abs(q) < dead_band:
        q = 0.0
    return q


@jit_inline
def apply_rate_limit(target: float, held: float, max_rate: float, ts: float) -> float:
    """The ideal rudder's per-sample rate limit from the previous angle ``held``."""
    return min(max(target, held - max_rate * ts), held + max_rate * ts)


@jit_inline
def servo_rate(servo_input: float, position: float, time_constant: float, max_rate: float) -> float:
    """``delta_a' = clip((u - delta_a) / T, -max_rate, max_rate)`` of the first-order servo."""
    return saturate((servo_input - position) / time_constant, max_rate)
