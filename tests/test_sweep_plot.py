"""Metrics against a swept numeric axis (studies.sweep_plot)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from auvsmc.studies.sweep_plot import numeric_axes, sweep_curves, sweep_figure, write_sweep_figures


def _frame() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for name in ("a", "b"):
        for tau in (0.0, 0.1, 0.4):
            for i in range(8):
                failed = name == "b" and tau == 0.4  # every run of b fails at the last value
                rows.append(
                    {
                        "controller": name,
                        "T": tau,
                        "label": "x",
                        "status": "diverged" if failed else "ok",
                        "rms_y": np.nan if failed else float(rng.uniform(1, 2) + tau + i),
                    }
                )
    return pd.DataFrame(rows)


def test_curves_are_quantiles_of_the_finished_runs_and_count_failures() -> None:
    frame = _frame()
    curves = sweep_curves(frame, "T", "rms_y")
    row = curves[(curves["controller"] == "a") & (curves["value"] == 0.1)].iloc[0]
    values = frame[(frame["controller"] == "a") & (frame["T"] == 0.1)]["rms_y"].to_numpy()
    assert row["median"] == np.median(values)
    assert row["q25"] == np.percentile(values, 25) and row["q75"] == np.percentile(values, 75)
    failed = curves[(curves["controller"] == "b") & (curves["value"] == 0.4)].iloc[0]
    assert failed["failed"] == failed["runs"] == 8 and np.isnan(failed["median"])


def test_only_numeric_axes_with_several_values_are_plotted() -> None:
    frame = _frame()
    assert numeric_axes(frame, ["T", "label", "missing"]) == ["T"]


def test_figure_has_a_panel_per_metric_and_the_failures(tmp_path) -> None:
    frame = _frame()
    fig = sweep_figure(frame, "T", metrics=("rms_y", "not_in_frame"))
    axes = fig.axes
    assert len(axes) == 2 and axes[-1].get_ylabel() == "failed runs (%)"
    # The failed-runs line of b reaches 100 % at the last value: failures are shown.
    b_line = next(line for line in axes[-1].get_lines() if line.get_label() == "b")
    assert list(b_line.get_ydata()) == [0.0, 0.0, 100.0]
    written = write_sweep_figures(frame, ["T", "label"], tmp_path, metrics=("rms_y",))
    assert sorted(p.name for p in written) == ["sweep_T.png", "sweep_T.svg"]
