"""Cross-flow drag, the d1, d2 of eqs. (1)-(2) dropped by Remark 1 (SPEC §10).

Reference values are independent of the code under test: the limits in closed form, the
antiderivative of ``w|w|`` (divided by ``r``, unlike the code's midpoint form), scipy's
adaptive quadrature, and ``numpy.linalg.solve`` on eqs. (1)-(2) written out.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from tests.episodes import policy_episode
from tests.in_process import cli

from auvsmc import controller, paper_scenario, simulate
from auvsmc.model.coefficients import TABLE1
from auvsmc.model.drag import NO_DRAG, CrossFlowDrag, cross_flow_drag, hull_integrals
from auvsmc.model.inputs import TABLE_COEF
from auvsmc.model.plant import NO_FORCING, plant_derivative
from auvsmc.sim.kernel_inputs import SampleSetup, TimeInputs
from auvsmc.sim.sample_step import StagePlant, _derivative, plant_only, servo_model

ON = CrossFlowDrag(scale=1.0)
#: The default hull as a two-point table: the Gauss–Legendre path on the closed form's hull.
ON_TABLE = CrossFlowDrag(scale=1.0, h_table=((-0.5, 0.1), (0.5, 0.1)))
#: A tapered hull (nose and tail thinner), for the quadrature against scipy.
TAPERED = CrossFlowDrag(
    scale=1.0, h_table=((-0.5, 0.02), (-0.3, 0.1), (0.1, 0.12), (0.4, 0.08), (0.5, 0.0))
)

#: (v, r) with the cross-flow's root inside the hull, outside it, at its ends, and r tiny or 0.
POINTS = [
    (0.3, 1.0),
    (0.1, -3.0),
    (-0.4, 0.5),
    (0.2, 1e-9),
    (-0.2, -1e-300),
    (0.7, 0.0),
    (0.0, 2.0),
    (0.0, -0.7),
    (0.25, -0.5),  # root exactly at the nose
    (5.8, 12.0),  # the paper's manoeuvre reaches |v| ~ 6
]


@pytest.mark.parametrize(("v", "r"), POINTS)
def test_closed_form_equals_gauss_legendre(v: float, r: float) -> None:
    closed = np.array(cross_flow_drag(v, r, ON))
    gauss = np.array(cross_flow_drag(v, r, ON_TABLE))
    np.testing.assert_allclose(gauss, closed, rtol=0, atol=1e-10 * max(1.0, v * v + r * r))


@pytest.mark.parametrize("v", [0.3, -1.2, 4.0])
def test_pure_sway_limit(v: float) -> None:
    # r = 0: Y = -Cd L h v|v| (L = 1), N = 0 on the hull symmetric about the origin.
    for hull in (ON, ON_TABLE):
        y, n = cross_flow_drag(v, 0.0, hull)
        assert y == pytest.approx(-0.5 * 1.0 * 0.1 * v * abs(v), rel=1e-14)
        assert n == pytest.approx(0.0, abs=1e-16)


@pytest.mark.parametrize("r", [0.5, -2.0, 9.0])
def test_pure_yaw_limit(r: float) -> None:
    # v = 0 on [-L/2, L/2]: N = -Cd h (L^4/32) r|r|, Y = 0.
    for hull in (ON, ON_TABLE):
        y, n = cross_flow_drag(0.0, r, hull)
        assert n == pytest.approx(-0.5 * 0.1 * r * abs(r) / 32.0, rel=1e-13)
        assert y == pytest.approx(0.0, abs=1e-16)


def _antiderivative(v: float, r: float, a: float, b: float) -> tuple[float, float]:
    # ∫ w|w| dx = [w²|w| / (3r)], ∫ x w|w| dx = [(w³|w|/4 - v w²|w|/3) / r²]: both continuous
    # across the root, so no split is needed here (an independent route to the same numbers).
    def g0(x: float) -> float:
        w = v + x * r
        return w * w * abs(w) / (3.0 * r)

    def g1(x: float) -> float:
        w = v + x * r
        return (w**3 * abs(w) / 4.0 - v * w * w * abs(w) / 3.0) / (r * r)

    return g0(b) - g0(a), g1(b) - g1(a)


@pytest.mark.parametrize(("v", "r"), [p for p in POINTS if abs(p[1]) > 0.1])
def test_closed_form_against_the_antiderivative(v: float, r: float) -> None:
    i0, i1 = _antiderivative(v, r, -0.5, 0.5)
    y, n = cross_flow_drag(v, r, ON)
    assert y == pytest.approx(-0.05 * i0, rel=1e-12, abs=1e-15)
    assert n == pytest.approx(-0.05 * i1, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize(("v", "r"), POINTS)
def test_gauss_legendre_on_a_table_against_scipy(v: float, r: float) -> None:
    xs, hs = np.array(TAPERED.h_table).T

    def h(x: float) -> float:
        return float(np.interp(x, xs, hs))

    breaks = list(xs[1:-1]) + ([-v / r] if r != 0.0 and -0.5 < -v / r < 0.5 else [])
    options = {"points": breaks, "epsabs": 1e-14, "epsrel": 1e-12, "limit": 200}
    i0 = quad(lambda x: h(x) * (v + x * r) * abs(v + x * r), -0.5, 0.5, **options)[0]
    i1 = quad(lambda x: h(x) * x * (v + x * r) * abs(v + x * r), -0.5, 0.5, **options)[0]
    got = hull_integrals(v, r, TAPERED.packed())
    np.testing.assert_allclose(got, (i0, i1), rtol=1e-10, atol=1e-14)


def test_compiled_derivative_solves_equations_1_and_2_with_the_drag() -> None:
    """The RK4 stage's right-hand side with drag = eqs. (1)-(2) with d1, d2, solved through M."""
    sc = paper_scenario(
        noise=False,
        disturbance=False,
        variation=False,
        coefficients="table1",
        drag=CrossFlowDrag(scale=2.5, cd=0.7, h=0.12),
    )
    p = sc.packed
    times = TimeInputs(p.table, p.ref_table, np.zeros((1, 5)), p.ts, p.n_sub)
    servo = servo_model(p.time_constant, p.rate_max)
    setup = SampleSetup(times, p.ts, servo, p.drag)
    h = TABLE1
    mass = np.array([[h.m - h.Yvdot, h.m * h.xG - h.Yrdot], [h.m * h.xG - h.Nvdot, h.Iz - h.Nrdot]])
    u = 3.0
    rng = np.random.default_rng(7)
    for _ in range(5):
        v, r, psi = rng.normal(size=3) * (1.5, 2.0, 0.5)
        ds, db = rng.normal(size=2) * 0.2
        i0, i1 = _antiderivative(v, r, -0.5, 0.5)
        scale_cd_h = 2.5 * 0.7 * 0.12
        rhs = np.array(
            [
                h.Yds * ds * u * u + h.Ydb * db * u * u + h.Yv * u * v + (h.Yr - h.m) * u * r,
                h.Nds * ds * u * u
                + h.Ndb * db * u * u
                + h.Nv * u * v
                + (h.Nr - h.m * h.xG) * u * r,
            ]
        ) + np.array([-scale_cd_h * i0, -scale_cd_h * i1])  # -d1, -d2 of (1)-(2)
        want = np.linalg.solve(mass, rhs)
        z = (v, r, psi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        tables = setup.times
        got = _derivative(
            tables.table,
            tables.ref_table,
            0,
            z,
            (ds, db),
            (0.0,) * 5,
            plant_only(),
            StagePlant(setup.drag),
        )
        np.testing.assert_allclose(got[:2], want, rtol=1e-12, atol=1e-12)
        # Only v' and r' change: the kinematics (5)-(7) are those without drag.
        coef = tuple(p.table[0, TABLE_COEF : TABLE_COEF + 8])
        plain = plant_derivative(v, r, psi, (ds, db), coef, u, NO_FORCING)
        assert got[2:5] == plain[2:5]


def test_off_is_the_paper_model() -> None:
    # scale = 0 packs no drag at all (whatever the hull and the controller's view), so the
    # kernel takes the paper's path: the runs are bit-identical.
    quiet = CrossFlowDrag(scale=0.0, cd=3.0, h=0.4, controller="nominal")
    assert quiet.packed() is NO_DRAG
    base = paper_scenario(duration=2.0)
    assert base.drag.packed() is NO_DRAG
    a = simulate(base, controller("asmc"), seed=0)
    b = simulate(paper_scenario(duration=2.0, drag=quiet), controller("asmc"), seed=0)
    for name in a.signals:
        assert np.array_equal(a.signals[name], b.signals[name], equal_nan=True), name


def _surface_gap(ts: float, view: str) -> float:
    # Largest |S - S_ref| over 2 s of the clean nominal plant with drag (scale 3), S_ref the
    # surfaces of the same run without drag.
    clean = {"noise": False, "disturbance": False, "variation": False, "duration": 2.0, "ts": ts}
    ref = simulate(paper_scenario(**clean), controller("asmc"), seed=0).signals
    drag = CrossFlowDrag(scale=3.0, controller=view)
    got = simulate(paper_scenario(**clean, drag=drag), controller("asmc"), seed=0).signals
    return max(float(np.max(np.abs(got[s] - ref[s]))) for s in ("s_1", "s_2"))


def test_a_controller_that_models_the_drag_keeps_s_dot_equal_to_r() -> None:
    """On the exact nominal plant S' = R(S) (SPEC §2): with the drag in the plant, a controller
    that models it keeps the surfaces of the drag-free run up to the zero-order hold's error
    (first order in Ts: it holds the drag of t_k over the sample); one that does not, does not.
    """
    unmodelled = _surface_gap(1e-3, "unmodelled")
    coarse, fine = _surface_gap(1e-3, "nominal"), _surface_gap(2.5e-4, "nominal")
    assert unmodelled > 1.0
    assert coarse < 0.02
    assert 3.5 < coarse / fine < 4.5  # O(Ts): the hold, not a model mismatch


BAD = {
    "cd = -1.0": "drag.cd: Input should be greater than or equal to 0",
    "scale = -0.5": "drag.scale: Input should be greater than or equal to 0",
    "h_table = [[-0.5, 0.1], [0.3, 0.1], [0.2, 0.1], [0.5, 0.1]]": (
        "drag.h_table.2: x must increase (after 0.3), got 0.2: the table is out of order"
    ),
    "h_table = [[-0.5, 0.1], [0.7, 0.1]]": (
        "drag.h_table.1: x must be on the hull [x_tail, x_nose] = [-0.5, 0.5], got 0.7"
    ),
    "h_table = [[-0.4, 0.1], [0.5, 0.1]]": "drag.h_table: must run from x_tail = -0.5",
    "h_table = [[-0.5, -0.1], [0.5, 0.1]]": "drag.h_table.0: h must be in 0..1000, got -0.1",
    "h = 0.2\nh_table = [[-0.5, 0.1], [0.5, 0.1]]": "drag.h: give the constant h or h_table",
    "x_nose = -0.6": "drag.x_nose: must be greater than x_tail = -0.5, got -0.6",
    'controller = "full"': "drag.controller: Input should be 'unmodelled' or 'nominal'",
    # the default hull is the paper's vehicle's: a normalized file names the hull it means
    "scale = 2.0": "drag.h: a normalized file that turns the drag on gives its hull",
}


@pytest.mark.parametrize("line", list(BAD))
def test_bad_drag_section_one_line_error_nothing_written(tmp_path, line: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(f"duration = 0.01\n[drag]\n{line}\n[controllers.asmc]\n")
    out = tmp_path / "out.csv"
    code, _, err = cli("run", str(path), "--out", str(out))
    assert code == 2
    assert BAD[line] in err
    assert sum(BAD[line] in row for row in err.splitlines()) == 1
    assert "1 error" in err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_a_drag_section_is_read(tmp_path) -> None:
    path = tmp_path / "drag.toml"
    path.write_text(
        "[drag]\nscale = 2.0\ncontroller = 'nominal'\n"
        "h_table = [[-0.5, 0.05], [0.0, 0.1], [0.5, 0.05]]\n[controllers.asmc]\n"
    )
    code, _, err = cli("validate", str(path))
    assert code == 0, err


@pytest.mark.parametrize("view", ["unmodelled", "nominal"])
def test_the_gymnasium_plant_has_the_drag(view: str) -> None:
    """The environment's plant is the simulation's (SPEC §10a "Everywhere"): a controller as a
    policy on a plant with drag reproduces simulate to 1e-9, and models the drag as the
    simulation's controller does."""
    pytest.importorskip("gymnasium", reason="needs the 'gym' extra")
    from auvsmc.interfaces.envs import ControllerPolicy, HorizontalPlaneTrackingEnv

    sc = paper_scenario(duration=1.0, drag=CrossFlowDrag(scale=2.0, controller=view))
    res = simulate(sc, controller("asmc"), seed=5)
    assert not np.array_equal(
        res.y, simulate(paper_scenario(duration=1.0), controller("asmc"), seed=5).y
    )
    env = HorizontalPlaneTrackingEnv(sc)
    ys, _ = policy_episode(env, ControllerPolicy(controller("asmc"), env), 5)
    np.testing.assert_allclose(ys, res.y, rtol=0, atol=1e-9)


def test_an_h_table_has_at_most_16_points() -> None:
    xs = np.linspace(-0.5, 0.5, 17)
    with pytest.raises(ValueError, match=r"h_table: needs 2 to 16 points \[x, h\], got 17"):
        CrossFlowDrag(h_table=[(float(x), 0.1) for x in xs])
    CrossFlowDrag(scale=1.0, h_table=[(float(x), 0.1) for x in np.linspace(-0.5, 0.5, 16)])


@pytest.mark.parametrize("view", ["unmodelled", "nominal"])
def test_the_python_engine_runs_the_same_drag(view: str) -> None:
    # One source of truth: the interpreted engine runs the drag's plain-Python forms.
    sc = paper_scenario(duration=0.05, drag=CrossFlowDrag(scale=3.0, controller=view))
    a = simulate(sc, controller("asmc"), seed=1)
    b = simulate(sc, controller("asmc"), seed=1, engine="python")
    for name in ("v", "r", "y", "delta_b"):
        np.testing.assert_allclose(b.signals[name], a.signals[name], rtol=1e-12, atol=1e-12)


def test_validate_says_when_the_drag_is_on(tmp_path) -> None:
    on, off = tmp_path / "on.toml", tmp_path / "off.toml"
    on.write_text(
        'duration = 1.0\n[controllers.blc]\n[drag]\nscale = 2\nh = 0.1\ncontroller = "nominal"\n'
    )
    off.write_text("duration = 1.0\n[controllers.blc]\n")
    code, out, err = cli("validate", str(on))
    assert code == 0 and "cross-flow drag x2, nominal by the controller" in out + err
    code, out, err = cli("validate", str(off))
    assert code == 0 and "drag" not in out + err  # the paper's model: nothing to say
