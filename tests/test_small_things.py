"""Issue 27's smaller things, each with its test: every validation stage's errors at once, the
coefficient APIs taking both forms, and markdown links that resolve in the clone."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

import auvsmc
from auvsmc.files import ConfigError, loads
from auvsmc.interfaces import RealTimeController
from auvsmc.model import TABLE1, HydrodynamicCoefficients, PlantCoefficients

ROOT = Path(__file__).resolve().parents[1]

# --- every stage's errors at once ---------------------------------------------------------------

_BAD_RUDDER_AND_SINGULAR_B = """
duration = 2.0
[rudders]
max_angle = [0.3, -1.0]
[coefficients]
A = [[-1.0, 0.0], [0.0, -1.0]]
B = [[1.0, 2.0], [2.0, 4.0]]
[controllers.asmc]
"""


def test_a_bad_field_and_a_singular_b_are_reported_together():
    with pytest.raises(ConfigError) as caught:
        loads(_BAD_RUDDER_AND_SINGULAR_B)
    text = str(caught.value)
    assert "rudders.max_angle.1" in text
    # b11 b22 - b12 b21 = 1 * 4 - 2 * 2 = 0: singular, found in the same pass.
    assert "b11 b22 - b12 b21 = 0" in text
    assert text.startswith("2 errors")


def test_the_study_sections_are_checked_past_a_bad_field():
    text = _BAD_RUDDER_AND_SINGULAR_B.replace("B = [[1.0, 2.0], [2.0, 4.0]]", "")
    text += '[uncertainty]\n"initial.y" = {normal = [0.8, 0.1]}\n'
    with pytest.raises(ConfigError) as caught:
        loads(text)
    message = str(caught.value)
    assert "rudders.max_angle.1" in message and "uncertainty.initial.y" in message


def test_a_valid_file_still_loads_and_one_error_is_one_error():
    assert loads("duration = 2.0\n[controllers.asmc]\n").scenario.duration == 2.0
    with pytest.raises(ConfigError) as caught:
        loads("duration = 2.0\n[rudders]\nmax_angle = [0.3, -1.0]\n[controllers.asmc]\n")
    assert str(caught.value).startswith("1 error")


# --- the coefficient APIs take both forms ----------------------------------------------------


def _eqs_1_2(h: HydrodynamicCoefficients) -> np.ndarray:
    """A, B of eqs. (1)-(2) by numpy: M^-1 times the force matrices (independent of the
    compiled matrices_from_hydrodynamic)."""
    m = np.array([[h.m - h.Yvdot, h.m * h.xG - h.Yrdot], [h.m * h.xG - h.Nvdot, h.Iz - h.Nrdot]])
    a = np.linalg.solve(m, np.array([[h.Yv, h.Yr - h.m], [h.Nv, h.Nr - h.m * h.xG]]))
    b = np.linalg.solve(m, np.array([[h.Yds, h.Ydb], [h.Nds, h.Ndb]]))
    return np.concatenate([a.ravel(), b.ravel()])


def test_plant_coefficients_accepts_either_form():
    heavier = HydrodynamicCoefficients(m=TABLE1.m * 1.2)
    derived = auvsmc.plant_coefficients(heavier)
    assert isinstance(derived, PlantCoefficients)
    np.testing.assert_allclose(derived.as_array(), _eqs_1_2(heavier), rtol=1e-12)
    # Table 1 through eqs. (1)-(2): a21 = -1.9745 (SPEC §1).
    assert round(auvsmc.plant_coefficients(TABLE1).A[1][0], 4) == -1.9745
    printed = PlantCoefficients()
    assert auvsmc.plant_coefficients(printed) is printed
    with pytest.raises(ValueError, match="HydrodynamicCoefficients, got 'tabel1'"):
        auvsmc.plant_coefficients("tabel1")  # type: ignore[arg-type]


def test_the_real_time_controller_takes_hydrodynamic_coefficients_as_a_scenario_does():
    heavier = HydrodynamicCoefficients(m=TABLE1.m * 1.2)
    rt = RealTimeController(auvsmc.controller("asmc"), ts=1e-3, coefficients=heavier)
    np.testing.assert_allclose(rt.coefficients, _eqs_1_2(heavier), rtol=1e-12)
    scenario = auvsmc.paper_scenario(coefficients=heavier)
    assert rt.coefficients == tuple(scenario.plant_coefficients.as_array())
    table1 = RealTimeController(auvsmc.controller("asmc"), ts=1e-3, coefficients=TABLE1)
    named = RealTimeController(auvsmc.controller("asmc"), ts=1e-3, coefficients="table1")
    assert table1.coefficients == named.coefficients


# --- markdown links resolve in the clone ------------------------------------------------------

_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
_FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)


def _anchors(page: Path) -> set[str]:
    """GitHub's (and MyST's) heading anchors of a markdown page."""
    text = _FENCE.sub("", page.read_text(encoding="utf-8"))
    out = set()
    for heading in re.findall(r"^#{1,6}\s+(.+?)\s*$", text, re.MULTILINE):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        out.add(slug)
    return out


def _pages() -> list[Path]:
    docs = [p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts]
    return [ROOT / "README.md", *sorted(docs)]


def broken_links(page: Path) -> list[str]:
    """``page: target`` for every relative link of a markdown page whose file or heading
    anchor does not exist in the clone."""
    problems = []
    text = _FENCE.sub("", page.read_text(encoding="utf-8"))
    for target in _LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # http(s), mailto: not a file of the clone
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists():
            problems.append(f"{page.relative_to(ROOT)}: {target}")
        elif anchor and file.suffix == ".md" and anchor not in _anchors(file):
            problems.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    return problems


def test_every_relative_link_of_the_readme_and_the_docs_resolves_in_the_clone():
    pages = _pages()
    assert len(pages) > 15
    problems = [problem for page in pages for problem in broken_links(page)]
    assert not problems, "\n".join(problems)


def test_the_link_check_finds_a_dead_file_and_a_dead_anchor(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "b.md").write_text("# A heading, here\n\ntext\n")
    page = tmp_path / "a.md"
    page.write_text(
        "[ok](b.md#a-heading-here) [dead](gallery/x.rst) [no](b.md#nope) [out](https://x.y)\n"
        "```\n[in a fence](nothing.md)\n```\n"
    )
    assert broken_links(page) == ["a.md: gallery/x.rst", "a.md: b.md#nope (no such heading)"]


def test_on_the_site_the_gallery_links_point_at_the_rendered_pages():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        from gallery_links import site_links
    finally:
        sys.path.pop(0)
    text = "[a](../examples/gallery/plot_01_first_simulation.py) [b](../examples/gallery/)"
    assert site_links("getting_started", text) == (
        "[a](gallery/plot_01_first_simulation.rst) [b](gallery/index.rst)"
    )
    deeper = "[c](../../examples/gallery/plot_09_gymnasium.py)"
    assert site_links("user_guide/gymnasium", deeper) == "[c](../gallery/plot_09_gymnasium.rst)"
