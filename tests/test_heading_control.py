"""Heading sliding-mode control and the two baseline autopilots (auvsmc.control.heading).

On the exact nominal plant (Nomoto or sway-yaw, integrated here by RK4 with the control
evaluated at every stage, i.e. continuous-time feedback) the surface obeys ``s' = R(s)`` for
the project's reaching laws; a non-positive input gain gives a NaN command; the baselines give
the same rudder sequence as their anchors' own code (tests/data/make_heading_anchors.py).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from auvsmc import controller
from auvsmc._jit import interpreted
from auvsmc.control import heading as hd
from auvsmc.control.laws import law_terms

DATA = Path(__file__).parent / "data"
LAM = 0.8

Plant = Callable[[float, float, float], tuple[float, float]]


def _law(name: str) -> tuple[int, tuple[float, ...], float]:
    ctrl = controller(name)
    state0 = ctrl.initial_state()
    c0 = float(state0[0]) if state0.size else 0.0
    return int(ctrl.law_id), tuple(float(x) for x in ctrl.padded_parameters()), c0


def _ref(t: float) -> tuple[float, float, float]:
    # psi_d = 0.3 sin(0.5 t): (psi_d, r_d, r_d').
    return 0.3 * math.sin(0.5 * t), 0.15 * math.cos(0.5 * t), -0.075 * math.sin(0.5 * t)


def _nomoto_plant(k: float, t: float) -> Plant:
    return lambda v, r, delta: (0.0, (k * delta - r) / t)


def _sway_yaw_plant(a: np.ndarray, b: np.ndarray) -> Plant:
    def f(v: float, r: float, delta: float) -> tuple[float, float]:
        return (
            a[0, 0] * v + a[0, 1] * r + b[0] * delta,
            a[1, 0] * v + a[1, 1] * r + b[1] * delta,
        )

    return f


def _closed_loop(
    surface: int, name: str, nominal: hd.HeadingNominal, plant: Plant, x0: tuple, t_end: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RK4 of ``(v, r, psi, z, c0)`` with the controller at every stage: t, states, s."""
    law, p, c0 = _law(name)
    h = 1e-3

    def rhs(t: float, x: np.ndarray) -> tuple[np.ndarray, float]:
        v, r, psi, z, c = x
        s, delta, c_rate, z_rate = hd.heading_command(
            surface, LAM, law, p, nominal, (v, r, psi), _ref(t), (z, c)
        )
        dv, dr = plant(v, r, delta)
        return np.array([dv, dr, r, z_rate, c_rate]), s

    n = round(t_end / h)
    xs, ss = np.empty((n + 1, 5)), np.empty(n + 1)
    x = np.array([*x0, 0.0, c0])
    for i in range(n + 1):
        k1, ss[i] = rhs(i * h, x)
        xs[i] = x
        k2, _ = rhs(i * h + h / 2, x + h / 2 * k1)
        k3, _ = rhs(i * h + h / 2, x + h / 2 * k2)
        k4, _ = rhs(i * h + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.arange(n + 1) * h, xs, ss


def _reach_ode(name: str, s0: float, t: np.ndarray) -> np.ndarray:
    """RK4 of ``s' = R(s)``, ``c0' = rate`` alone (the law on its first channel)."""
    law, p, c0 = _law(name)

    def f(y: np.ndarray) -> np.ndarray:
        reach, _, rate, _ = law_terms(law, y[0], 0.0, y[1], 0.0, p)
        return np.array([reach, rate])

    y, h, out = np.array([s0, c0]), t[1] - t[0], np.empty(t.size)
    for i in range(t.size):
        out[i] = y[0]
        k1 = f(y)
        k2 = f(y + h / 2 * k1)
        k3 = f(y + h / 2 * k2)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + f(y + h * k3))
    return out


def _reaching_phase(s: np.ndarray) -> np.ndarray:
    """Samples before ``s`` first comes within 5 % of ``|s(0)|`` of the surface: afterwards the
    discontinuous laws chatter (and RK4 steps across the switch), so s is not compared."""
    return np.cumprod(np.abs(s) > 0.05 * abs(s[0])).astype(bool)


