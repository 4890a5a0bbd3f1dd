"""Issue 27, item 2: where actuators are modelled, the tables show the applied rudder first
and the command second; ``validate``/``run`` check that the reference is feasible for the
rudders before anything runs."""

from __future__ import annotations

import numpy as np
import pytest

from auvsmc.cli.common import metrics_table
from auvsmc.files.scenario_file import loads
from auvsmc.sim.feasibility import equivalent_control, reference_feasibility
from auvsmc.studies.compare import compare
from in_process import cli

# A lane change of 0.25 in y over a rise of 2 at u = 4, heading held at 0.
LANE = """
duration = 3.0
seed = 1
surge_speed = 4.0
variation = false
[initial_state]
psi = 0.0
y = 0.0
[[reference.y]]
kind = "smooth_step"
height = 0.25
start = 0.5
rise = 2.0
[[reference.psi]]
kind = "constant"
value = 0.0
[metrics]
steady_start = 1.5
chattering_start = 1.5
[noise.y]
std = 5e-4
[noise.psi]
std = 5e-4
[rudders]
max_angle = [{angle}, {angle}]
max_rate = [{rate}, {rate}]
time_constant = [0.05, 0.05]
[controllers.asmc]
[controllers.blc]
"""
SATURATING = LANE.format(angle=0.02, rate=100.0)
FEASIBLE = LANE.format(angle=1.0, rate=100.0)

# SPEC §1, the printed coefficients.
A = np.array([[-1.4776, -0.3083], [-1.8673, -1.2682]])
B = np.array([[0.2271, 0.1454], [-1.9159, 1.2112]])


def _needed(ts=1e-3, duration=3.0, u=4.0, h=0.25, start=0.5, rise=2.0):
    """The rudders that keep the nominal plant on the lane change, from the closed form: with
    psi = r = 0 on the reference, y' = v, so v = y_d', v' = y_d'' and r' = 0 in eqs. (3)-(4)."""
    t = np.arange(round(duration / ts) + 1) * ts
    z = np.clip((t - start) / rise, 0.0, 1.0)
    yd1 = h * 30 * z**2 * (1 - z) ** 2 / rise
    yd2 = h * 60 * z * (1 - z) * (1 - 2 * z) / rise**2
    rhs = np.stack([yd2 - A[0, 0] * u * yd1, -A[1, 0] * u * yd1])
    delta = np.linalg.solve(u * u * B, rhs).T
    return t, delta


def test_equivalent_control_is_the_closed_form_on_the_reference():
    t, delta = equivalent_control(loads(SATURATING).scenario)
    t_ref, expected = _needed()
    np.testing.assert_allclose(t, t_ref)
    np.testing.assert_allclose(delta, expected, rtol=1e-9, atol=1e-12)


def test_validate_warns_with_the_needed_and_allowed_angle(tmp_path):
    path = tmp_path / "lane.toml"
    path.write_text(SATURATING)
    code, _, stderr = cli("validate", str(path))
    text = " ".join(stderr.split())
    t, delta = _needed()
    peak_b = np.abs(delta[:, 1]).max()
    first_b = t[np.flatnonzero(np.abs(delta[:, 1]) > 0.02)[0]]
    assert code == 0
    assert f"bow rudder angle of {peak_b:.3g} rad at t = {first_b:g}" in text
    assert "rudders.max_angle.1 = 0.02 rad allows" in text
    assert f"raise rudders.max_angle.1 to at least {peak_b:.3g}" in text
    assert "rudders.max_angle.0 = 0.02" in text  # the stern rudder too


def test_a_rate_beyond_max_rate_names_max_rate():
    spec = loads(LANE.format(angle=1.0, rate=0.1))
    found = reference_feasibility(spec.scenario)
    _, delta = _needed()
    rate = np.abs(np.diff(delta, axis=0)).max(axis=0) / 1e-3
    assert [(d.field, d.rudder) for d in found] == [("max_rate", 0), ("max_rate", 1)]
    assert found[1].needed == pytest.approx(rate[1], rel=1e-9) and found[1].allowed == 0.1
    assert "rudders.max_rate.1 = 0.1 rad/t" in found[1].message()


