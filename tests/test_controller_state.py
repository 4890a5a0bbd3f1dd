"""The loop's controller state (SPEC §4 step 4), checked with plug-in laws of known rates.

The state moves by forward Euler, ``c_{k+1} = c_k + Ts c'(S_k)``, or, in continuous mode, is
integrated with the plant; a controller with fewer than two states sees 0 in the entries it
does not name (``SlidingModeController.reach``). Each law below has a constant rate, so the
state at ``t_k = k Ts`` is ``k Ts`` times that rate in both modes, and every entry beyond
``state_names`` stays 0 even though the law reports a rate for it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import auvsmc
from auvsmc.control.laws import ADAPT_CONTINUOUS

TS = 0.01
RATES = (1.0, 5.0)


class ConstantRate(auvsmc.SlidingModeController):
    """``R = -S``; the state grows at :data:`RATES`; records the state that reach() sees."""

    state_names: tuple[str, ...] = ("K",)

    def reach(self, s, state):  # type: ignore[no-untyped-def]
        SEEN.append((float(state[0]), float(state[1])))
        return (-s[0], -s[1])

    def rate(self, s, state):  # type: ignore[no-untyped-def]
        return RATES


class Stateless(ConstantRate):
    state_names: tuple[str, ...] = ()


class Continuous(ConstantRate):
    @property
    def adaptation_mode(self) -> int:
        return ADAPT_CONTINUOUS


SEEN: list[tuple[float, float]] = []


def _run(law: auvsmc.SlidingModeController) -> auvsmc.SimulationResult:
    SEEN.clear()
    sc = auvsmc.paper_scenario(noise=False, disturbance=False, variation=False, duration=0.1, ts=TS)
    res = auvsmc.simulate(sc, law, seed=0)
    assert res.status == "ok", res.message
    return res


def test_a_stateless_law_sees_zero_state_whatever_rate_it_reports() -> None:
    _run(Stateless())
    assert len(SEEN) == 11 and set(SEEN) == {(0.0, 0.0)}


@pytest.mark.parametrize("law", [ConstantRate, Continuous])
def test_one_state_grows_at_its_rate_and_the_unnamed_entry_stays_zero(law: type) -> None:
    res = _run(law())
    k_ts = np.arange(11) * TS
    np.testing.assert_allclose(res["K"], RATES[0] * k_ts, rtol=1e-12, atol=1e-15)
    assert all(seen[1] == 0.0 for seen in SEEN)
    if law is ConstantRate:  # one reach() per sample, at t_k, with c_k = k Ts
        np.testing.assert_allclose([seen[0] for seen in SEEN], RATES[0] * k_ts, atol=1e-15)


def test_plugin_laws_run_with_the_jit_disabled() -> None:
    # NUMBA_DISABLE_JIT=1 (numba's debugging switch, and the mode of tests/mutants.py) makes
    # every kernel a plain function; a plug-in law must still reach the loop's callees (it
    # did not: the loop called the built-in dispatcher with the plug-in's id and got NaN).
    code = textwrap.dedent(
        """
        import auvsmc

        class Grow(auvsmc.SlidingModeController):
            state_names: tuple[str, ...] = ("K",)

            def reach(self, s, state):
                return (-s[0], -s[1])

            def rate(self, s, state):
                return (1.0, 5.0)

        sc = auvsmc.paper_scenario(
            noise=False, disturbance=False, variation=False, duration=0.1, ts=0.01
        )
        res = auvsmc.simulate(sc, Grow(), seed=0)
        print(res.status, f"{res['K'][-1]:.12g}")
        """
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["ok", "0.1"], done.stdout