NOMOTO = hd.nomoto_nominal(0.25, 1.0)
A_SY = np.array([[-0.8, -0.4], [0.15, -1.1]])
B_SY = np.array([0.2, 0.6])
SWAY_YAW = hd.sway_yaw_nominal(A_SY, B_SY)


@pytest.mark.parametrize("surface", [hd.SURFACE_PLAIN, hd.SURFACE_INTEGRAL])
def test_constant_rate_law_reaches_the_surface_in_s0_over_k(surface: int) -> None:
    t, _, s = _closed_loop(
        surface, "constant-rate", NOMOTO, _nomoto_plant(0.25, 1.0), (0.0, 0.3, 0.0), 0.2
    )
    k = controller("constant-rate").k[0]
    s0 = s[0]
    assert s0 > 0.0
    before = t < 0.9 * s0 / k
    np.testing.assert_allclose(s[before], s0 - k * t[before], atol=1e-9)
    t_cross = t[np.argmax(s <= 0.0)]
    assert abs(t_cross - s0 / k) <= 1e-3 + 1e-9  # within one RK4 step
    assert np.max(np.abs(s[t > 1.1 * s0 / k])) < 1e-2  # then held on the surface (chattering)


@pytest.mark.parametrize(
    "name", ["asmc", "blc", "constant-proportional", "power-rate", "exponential", "super-twisting"]
)
@pytest.mark.parametrize("surface", [hd.SURFACE_PLAIN, hd.SURFACE_INTEGRAL])
def test_the_surface_obeys_the_reaching_law_on_the_exact_nomoto_plant(
    surface: int, name: str
) -> None:
    t, _, s = _closed_loop(surface, name, NOMOTO, _nomoto_plant(0.25, 1.0), (0.0, 0.05, 0.02), 0.3)
    expected = _reach_ode(name, s[0], t)
    reaching = _reaching_phase(expected)
    assert reaching.sum() > 20
    np.testing.assert_allclose(s[reaching], expected[reaching], atol=1e-9)
    assert np.all(np.diff(np.abs(s[reaching])) < 0.0)  # monotone approach


def test_the_paper_law_drives_s_to_minus_eps_and_khat_never_decreases() -> None:
    _, x, s = _closed_loop(
        hd.SURFACE_INTEGRAL, "asmc", NOMOTO, _nomoto_plant(0.25, 1.0), (0.0, 1.0, 0.0), 3.0
    )
    eps = controller("asmc").eps
    assert np.all(np.diff(np.abs(s + eps)) <= 1e-12)
    assert np.all(np.diff(x[:, 4]) >= 0.0)
    assert abs(s[-1] + eps) < 0.5 * abs(s[0] + eps)


