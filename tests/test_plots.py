"""The presentation layer: rudder figures a decision can read (each law its own y range, the
applied rudder first, legends inside the canvas) and sim without matplotlib."""

from __future__ import annotations

import dataclasses
import io
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from auvsmc import RudderLimits, SimulationResult, controller, paper_scenario, simulate
from auvsmc.plots import comparison_figures, controller_colors, figure_style, rudder_figure
from auvsmc.plots.layout import RANGE_RATIO

DIVERGENT = 1e7  # the runaway law's rudder (rad), as in the report of issue 27


@pytest.fixture(scope="module")
def runs() -> dict[str, SimulationResult]:
    """Two well-behaved laws and a third whose rudder runs away to 1e7 (built from a real run,
    so that its panel is the only thing that differs)."""
    sc = paper_scenario(duration=2.0)
    good = {n: simulate(sc, controller(n), seed=0) for n in ("asmc", "blc")}
    base = good["blc"]
    ramp = np.linspace(0.0, 1.0, len(base)) ** 4
    wild = {
        **base.signals,
        "delta_s": base.delta_s + DIVERGENT * ramp,
        "delta_b": base.delta_b - DIVERGENT * ramp,
    }
    wild["delta_s_act"], wild["delta_b_act"] = wild["delta_s"], wild["delta_b"]
    return {**good, "runaway": dataclasses.replace(base, signals=wild)}


def _panels(fig: Figure) -> dict[str, Axes]:
    # rudder figures of one signal title each panel with its run's legend label
    return {ax.get_title(loc="left"): ax for ax in fig.axes}


def _data_span(x: np.ndarray) -> float:
    return float(np.nanmax(x) - np.nanmin(x))


@pytest.mark.parametrize("signal", ["delta_s", "delta_b"])
def test_a_divergent_law_does_not_flatten_the_others(
    runs: dict[str, SimulationResult], signal: str
) -> None:
    fig = comparison_figures(runs)[signal]
    panels = _panels(fig)
    assert set(panels) == set(runs)
    for name in ("asmc", "blc"):
        lo, hi = panels[name].get_ylim()
        span = _data_span(runs[name][signal])
        assert 0 < hi - lo < 10 * span, (name, hi - lo, span)
        assert lo <= np.nanmin(runs[name][signal]) and np.nanmax(runs[name][signal]) <= hi
    lo, hi = panels["runaway"].get_ylim()
    assert hi - lo >= DIVERGENT  # the runaway panel still shows all of its own data


def test_the_paper_layout_shares_y_only_while_the_laws_are_comparable(
    runs: dict[str, SimulationResult],
) -> None:
    comparable = rudder_figure(runs, [("asmc", "delta_b"), ("blc", "delta_b")], "δ_b")
    a, b = comparable.axes
    assert a.get_shared_y_axes().joined(a, b)
    assert a.get_ylim() == b.get_ylim()
    rows = [("asmc", "delta_b"), ("blc", "delta_b"), ("runaway", "delta_b")]
    mixed = rudder_figure(runs, rows, "δ_b")
    a, b, c = mixed.axes
    assert not a.get_shared_y_axes().joined(a, c)
    span = _data_span(runs["asmc"]["delta_b"])
    assert np.diff(a.get_ylim())[0] < RANGE_RATIO * span


def _outside(fig: Figure) -> list[str]:
    """Labels of the legends whose window extent leaves the figure (after drawing it)."""
    fig.savefig(io.BytesIO(), format="png")
    box = fig.bbox
    bad = []
    for legend in [*fig.legends, *(ax.get_legend() for ax in fig.axes)]:
        if legend is None:
            continue
        e = legend.get_window_extent()
        if e.x0 < box.x0 - 0.5 or e.x1 > box.x1 + 0.5 or e.y0 < box.y0 - 0.5 or e.y1 > box.y1:
            bad.append(" / ".join(t.get_text() for t in legend.get_texts()))
    return bad


