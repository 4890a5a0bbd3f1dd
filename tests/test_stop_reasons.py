"""Every stop reason of a run (SPEC §4-§5), on both engines: status, failure time, message.

A run stops ``singular`` when ``|cos psi_m| < tol`` at a sample, or when ``cos psi_m`` changed
sign between two samples although ``|cos psi_m| >= tol`` at both (the heading jumped across
+-pi/2 within one sample); it stops ``diverged`` when the state is not finite or beyond the
divergence bound. Each case is constructed so that the reason is known in advance, and the
kept signals are checked against it with plain numpy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsmc import ParameterVariation, SamplingWarning, controller, paper_scenario, simulate
from auvsmc.model.actuators import RudderLimits
from auvsmc.model.parts import InitialState
from auvsmc.sim.workspace import Workspace

ENGINES = ["compiled", "python"]
STATE = ("v", "r", "psi", "x_n", "y")


def _run(engine: str, name: str = "asmc", **fields: object):  # type: ignore[no-untyped-def]
    sc = paper_scenario(noise=False, disturbance=False, variation=False, **fields)
    return simulate(sc, controller(name), seed=0, engine=engine)


@pytest.mark.parametrize("engine", ENGINES)
def test_heading_at_pi_over_2_stops_at_t0(engine: str) -> None:
    res = _run(engine, duration=1.0, initial_state=InitialState(psi=math.pi / 2))
    assert res.status == "singular"
    assert res.failure_time == 0.0 and len(res) == 1
    assert f"|cos psi_m| = {abs(math.cos(math.pi / 2)):.6g} < 0.001" in res.message
    assert "singular at t = 0:" in res.message
    assert res.failure_state is not None and res.failure_state["psi"] == math.pi / 2
    # The rudder of the failed sample is not applied (NaN), the sliding variables are logged.
    assert np.isnan(res.delta_s[-1]) and np.isfinite(res.s_1[-1])


@pytest.mark.parametrize("engine", ENGINES)
def test_heading_turning_into_the_tolerance_band_stops_there(engine: str) -> None:
    # A yaw rate of 20 turns psi from 0 towards pi/2 in steps of about 0.02 rad per sample:
    # it lands inside the band |cos psi| < 0.05 (0.1 rad wide) before it can cross it.
    tol = 0.05
    res = _run(
        engine,
        "constant-rate",
        duration=0.5,
        ts=1e-3,
        singular_tol=tol,
        initial_state=InitialState(r=20.0, psi=0.0),
    )
    assert res.status == "singular", res.message
    cos = np.cos(res.psi_m)
    assert abs(cos[-1]) < tol
    assert np.all(np.abs(cos[:-1]) >= tol) and np.all(cos[:-1] > 0)
    assert res.failure_time == pytest.approx((len(res) - 1) * 1e-3, abs=1e-12)
    assert res.failure_time > 0.0
    assert f"singular at t = {res.failure_time:g}: |cos psi_m| = {abs(cos[-1]):.6g}" in (
        res.message
    )


@pytest.mark.parametrize("engine", ENGINES)
def test_heading_jumping_across_pi_over_2_within_a_sample_stops(engine: str) -> None:
    # A yaw rate of 20 with Ts = 0.1: psi goes from 0 to about 1.6 in one sample, beyond pi/2,
    # with |cos psi_m| >= tol at both samples; only the sign change of cos reveals it.
    ts = 0.1
    res = _run(
        engine, "constant-rate", duration=2.0, ts=ts, initial_state=InitialState(r=20.0, psi=0.0)
    )
    assert res.status == "singular", res.message
    cos = np.cos(res.psi_m)
    assert len(res) == 2 and cos[0] > 0 > cos[1]
    assert np.all(np.abs(cos) >= 1e-3), "both samples are outside the tolerance band"
    assert res.failure_time == pytest.approx(ts)
    assert "cos psi_m changed sign since t = 0 " in res.message
    assert f"-> {res.psi_m[-1]:.6g} crossed +-pi/2" in res.message
    assert res.failure_state is not None
    assert res.failure_state["psi"] == pytest.approx(float(res.psi[-1]))


@pytest.mark.parametrize("engine", ENGINES)
def test_crossing_back_from_the_other_side_stops_too(engine: str) -> None:
    # Start beyond pi/2 (cos < 0) turning back; the crossing happens in the second sample, so
    # the check compares with the sign of the previous sample, not only with t = 0.
    ts = 0.1
    res = _run(
        engine,
        "constant-rate",
        duration=2.0,
        ts=ts,
        initial_state=InitialState(r=-10.0, psi=2.6),
    )
    assert res.status == "singular", res.message
    cos = np.cos(res.psi_m)
    assert len(res) == 3 and cos[0] < 0 and cos[1] < 0 < cos[2]
    assert np.all(np.abs(cos) >= 1e-3)
    assert res.failure_time == pytest.approx(2 * ts)
    assert "cos psi_m changed sign since t = 0.1 " in res.message


@pytest.mark.parametrize("engine", ENGINES)
def test_non_finite_state_stops_diverged(engine: str) -> None:
    # A BLC gain of 1e308 (every input within its validated range) makes rudders of about
    # 1e308: the RK4 weighted sum of the stage slopes overflows, so the state becomes inf/NaN
    # within the first sample; it never exceeds the bound as a finite number. The interpreted
    # engine used to raise numpy's overflow RuntimeWarning here (an error under -W error).
    bound = 1e100
    sc = paper_scenario(
        noise=False, disturbance=False, variation=False, duration=1.0, divergence_bound=bound
    )
    with pytest.warns(SamplingWarning, match="k Ts / Phi"):
        res = simulate(sc, controller("blc", k=(1e308, 1e308)), seed=0, engine=engine)
    assert res.status == "diverged"
    assert res.failure_state is not None
    assert not all(math.isfinite(x) for x in res.failure_state.values())
    kept = np.column_stack([res[n] for n in STATE])
    assert np.isfinite(kept).all(), "the samples before the failure are finite and kept"
    assert res.failure_time == pytest.approx(len(res) * 1e-3)
    assert f"diverged at t = {res.failure_time:g}" in res.message
    assert "not finite" in res.message and "nan" in res.message.lower()
    assert f"samples up to t = {res.t[-1]:g} kept" in res.message


@pytest.mark.parametrize("engine", ENGINES)
def test_state_beyond_the_bound_stops_diverged(engine: str) -> None:
    bound = 1.0
    res = _run(engine, duration=1.0, ts=1e-3, divergence_bound=bound)
    assert res.status == "diverged"
    kept = np.column_stack([res[n] for n in STATE])
    assert np.all(np.abs(kept) <= bound), "every kept sample is within the bound"
    assert res.failure_state is not None
    worst = max(abs(x) for x in res.failure_state.values())
    assert math.isfinite(worst) and worst > bound
    assert res.failure_time == pytest.approx(float(res.t[-1]) + 1e-3)
    assert f"diverged at t = {res.failure_time:g}" in res.message
    assert f"beyond {bound:g}" in res.message


@pytest.mark.parametrize("engine", ENGINES)
def test_ok_run_has_no_failure(engine: str) -> None:
    res = _run(engine, duration=0.05, ts=1e-3)
    assert res.status == "ok" and res.failure_time is None and res.failure_state is None
    assert res.message.endswith("reached t = 0.05")


def test_both_engines_stop_at_the_same_sample() -> None:
    cases = [
        {"initial_state": InitialState(r=20.0, psi=0.0), "ts": 0.1, "duration": 2.0},
        {"divergence_bound": 1.0, "ts": 1e-3, "duration": 1.0},
    ]
    for fields in cases:
        a = _run("compiled", "constant-rate", **fields)
        b = _run("python", "constant-rate", **fields)
        assert (a.status, a.failure_time, a.message) == (b.status, b.failure_time, b.message)


# A still true plant: every a_ij, b_ij times 1 + offset = 0 (eq. (39) with a/p = 0) and no
# disturbance, so v' = r' = 0 exactly: v, r and psi keep their initial values to the bit, and
# x_n, y move at the constant speeds u cos psi - v sin psi, u sin psi + v cos psi (eqs. (6)-(7)).
# The controller keeps its nominal model; its rudders move nothing.
STILL_PLANT = ParameterVariation(amplitude=0.0, offset=-1.0)


def _still(engine: str, bound: float, ts: float, state: InitialState):  # type: ignore[no-untyped-def]
    sc = paper_scenario(
        noise=False,
        disturbance=False,
        variation=STILL_PLANT,
        duration=1.0,
        ts=ts,
        divergence_bound=bound,
        initial_state=state,
    )
    return simulate(sc, controller("constant-rate"), seed=0, engine=engine)


@pytest.mark.parametrize("engine", ENGINES)
def test_heading_beyond_the_bound_stops_diverged_with_its_state(engine: str) -> None:
    # psi = 7 rad (cos 7 = 0.75: not singular) is beyond the bound 6.9; v, r, x_n, y are not.
    ts, u, v, psi = 0.01, 3.0, 0.1, 7.0
    res = _still(engine, 6.9, ts, InitialState(v=v, r=0.0, psi=psi, x_n=0.5, y=-0.2))
    assert res.status == "diverged", res.message
    assert len(res) == 1 and res.failure_time == pytest.approx(ts)
    assert "beyond 6.9" in res.message
    state = res.failure_state
    assert state is not None
    assert (state["v"], state["r"], state["psi"]) == (v, 0.0, psi)
    x_dot = u * math.cos(psi) - v * math.sin(psi)
    y_dot = u * math.sin(psi) + v * math.cos(psi)
    assert state["x_n"] == pytest.approx(0.5 + ts * x_dot, rel=1e-12)
    assert state["y"] == pytest.approx(-0.2 + ts * y_dot, rel=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_state_exactly_at_the_bound_is_not_beyond_it(engine: str) -> None:
    # |psi| = 7 = the bound at every sample, to the bit; x_n and y stay below 7 up to t = 1.
    res = _still(engine, 7.0, 0.01, InitialState(v=0.1, r=0.0, psi=7.0))
    assert res.status == "ok", res.message
    assert np.all(res.psi == 7.0) and len(res) == 101


@pytest.mark.parametrize("engine", ENGINES)
def test_the_failed_sample_of_a_reused_workspace_gets_its_own_rudder_values(engine: str) -> None:
    # Batches reuse the output arrays (Workspace). At the sample where a run stops singular no
    # rudder is applied and no limit acts: the bow position is NaN, the stern servo is still at
    # rest (0) and both limit flags are 0, whatever the previous run left in those rows.
    rudders = RudderLimits(max_angle=(0.01, 0.01), time_constant=(0.05, 0.0))
    fields = {"noise": False, "disturbance": False, "variation": False, "duration": 0.1}
    workspace = Workspace()
    first = simulate(
        paper_scenario(rudders=rudders, **fields), controller("asmc"), seed=0,
        engine=engine, workspace=workspace,
    )  # fmt: skip
    assert first.status == "ok" and first.saturated_s[0] == first.saturated_b[0] == 1.0
    assert abs(first.delta_b_act[0]) == 0.01
    res = simulate(
        paper_scenario(rudders=rudders, initial_state=InitialState(psi=math.pi / 2), **fields),
        controller("asmc"), seed=0, engine=engine, workspace=workspace,
    )  # fmt: skip
    assert res.status == "singular" and len(res) == 1
    assert res.saturated_s[0] == 0.0 and res.saturated_b[0] == 0.0
    assert res.delta_s_act[0] == 0.0 and math.isnan(res.delta_b_act[0])