def test_blc_inside_its_layer_is_the_closed_form_exponential() -> None:
    t, _, s = _closed_loop(
        hd.SURFACE_PLAIN, "blc", NOMOTO, _nomoto_plant(0.25, 1.0), (0.0, 0.05, 0.0), 0.5
    )
    ctrl = controller("blc")
    assert abs(s[0]) < ctrl.phi
    # RK4 at h = 1e-3 on a rate of k / Phi = 80 1/s: its truncation error is ~1e-8.
    np.testing.assert_allclose(s, s[0] * np.exp(-ctrl.k[0] / ctrl.phi * t), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("surface", [hd.SURFACE_PLAIN, hd.SURFACE_INTEGRAL])
def test_sway_yaw_nominal_model_gives_the_same_identity(surface: int) -> None:
    t, _, s = _closed_loop(
        surface,
        "constant-proportional",
        SWAY_YAW,
        _sway_yaw_plant(A_SY, B_SY),
        (0.3, 0.1, -0.1),
        0.3,
    )
    expected = _reach_ode("constant-proportional", s[0], t)
    reaching = _reaching_phase(expected)
    assert reaching.sum() > 20
    np.testing.assert_allclose(s[reaching], expected[reaching], atol=1e-9)


@pytest.mark.parametrize("surface", [hd.SURFACE_PLAIN, hd.SURFACE_INTEGRAL])
@pytest.mark.parametrize("nominal", ["nomoto", "sway-yaw"])
def test_instantaneous_s_dot_equals_r_of_s_at_random_states(surface: int, nominal: str) -> None:
    # s' from the surface's own definition, the plant's r' under the command, vs R(s).
    rng = np.random.default_rng(3)
    law, p, _ = _law("bartoszewicz-1")
    model, plant = (
        (NOMOTO, _nomoto_plant(0.25, 1.0))
        if nominal == "nomoto"
        else (SWAY_YAW, _sway_yaw_plant(A_SY, B_SY))
    )
    c1, c2 = (LAM, 0.0) if surface == hd.SURFACE_PLAIN else (2 * LAM, LAM**2)
    for _ in range(20):
        v, r, psi, z, psi_d, r_d, r_d_dot = rng.uniform(-3.0, 3.0, 7)
        s, delta, _, _ = hd.heading_command(
            surface, LAM, law, p, model, (v, r, psi), (psi_d, r_d, r_d_dot), (z, 0.0)
        )
        e_psi = hd.wrap_angle(psi - psi_d)
        s_dot = plant(v, r, delta)[1] - r_d_dot + c1 * (r - r_d) + c2 * e_psi
        assert s_dot == pytest.approx(law_terms(law, s, 0.0, 0.0, 0.0, p)[0], abs=1e-12)


def test_the_integral_state_integrates_the_wrapped_heading_error() -> None:
    law, p, _ = _law("blc")
    for psi, psi_d in [(0.3, 0.1), (0.3 + 2 * math.pi, 0.1), (3.0, -3.0), (-0.2, 4 * math.pi)]:
        ref, x = (psi_d, 0.0, 0.0), (0.0, 0.0, psi)
        _, _, _, z_rate = hd.heading_command(
            hd.SURFACE_INTEGRAL, LAM, law, p, NOMOTO, x, ref, (0.0, 0.0)
        )
        assert z_rate == pytest.approx(math.remainder(psi - psi_d, 2 * math.pi), abs=1e-12)
        assert hd.heading_command(hd.SURFACE_PLAIN, LAM, law, p, NOMOTO, x, ref, (0.0, 0.0))[3] == 0
    # Along a closed-loop run: z(t) = ∫ psi~ dt (trapezoid of the samples, O(h^2)).
    t, x, _ = _closed_loop(
        hd.SURFACE_INTEGRAL, "blc", NOMOTO, _nomoto_plant(0.25, 1.0), (0.0, 0.1, 0.4), 1.0
    )
    e_psi = x[:, 2] - np.array([_ref(ti)[0] for ti in t])
    trapezoid = np.concatenate([[0.0], np.cumsum(0.5 * (e_psi[1:] + e_psi[:-1]) * np.diff(t))])
    np.testing.assert_allclose(x[:, 3], trapezoid, atol=1e-7)
    # The integral surface's z enters as lam^2 z.
    assert hd.heading_surface(hd.SURFACE_INTEGRAL, 0.0, 0.0, 0.0, 0.0, LAM, 2.0) == LAM**2 * 2.0


def test_wrap_angle_is_minus_pi_exclusive() -> None:
    assert hd.wrap_angle(math.pi) == math.pi
    assert hd.wrap_angle(-math.pi) == math.pi
    assert hd.wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert hd.wrap_angle(0.5 - 4 * math.pi) == pytest.approx(0.5)


@pytest.mark.parametrize(
    "model",
    [
        hd.nomoto_nominal(0.0, 1.0),
        hd.nomoto_nominal(-0.25, 1.0),
        hd.nomoto_nominal(0.25, 0.0),
        hd.nomoto_nominal(math.nan, 1.0),
        hd.sway_yaw_nominal(A_SY, [0.2, 0.0]),
        hd.sway_yaw_nominal(A_SY, [0.2, -0.6]),
    ],
)
def test_a_non_positive_input_gain_gives_a_nan_command(model: hd.HeadingNominal) -> None:
    law, p, _ = _law("constant-rate")
    s, delta, _, _ = hd.heading_command(
        hd.SURFACE_PLAIN, LAM, law, p, model, (0.0, 0.1, 0.2), (0.0, 0.0, 0.0), (0.0, 0.0)
    )
    assert math.isfinite(s)
    assert math.isnan(delta)
    assert not hd.nominal_gain_ok(model)
    assert hd.nominal_gain_ok(NOMOTO) and hd.nominal_gain_ok(SWAY_YAW)


def test_a_badly_shaped_sway_yaw_model_is_refused() -> None:
    with pytest.raises(ValueError, match="2x2"):
        hd.sway_yaw_nominal(np.eye(3), [0.0, 1.0])


def _anchor(name: str) -> dict:
    return json.loads((DATA / f"heading_anchor_{name}.json").read_text())


def _replay(step: Callable, params: tuple, anchor: dict, n: int) -> tuple[np.ndarray, list]:
    seq, st, deltas, states = anchor["inputs"], hd.AutopilotState(), [], []
    for k in range(n):
        delta, st = step(params, st, seq["psi"][k], seq["r"][k], seq["psi_ref"][k], anchor["h"])
        deltas.append(delta)
        states.append(st)
    return np.array(deltas), states


@pytest.mark.parametrize(
    ("name", "step", "params", "columns"),
    [
        ("integral_smc", hd.integral_smc_step, hd.IntegralSMCParams(), slice(0, 4)),
        ("mss_pid", hd.pid_heading_step, hd.MssPIDParams(), slice(1, 4)),
    ],
)
def test_the_baselines_equal_their_anchors_own_code(
    name: str, step: Callable, params: tuple, columns: slice
) -> None:
    anchor = _anchor(name)
    delta, states = _replay(step, params, anchor, len(anchor["delta"]))
    assert len(delta) == 500
    assert np.max(np.abs(delta - np.array(anchor["delta"]))) <= 1e-9
    for k, *stored in anchor["states"]:
        np.testing.assert_allclose(tuple(states[k])[columns], stored, rtol=0, atol=1e-12)
    # The anchor exercises both branches of the boundary layer and a 2 pi heading offset.
    assert np.ptp(delta) > 0.3


def test_the_published_gains_are_the_sources() -> None:
    deg = math.pi / 180.0
    pvs = hd.IntegralSMCParams()
    assert tuple(pvs) == (0.25, 1.0, 0.1, 0.1, 0.5, 0.05, 0.1, 1.0, 5 * deg)
    assert pvs._asdict() == pytest.approx(_anchor("integral_smc")["gains"], abs=0)
    mss = hd.MssPIDParams()
    assert tuple(mss) == (0.25, 1.0, 0.1, 0.1, 0.5, 0.0, 0.1, 1.0, 5 * deg, 20 * deg)
    assert mss._asdict() == pytest.approx(_anchor("mss_pid")["gains"], abs=0)
    assert "c717e073" in pvs.source and "integralSMC" in pvs.source
    assert "SIMremus100.m" in mss.source and "736a3d12" in mss.source


def test_compiled_and_interpreted_paths_agree() -> None:
    law, p, c0 = _law("asmc")
    args = (hd.SURFACE_INTEGRAL, LAM, law, p, SWAY_YAW, (0.1, 0.2, 0.3), _ref(1.0), (0.05, c0))
    assert interpreted(hd.heading_command)(*args) == pytest.approx(hd.heading_command(*args))
    for name, step, params in [
        ("integral_smc", hd.integral_smc_step, hd.IntegralSMCParams()),
        ("mss_pid", hd.pid_heading_step, hd.MssPIDParams()),
    ]:
        anchor = _anchor(name)
        compiled, _ = _replay(step, params, anchor, 60)
        python, _ = _replay(interpreted(step), params, anchor, 60)
        np.testing.assert_allclose(python, compiled, rtol=0, atol=1e-12)