@pytest.mark.parametrize("style", ["screen", "paper"])
def test_legends_stay_inside_the_canvas(runs: dict[str, SimulationResult], style: str) -> None:
    # long labels: failed runs say how and when they stopped, and five laws share a legend
    failed = {
        f"{name}-variant-{i}": dataclasses.replace(res, status="diverged", failure_time=1.25)
        for i, (name, res) in enumerate(runs.items())
    }
    with figure_style(style):
        figures = comparison_figures({**runs, **failed})
        for key in ("outputs", "delta_b", "path"):  # the three sizes of figure
            fig = figures[key]
            assert fig.legends, key
            assert _outside(fig) == [], (style, key)


def _servo_run() -> SimulationResult:
    # a servo lag: the applied rudder (its position) differs from the command
    rudders = RudderLimits(time_constant=(0.05, 0.05))
    res = simulate(paper_scenario(duration=2.0, rudders=rudders), controller("blc"), seed=0)
    assert res.ok
    return res


def test_rudder_figures_show_the_applied_rudder_first_and_the_command_labelled() -> None:
    res = _servo_run()
    assert not np.array_equal(res.delta_b_act, res.delta_b)
    fig = comparison_figures({"blc": res})["delta_b"]
    (ax,) = fig.axes
    applied, command = ax.get_lines()[:2]
    np.testing.assert_array_equal(applied.get_ydata(), res.delta_b_act)
    np.testing.assert_array_equal(command.get_ydata(), res.delta_b)
    assert command.get_label() == "command" and applied.get_label() == "blc"
    assert applied.get_zorder() > command.get_zorder()
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["blc", "command"]
    assert "applied rudder" in fig.get_suptitle()
    assert "as in the paper" not in fig.get_suptitle()  # a servo is not the paper's rudder
    # the standard run figure: applied rudders first, the commands labelled as such
    panel = {a.get_label(): a for a in res.plot().axes}["rudders"]
    labels = [line.get_label() for line in panel.get_lines()]
    assert labels == ["delta_s applied", "delta_s command", "delta_b applied", "delta_b command"]
    np.testing.assert_array_equal(panel.get_lines()[2].get_ydata(), res.delta_b_act)


def test_ideal_rudders_are_one_line() -> None:
    res = simulate(paper_scenario(duration=1.0), controller("asmc"), seed=0)
    (ax,) = comparison_figures({"asmc": res})["delta_s"].axes
    (line,) = ax.get_lines()
    np.testing.assert_array_equal(line.get_ydata(), res.delta_s)
    panel = {a.get_label(): a for a in res.plot().axes}["rudders"]
    assert [line.get_label() for line in panel.get_lines()] == ["delta_s", "delta_b"]


def test_a_runaway_command_leaves_the_axis_of_the_applied_rudder() -> None:
    res = _servo_run()
    wild = {**res.signals, "delta_b": res.delta_b * DIVERGENT}
    runaway = dataclasses.replace(res, signals=wild)
    (ax,) = comparison_figures({"blc": runaway})["delta_b"].axes
    lo, hi = ax.get_ylim()
    span = _data_span(res.delta_b_act)
    assert lo <= np.min(res.delta_b_act) and np.max(res.delta_b_act) <= hi
    assert hi - lo < 1.2 * span
    assert any("command off scale" in t.get_text() for t in ax.texts)


def test_colours_come_from_the_palette_or_the_caller() -> None:
    # The built-in laws keep their colours everywhere (the paper's); other labels take the
    # palette's remaining colours in order.
    assert controller_colors(["x", "y"]) == {"x": "tab:purple", "y": "tab:brown"}
    assert controller_colors(["bartoszewicz-2", "x"]) == {
        "bartoszewicz-2": "tab:red",
        "x": "tab:purple",
    }
    from auvsmc.paper.style import PAPER_COLORS

    given = controller_colors(["blc", "mine", "asmc"], PAPER_COLORS)
    assert given == {"blc": "tab:green", "mine": "tab:purple", "asmc": "tab:blue"}


def test_sim_loads_no_matplotlib() -> None:
    code = (
        "import sys, auvsmc, auvsmc.sim.engine, auvsmc.sim.batch, auvsmc.sim.result; "
        "print(sorted(m for m in sys.modules if m.startswith(('matplotlib', 'auvsmc.plots'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
