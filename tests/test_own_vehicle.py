"""Your own vehicle (issue 24 §3, SPEC §10c): coefficients in SI form, a tunnel thruster beside a
rudder, the checks of M, B and the straight-line stability, and the example through the CLI."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from auvsmc import controller, paper_scenario, simulate
from auvsmc.cli import main
from auvsmc.files import load
from auvsmc.model.coefficients import TABLE1, HydrodynamicCoefficients

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "own_vehicle.toml"
SI = {"units": "SI", "length": 2.0, "speed": 1.5}


def _own(**fields: object) -> HydrodynamicCoefficients:
    """Table 1 made dimensional at L = 2 m, with the bow input a thruster 0.7 m forward."""
    values = TABLE1.dimensional(2.0, 1025.0).model_dump()
    values.update({"Ydb": 1.0, "Ndb": 0.7})
    values.update(fields)
    return HydrodynamicCoefficients(**values)


def test_a_thrusters_force_does_not_grow_with_the_speed():
    # eqs. (3)-(4) multiply B by u²: the thruster's column of the loop's B is its force per
    # unit command over u², the rudder's is not.
    for u in (0.5, 1.5, 3.0):
        sc = paper_scenario(
            vehicle={**SI, "inputs": ["rudder", "thruster"]}, coefficients=_own(), surge_speed=u
        )
        rudder_only = paper_scenario(vehicle=SI, coefficients=_own(), surge_speed=u)
        b, b_rudder = np.array(sc.plant_coefficients.B), np.array(rudder_only.plant_coefficients.B)
        np.testing.assert_allclose(b[:, 1] * u**2, b_rudder[:, 1], rtol=1e-14)  # constant
        np.testing.assert_array_equal(b[:, 0], b_rudder[:, 0])


def test_at_one_metre_per_second_a_thruster_is_a_rudder_bit_for_bit():
    # u² = 1: the two kinds of input are the same equations, so the runs are identical.
    kinds = {"rudder": ["rudder", "rudder"], "thruster": ["rudder", "thruster"]}
    runs = {
        kind: simulate(
            paper_scenario(
                vehicle={**SI, "speed": 1.0, "inputs": inputs},
                coefficients=_own(),
                duration=2.0,
            ),
            controller("blc", lam=(0.5, 0.5), k=(0.2, 0.2)),
            seed=0,
        )
        for kind, inputs in kinds.items()
    }
    np.testing.assert_array_equal(runs["rudder"].y, runs["thruster"].y)
    assert runs["thruster"].spec.unit("delta_b") == "N"
    assert runs["rudder"].spec.unit("delta_b") == "rad"
    assert runs["thruster"].spec.titles["delta_b"] == "Bow thruster T_b"


def test_the_straight_line_stability_index_of_the_si_set_is_table1s():
    # C' = Yv' (Nr' - m' xG') - Nv' (Yr' - m'), computed here from Table 1's primes: the SI set
    # (Table 1 made dimensional) must give the same index back.
    h = TABLE1
    expected = h.Yv * (h.Nr - h.m * h.xG) - h.Nv * (h.Yr - h.m)
    sc = paper_scenario(vehicle={**SI, "inputs": ["rudder", "thruster"]}, coefficients=_own())
    check = sc.vehicle_check
    assert check.c_prime == pytest.approx(expected, rel=1e-12)
    assert check.stable and "stable" in check.lines()[0]
    unstable = paper_scenario(vehicle=SI, coefficients=_own(Nv=10.0 * _own().Nv))
    assert not unstable.vehicle_check.stable
    assert "unstable" in unstable.vehicle_check.lines()[0]


@pytest.mark.parametrize(
    ("fields", "inputs", "message"),
    [
        ({"Yvdot": 500.0}, None, "must be positive definite"),
        ({"Ndb": 0.0}, ["rudder", "thruster"], "coefficients.Ndb"),
        ({"Ydb": 0.0}, ["rudder", "thruster"], "coefficients.Ydb: a thruster must push"),
    ],
)
def test_a_vehicle_that_cannot_be_is_refused_with_the_field_named(fields, inputs, message):
    vehicle = {**SI, "inputs": inputs} if inputs else SI
    with pytest.raises(ValueError, match=re.escape(message)):
        paper_scenario(vehicle=vehicle, coefficients=_own(**fields))


def test_si_coefficients_need_an_si_vehicle_and_every_quantity():
    with pytest.raises(ValueError, match=re.escape("coefficients.form: 'SI' needs")):
        paper_scenario(coefficients=_own())
    with pytest.raises(ValueError, match=re.escape("coefficients.m: a set in SI form")):
        HydrodynamicCoefficients(form="SI", Iz=1.0)


def test_an_ill_conditioned_b_is_a_warning_that_states_the_condition_number():
    # The bow input almost a copy of the stern one: B nearly singular.
    own = _own(Ydb=25.0, Ndb=-19.0)
    sc = paper_scenario(vehicle=SI, coefficients=own)
    warning = sc.vehicle_check.warnings()
    assert warning and "condition number" in warning[0]
    assert sc.vehicle_check.b_condition > 1e3
    quiet = paper_scenario(vehicle=SI, coefficients=_own())
    assert quiet.vehicle_check.warnings() == []


def test_bad_vehicle_sections_of_a_file_give_one_line_errors(tmp_path, capsys):
    text = EXAMPLE.read_text().replace("Ndb = 0.7 ", "Ndb = 0.0 ")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "coefficients.Ndb" in err and "Traceback" not in err


def test_the_own_vehicle_example_runs_every_paper_law_through_the_commands(tmp_path, capsys):
    pytest.importorskip("optuna")
    assert main(["validate", str(EXAMPLE)]) == 0
    captured = capsys.readouterr()
    said = captured.out + captured.err
    assert "inputs rudder, thruster" in said and "straight line stable" in said
    out = tmp_path / "compare"
    assert main(["compare", str(EXAMPLE), "--out", str(out), "--format", "png"]) == 0
    table = (out / "metrics.md").read_text()
    for law in ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"):
        assert law in table
    assert "max abs Tb applied (N)" in table and "RMS e_y (m)" in table
    mc = tmp_path / "mc"
    assert main(["montecarlo", str(EXAMPLE), "--runs", "3", "--out", str(mc)]) == 0
    import pandas as pd

    frame = pd.read_parquet(mc)
    assert set(frame["controller"]) == {"asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"}
    assert (frame["status"] == "ok").all()
    tune = tmp_path / "tune"
    args = ["--trials", "2", "--samples", "2", "--holdout", "0"]
    assert main(["tune", str(EXAMPLE), "--out", str(tune), *args]) == 0
    best = load(tune / "best.toml")
    assert best.scenario.vehicle.inputs == ("rudder", "thruster")


def test_a_thruster_that_cannot_give_what_the_reference_needs_is_said_in_newtons():
    from auvsmc.model.actuators import RudderLimits
    from auvsmc.sim.feasibility import reference_feasibility

    sc = paper_scenario(
        vehicle={**SI, "inputs": ["rudder", "thruster"]},
        coefficients=_own(),
        rudders=RudderLimits(max_angle=(100.0, 1.0)),
    )
    found = reference_feasibility(sc)
    demand = next(d for d in found if d.field == "max_angle")
    assert demand.rudder == 1 and all(d.rudder == 1 for d in found)  # the stern rudder is free
    assert "bow thruster force of" in demand.message() and " N at t = " in demand.message()
    assert "rudders.max_angle.1 = 1 N allows" in demand.message()