def test_a_feasible_scenario_gives_no_warning(tmp_path):
    assert reference_feasibility(loads(FEASIBLE).scenario) == []
    path = tmp_path / "lane.toml"
    path.write_text(FEASIBLE)
    code, _, stderr = cli("validate", str(path))
    assert code == 0 and "warning" not in stderr


@pytest.fixture(scope="module")
def saturating(tmp_path_factory):
    return compare(loads(SATURATING), tmp_path_factory.mktemp("sat") / "out", figures=False)


def test_metrics_md_shows_the_applied_rudder_first(saturating):
    assert saturating.actuated
    header = (saturating.files[1]).read_text().splitlines()[0]
    assert saturating.files[1].name == "metrics.md"
    applied = header.index("max abs δb applied (rad)")
    assert header.index("chattering amplitude δb applied (rad)") < applied
    assert applied < header.index("saturated share δb (–)") < header.index("command")
    assert header.index("max abs δb command (rad)") > applied
    frame = saturating.metrics
    # The bug of the issue: the command is far beyond the 0.02 rad the rudder can reach.
    assert (frame["max_abs_b_act"] <= 0.02 + 1e-12).all()
    assert (frame["max_abs_b"] > 0.02).all()
    for label, res in saturating.results.items():
        assert frame.loc[label, "max_abs_b_act"] == np.nanmax(np.abs(res["delta_b_act"]))
        assert frame.loc[label, "saturated_b"] == np.mean(res["saturated_b"])


def test_the_terminal_table_shows_the_applied_rudder_first(saturating):
    table = metrics_table(saturating.metrics, "lane", "", saturating.actuated)
    headers = [str(c.header).replace("\n", " ") for c in table.columns]
    assert headers[7:10] == [
        "chattering amplitude δb applied (rad)",
        "max abs δb applied (rad)",
        "saturated share δs (–)",
    ]
    assert headers[-1] == "max abs δb command (rad)"
    applied = headers.index("max abs δb applied (rad)")
    assert all(applied < i for i, h in enumerate(headers) if "command" in h)


def test_compare_and_run_warn_before_running(tmp_path):
    path = tmp_path / "lane.toml"
    path.write_text(SATURATING)
    code, _, stderr = cli("run", str(path), "--out", str(tmp_path / "run.mat"))
    text = " ".join(stderr.split())
    assert "rudders.max_angle.1 = 0.02 rad allows" in text and (tmp_path / "run.mat").exists()
    assert code in (0, 1)


def test_ideal_rudders_show_one_rudder(tmp_path):
    ideal = LANE.replace("[rudders]", "[ignored]").format(angle=1, rate=1)
    ideal = ideal.split("[ignored]")[0] + "[controllers.asmc]\n"
    comparison = compare(loads(ideal), tmp_path / "out", figures=False)
    header = comparison.files[1].read_text().splitlines()[0]
    assert not comparison.actuated
    assert "command" not in header and "applied" not in header and "max abs δb (rad)" in header


def test_the_study_summary_shows_the_applied_rudder_first():
    import pandas as pd

    from auvsmc.cli.study_tables import study_table

    row = {"controller": "blc", "status": "ok", "rms_y": 0.1, "rms_psi": 0.2}
    row |= {"chattering_s": 5.0, "chattering_b": 6.0, "hf_amplitude_b": 0.2}
    saturated = {"hf_amplitude_b_act": 0.019, "saturated_s": 0.4, "saturated_b": 0.45}
    ideal = {"hf_amplitude_b_act": 0.2, "saturated_s": 0.0, "saturated_b": 0.0}
    table = study_table(pd.DataFrame([row | saturated]), "mc")
    headers = [str(c.header).replace("\n", " ") for c in table.columns]
    assert headers[5:7] == ["chattering amplitude δb applied (rad)", "saturated share δb (–)"]
    assert headers[-1] == "chattering amplitude δb command (rad)"
    assert list(table.columns[5].cells) == ["0.019"] and list(table.columns[6].cells) == ["0.45"]
    plain = study_table(pd.DataFrame([row | ideal]), "mc")
    headers = [str(c.header).replace("\n", " ") for c in plain.columns]
    assert not any("command" in h or "applied" in h for h in headers)
