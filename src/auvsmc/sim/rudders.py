"""The rudders' actuator model at a controller sample (SPEC §9), for the loop and the adapters.

:func:`actuator_step` turns the law's command of both rudders into what is held over the
sample: quantisation, dead band, the delay line, saturation, then the ideal rudder's rate
limit or, for a servo, its input (the servo position is integrated with the plant by
:func:`auvsmc.sim.kernel.integrate_sample`). The simulation loop, the real-time controller,
the Gymnasium environment and the python-control system all call it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auvsmc._jit import jit_inline
from auvsmc.model.actuators import apply_rate_limit, command_to_input, saturate
from auvsmc.sim.kernel_inputs import LimitInputs

__all__ = ["actuator_step", "one_rudder"]


@jit_inline
def _rudder_input(
    command: float, k: int, queue: NDArray[np.float64], rudder: int, limits: LimitInputs
) -> tuple[float, bool]:
    # Steps 1-4 of the chain: the quantised, dead-banded command goes into the delay line
    # (a ring buffer of queue.shape[0] > delay rows; a run's queue has a row per sample), and
    # the one of `delay` samples earlier (0 before the first arrives) is saturated.
    rows = queue.shape[0]
    queue[k % rows, rudder] = command_to_input(
        command, limits.quantum[rudder], limits.dead_band[rudder]
    )
    delay = limits.delay[rudder]
    delayed = queue[(k - delay) % rows, rudder] if k >= delay else 0.0
    return saturate(delayed, limits.delta_max[rudder]), not abs(delayed) <= limits.delta_max[rudder]


@jit_inline
def one_rudder(
    command: float,
    k: int,
    queue: NDArray[np.float64],
    rudder: int,
    limits: LimitInputs,
    previous: float,
    position: float,
    ts: float,
) -> tuple[float, float, bool]:
    held, clipped = _rudder_input(command, k, queue, rudder, limits)
    tau, max_rate = limits.time_constant[rudder], limits.rate_max[rudder]
    if tau > 0.0:
        # A servo: it follows the held input; its rate clip binds now if |u - delta_a| / T is
        # beyond max_rate.
        return held, position, clipped or abs(held - position) > max_rate * tau
    applied = apply_rate_limit(held, previous, max_rate, ts)
    return applied, applied, clipped or applied != held


@jit_inline
def actuator_step(
    command: tuple[float, float],
    k: int,
    queue: NDArray[np.float64],
    limits: LimitInputs,
    previous: tuple[float, float],
    position: tuple[float, float],
    ts: float,
) -> tuple[float, float, float, float, bool, bool]:
    """The rudders' actuator model at controller sample ``k`` (SPEC §9), both rudders.

    Parameters
    ----------
    command
        The law's command ``(delta_c_s, delta_c_b)``.
    k, queue
        The sample index and the delay line (written at row ``k mod rows``).
    limits
        The actuator model.
    previous
        The ideal rudders' angles of the previous sample (where their rate limit starts).
    position
        The servo positions at ``t_k`` (read for a rudder with a servo only).
    ts
        The sample time.

    Returns
    -------
    (held_s, held_b, act_s, act_b, limited_s, limited_b)
        What is held over the sample (an ideal rudder's angle; a servo's input ``u_k``), the
        rudder positions at ``t_k``, and whether a limit acts on each rudder.
    """
    held_s, act_s, lim_s = one_rudder(command[0], k, queue, 0, limits, previous[0], position[0], ts)
    held_b, act_b, lim_b = one_rudder(command[1], k, queue, 1, limits, previous[1], position[1], ts)
    return held_s, held_b, act_s, act_b, lim_s, lim_b
