"""The claims report as a reader gets it: ``claims.md`` and its LaTeX twin ``claims.tex``.

Both carry the summary table (each claim's text, figure, verdict with and without noise), the
note that the paper's rudders are normalized and unlimited, and the provenance of the numbers.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from auvsmc.paper.claims import Claim
from auvsmc.provenance import provenance_lines

__all__ = ["RUDDER_NOTE", "spec_link", "to_latex", "to_markdown"]

#: Said once in the claims report: why rudder angles of 10-17 "rad" are no error.
RUDDER_NOTE = (
    "The paper's rudders are normalized and unlimited: δ_s and δ_b are values of the normalized "
    "model (eqs. (3)-(7)) with no angle or rate limit, so amplitudes of 10-17 rad in the figures "
    "are what the paper's equations ask, not physical deflections. Rudder limits are an option "
    "of the scenario (`rudders`), off as in the paper."
)

_SPEC = Path(__file__).resolve().parents[3] / "docs" / "SPEC.md"
_SPEC_ANCHOR = "#6-metrics-definitions-windows-and-tolerances-are-parameters"


def spec_link(out: Path) -> str:
    """A Markdown link to SPEC §6 from a report in ``out``: relative to the clone's
    ``docs/SPEC.md`` when run from a clone, else the file's name in the sources."""
    if _SPEC.is_file():
        target = os.path.relpath(_SPEC, Path(out).resolve())
        return f"[SPEC §6]({Path(target).as_posix()}{_SPEC_ANCHOR})"
    return "SPEC §6 (docs/SPEC.md in the auvsmc sources)"


def _summary(claims: list[Claim]) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "claim": [c.id for c in claims],
            "figure": [c.figure for c in claims],
            "the paper says": [c.statement for c in claims],
            "verdict": [c.verdict for c in claims],
        }
    )


def to_markdown(
    claims: list[Claim],
    header: str = "",
    spec: str = "SPEC §6",
    record: Mapping[str, Any] | None = None,
) -> str:
    """``claims.md``: the summary table, then one section per claim with its numbers.

    Parameters
    ----------
    claims : list of Claim
        From :func:`auvsmc.paper.claims.evaluate_claims`.
    header : str
        The paragraph on the conditions, above the table.
    spec : str
        How "SPEC §6" is written (e.g. a Markdown link, :func:`spec_link`).
    record : mapping, optional
        The :func:`auvsmc.provenance.provenance` record, listed at the end.
    """
    lines = ["# The paper's claims, measured", ""]
    if header:
        lines += [header.replace("SPEC §6", spec), ""]
    lines += [_summary(claims).to_markdown(index=False), "", RUDDER_NOTE, ""]
    for c in claims:
        lines += [f"## {c.id} ({c.figure}): {c.verdict}", "", c.statement, ""]
        lines += [f"- {e.replace('SPEC §6', spec)}" for e in c.evidence]
        if c.without_noise:
            lines += [f"- without noise: {c.without_noise}"]
        lines.append("")
    if record:
        lines += ["## Provenance", ""]
        lines += [f"- {line}" for line in provenance_lines(dict(record))]
        lines.append("")
    return "\n".join(lines)


def _tex(text: str) -> str:
    """Plain text (with Greek and maths symbols) for a LaTeX document."""
    for old, new in (
        ("\\", r"\textbackslash{}"),
        ("&", r"\&"),
        ("%", r"\%"),
        ("#", r"\#"),
        ("_", r"\_"),
        ("$", r"\$"),
        (r"δ\_s", r"$\delta_s$"),
        (r"δ\_b", r"$\delta_b$"),
        ("δ", r"$\delta$"),
        ("ψ", r"$\psi$"),
        ("≤", r"$\le$"),
        ("≥", r"$\ge$"),
        ("§", r"\S{}"),
        ("**", ""),
        ("`", ""),
    ):
        text = text.replace(old, new)
    return text


def to_latex(claims: list[Claim], record: Mapping[str, Any] | None = None) -> str:
    """``claims.tex``: the summary table as a booktabs ``table`` (``\\usepackage{booktabs}``),
    each claim's verdicts, and the provenance as a comment."""
    frame = _summary(claims)
    frame["without noise"] = [c.without_noise for c in claims]
    frame = frame.map(_tex)
    frame.columns = [_tex(c) for c in frame.columns]
    body = frame.style.hide(axis="index").to_latex(
        column_format="llp{5.5cm}lp{5.5cm}",
        hrules=True,
        caption="The paper's claims, measured by auvsmc. " + _tex(RUDDER_NOTE),
        label="tab:claims",
        position="htbp",
    )
    comment = [f"% {line}" for line in provenance_lines(dict(record or {}))]
    return "\n".join(["% claims.tex, written by auvsmc reproduce", *comment, body])
