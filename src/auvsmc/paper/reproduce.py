"""The paper reproduction: runs, metrics, figures 2-10 and the claims report (SPEC §7-§8)."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from auvsmc.control.controllers import PAPER_CONTROLLERS, controller
from auvsmc.io import check_output_dir, mark_output_dir, write_atomic
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import paper_scenario
from auvsmc.paper.claims import CHATTER_AMPLITUDE, Claim, evaluate_claims
from auvsmc.paper.claims_report import spec_link, to_latex, to_markdown
from auvsmc.provenance import PROVENANCE_FILE, provenance, provenance_json
from auvsmc.sim.engine import simulate
from auvsmc.sim.metrics import noise_sensitivity, summary
from auvsmc.sim.result import SimulationResult

__all__ = ["COMMAND", "PAPER_CONTROLLERS", "Reproduction", "planned_files", "reproduce"]

#: The command named by the marker of a reproduction's directory.
COMMAND = "reproduce"


@dataclass
class Reproduction:
    """What :func:`reproduce` made: runs, metrics, claims and the files written."""

    noisy: dict[str, SimulationResult]
    clean: dict[str, SimulationResult]
    metrics: pd.DataFrame
    claims: list[Claim]
    files: list[Path]


def reproduce(
    out: str | Path = "results",
    seed: int = 0,
    figures: bool = True,
    progress: Callable[[str], None] | None = None,
    force: bool = True,
    *,
    noise: bool = True,
    formats: Sequence[str] = ("png", "svg"),
    style: str = "screen",
) -> Reproduction:
    """Reproduce the paper: 8 runs, ``metrics.csv``, figures 2-10 and ``claims.md`` in ``out``.

    Every controller runs the paper scenario (variation + disturbance + 40 dB noise, seed
    ``seed``) and the same scenario without noise (for the noise sensitivity of SPEC §6).
    ``claims.md``, ``claims.tex`` and ``claims.json`` decide C1-C7; ``provenance.json``
    records which auvsmc, code, machine and command made the folder's files.

    Parameters
    ----------
    out : path
        Output directory (created): new, empty, or an earlier reproduction's (its
        ``_auvsmc_output.json`` names ``reproduce``); never a study's or another command's.
    seed : int
        Noise seed shared by the four noisy runs.
    figures : bool
        Write the figures.
    progress : callable, optional
        Called with a short description before each step.
    force : bool
        Overwrite the files of an earlier reproduction in ``out``; if false, an existing
        output is an error (:class:`~auvsmc.io.OutputExistsError`). A directory that is not
        a reproduction's is refused either way (:class:`~auvsmc.io.ForeignDirectoryError`).
    noise : bool
        Draw the figures from the runs with noise (the paper's) or, if false, from the
        noise-free runs; the claims are decided from both either way.
    formats : sequence of str
        Figure formats (``png``, ``svg``, ``pdf``, ...).
    style : str
        Figure style of :data:`auvsmc.plots.style.STYLES` (``screen``, or ``paper``: single
        column, serif).

    Returns
    -------
    Reproduction
    """
    out = check_output_dir(out, COMMAND, planned_files(figures, formats), force)
    say = progress or (lambda _msg: None)
    record = provenance(seed=seed)
    noisy, clean = _paper_runs(seed, say)
    rows = _metric_rows(noisy, clean, seed)
    metrics = pd.DataFrame(rows)
    mark_output_dir(out, COMMAND)
    files = [write_atomic(out / "metrics.csv", metrics.to_csv(index=False))]

    by_name = {r["controller"]: r for r in rows if r["noise"]}
    by_name_clean = {r["controller"]: r for r in rows if not r["noise"]}
    claims = evaluate_claims(by_name, by_name_clean)
    header = _header(seed, noisy, clean, noise)
    report = to_markdown(claims, header, spec_link(out), record)
    files.append(write_atomic(out / "claims.md", report))
    files.append(write_atomic(out / "claims.tex", to_latex(claims, record)))
    files.append(
        write_atomic(out / "claims.json", json.dumps([c.__dict__ for c in claims], indent=2))
    )
    if figures:
        files += _figures(noisy if noise else clean, out, formats, style, record, say)
    files.append(write_atomic(out / PROVENANCE_FILE, provenance_json(record, files)))
    return Reproduction(noisy=noisy, clean=clean, metrics=metrics, claims=claims, files=files)


def planned_files(figures: bool = True, formats: Sequence[str] = ("png", "svg")) -> list[str]:
    """The names of the files :func:`reproduce` writes."""
    from auvsmc.paper.figures import FIGURES

    names = ["metrics.csv", "claims.md", "claims.tex", "claims.json", PROVENANCE_FILE]
    return names + ([f"{stem}.{ext}" for stem in FIGURES for ext in formats] if figures else [])


def _figures(
    runs: Runs,
    out: Path,
    formats: Sequence[str],
    style: str,
    record: dict[str, Any],
    say: Callable[[str], None],
) -> list[Path]:
    from auvsmc.paper.figures import paper_figures
    from auvsmc.plots.style import figure_style, save_figure

    say("drawing figures 2-10")
    files: list[Path] = []
    with figure_style(style):
        for stem, fig in paper_figures(runs).items():
            files += save_figure(fig, out, stem, formats, provenance=record)
    return files


Runs = dict[str, SimulationResult]


def _paper_runs(seed: int, say: Callable[[str], None]) -> tuple[Runs, Runs]:
    """The four paper controllers on the paper scenario with and without noise."""
    noisy: Runs = {}
    clean: Runs = {}
    scenarios = {True: paper_scenario(noise=True), False: paper_scenario(noise=False)}
    for name in PAPER_CONTROLLERS:
        for with_noise, store in ((True, noisy), (False, clean)):
            say(f"simulating {name} ({'with' if with_noise else 'without'} noise)")
            store[name] = simulate(scenarios[with_noise], controller(name), seed=seed)
    return noisy, clean


def _metric_rows(noisy: Runs, clean: Runs, seed: int) -> list[dict[str, Any]]:
    """One metrics row per run (the rows of ``metrics.csv``), with the noise sensitivity."""
    rows: list[dict[str, Any]] = []
    for name in PAPER_CONTROLLERS:
        for with_noise, store in ((True, noisy), (False, clean)):
            row: dict[str, Any] = {"controller": name, "noise": with_noise, "seed": seed}
            row.update(summary(store[name]))
            for rud, short in zip(PAPER_SPEC.inputs, PAPER_SPEC.input_keys, strict=True):
                row[f"noise_sensitivity_{short}"] = (
                    noise_sensitivity(noisy[name], clean[name], rud) if with_noise else 1.0
                )
            rows.append(row)
    return rows


def _header(seed: int, noisy: Runs, clean: Runs, noise: bool = True) -> str:
    """The paragraph above the claims: conditions, thresholds and any failed run."""
    failed = [
        f"{r.controller.display_name}: {r.message}"
        for r in (*noisy.values(), *clean.values())
        if not r.ok and r.controller is not None
    ]
    header = (
        f"Paper scenario (SPEC §4): variation + disturbance + 40 dB output noise, seed {seed}; "
        f"noise-free runs for the noise sensitivity. Chattering amplitude threshold: "
        f"{CHATTER_AMPLITUDE} rad (RMS above 1 cycle per unit time over [12, 20]). "
        f"Convergence tolerance 0.05 before the disturbance onset t = 5. Metric definitions: "
        f"SPEC §6."
    )
    if not noise:
        header += " The figures are drawn from the noise-free runs (`reproduce --no-noise`)."
    if failed:
        header += "\n\nFailed runs: " + "; ".join(failed)
    return header
