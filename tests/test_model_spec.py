"""The model spec: the one owner of a family's names (auvsmc.model.spec, PAPER_SPEC)."""

from __future__ import annotations

import pickle

import pytest

from auvsmc import controller, paper_scenario, simulate
from auvsmc.files.fieldpaths import split
from auvsmc.model.parts import InitialState, Noise
from auvsmc.model.plant import PAPER_SPEC, STATE_NAMES
from auvsmc.model.spec import ModelSpec, register_spec, spec_of
from auvsmc.sim.families import family_named, family_of
from auvsmc.sim.metrics import summary_columns

# The paper family's metric columns as they were before the spec existed (a golden list that
# pins the refactor: study tables and tune objectives are keyed by these names).
PAPER_COLUMNS_BEFORE = (
    "status iae_y ise_y itae_y rms_y convergence_time_y iae_psi ise_psi itae_psi rms_psi "
    "convergence_time_psi reaching_time_s1 reaching_time_s2 effort_s max_abs_s max_rate_s "
    "chattering_s hf_share_s hf_amplitude_s effort_b max_abs_b max_rate_b chattering_b "
    "hf_share_b hf_amplitude_b k_hat_1_final k_hat_1_max k_hat_2_final k_hat_2_max "
    "chattering_s_act hf_share_s_act hf_amplitude_s_act chattering_b_act hf_share_b_act "
    "hf_amplitude_b_act saturated_s saturated_b"
).split()


def test_the_paper_spec_names_what_the_paper_run_returns() -> None:
    res = simulate(paper_scenario(duration=0.5), controller("asmc"), seed=0)
    assert res.spec is PAPER_SPEC
    assert res.names == PAPER_SPEC.signal_names(controller("asmc").state_names)
    assert summary_columns() == tuple(PAPER_COLUMNS_BEFORE)


def test_the_scenario_parts_follow_the_spec_layout() -> None:
    # The noise and initial-state parts are per state, in the spec's order.
    assert tuple(Noise.model_fields) == PAPER_SPEC.states
    assert tuple(InitialState.model_fields) == PAPER_SPEC.states
    assert STATE_NAMES == PAPER_SPEC.states


def test_derived_names_and_units() -> None:
    spec = PAPER_SPEC
    assert spec.errors == ("e_y", "e_psi")
    assert spec.positions == ("delta_s_act", "delta_b_act")
    assert spec.observation == ("e_y", "e_psi", "s_1", "s_2", "v", "r", "psi", "x_n", "y")
    assert spec.unit("e_psi") == spec.unit("psi_d") == spec.unit("delta_b_act") == "rad"
    assert spec.unit("saturated_s") == "1"
    assert spec.index("y") == 4


def test_a_spec_travels_by_name_and_stays_the_registered_one() -> None:
    assert pickle.loads(pickle.dumps(PAPER_SPEC)) is PAPER_SPEC
    res = simulate(paper_scenario(duration=0.1), controller("blc"), seed=0)
    assert pickle.loads(pickle.dumps(res)).spec is PAPER_SPEC


def test_registration_refuses_a_second_spec_of_one_name_and_an_unknown_family() -> None:
    other = ModelSpec("paper", "x", ("a",), ("u",), ("u",), ("a",), ("s",), ())
    with pytest.raises(ValueError, match="already registered"):
        register_spec(other)
    with pytest.raises(ValueError, match="unknown vehicle family 'nope'"):
        spec_of("nope")
    with pytest.raises(ValueError, match="unknown vehicle family"):
        family_named("nope")
    with pytest.raises(TypeError, match="scenario: expected a Scenario"):
        family_of(object())


def test_a_spec_checks_its_own_consistency() -> None:
    with pytest.raises(ValueError, match="input_keys"):
        ModelSpec("t1", "x", ("a",), ("u", "w"), ("u",), ("a",), ("s",), ())
    with pytest.raises(ValueError, match="outputs"):
        ModelSpec("t2", "x", ("a",), ("u",), ("u",), ("b",), ("s",), ())
    with pytest.raises(ValueError, match="one surface per output"):
        ModelSpec("t3", "x", ("a",), ("u",), ("u",), ("a",), ("s", "q"), ())


def test_a_rudder_field_path_may_name_the_rudder() -> None:
    assert split("rudders.max_angle.delta_b") == split("rudders.max_angle.1")
    assert split("rudders.delay.delta_s") == ("rudders", "delay", 0)
