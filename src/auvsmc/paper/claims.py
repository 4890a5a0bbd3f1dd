"""The paper's claims C1-C7 (SPEC §7), each decided from measured numbers.

Each claim gets a verdict, ``holds``, ``partly`` or ``does not hold`` (``not measured`` if a
run that decides it stopped early), and the numbers that decide it. Nothing here is tuned
until a claim holds: the thresholds below are fixed, documented choices, and the report prints
them with every verdict.

Chattering is judged by the *chattering amplitude*: the RMS of a rudder's content above 1 cycle
per unit time over the window [12, 20]
(:func:`auvsmc.sim.metrics.high_frequency_content`). A smooth rudder following the 0.16 Hz
reference has almost none (about 0.01 rad here); a rudder "chatters" when it exceeds
:data:`CHATTER_AMPLITUDE`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from auvsmc.control.controllers import BartoszewiczSMC, BoundaryLayerSMC, controller

__all__ = [
    "CHATTER_AMPLITUDE",
    "HIGH_AMPLITUDE_RATIO",
    "NOT_MEASURED",
    "Claim",
    "evaluate_claims",
]

#: A rudder chatters when its RMS content above 1 cycle per unit time exceeds this (rad).
CHATTER_AMPLITUDE = 0.05
#: "High-amplitude" chattering: at least this many times the proposed controller's amplitude.
HIGH_AMPLITUDE_RATIO = 5.0

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"
#: Verdict when a run that decides the claim did not reach the end of the scenario.
NOT_MEASURED = "not measured"

#: The runs that decide each claim.
_DECIDED_BY = {
    "C1": ("asmc", "bartoszewicz-1"),
    "C2": ("blc", "asmc", "bartoszewicz-1"),
    "C3": ("blc", "asmc"),
    "C4": ("bartoszewicz-1",),
    "C5": ("bartoszewicz-1", "bartoszewicz-2"),
    "C6": ("asmc",),
    "C7": ("asmc", "blc", "bartoszewicz-1"),
}

Row = Mapping[str, Any]


@dataclass
class Claim:
    """One claim of the paper with its verdict and the numbers that decide it."""

    id: str
    figure: str
    statement: str
    verdict: str = ""
    evidence: list[str] = field(default_factory=list)
    #: What the same criteria decide on the noise-free runs, in one sentence.
    without_noise: str = ""


def _verdict(checks: list[bool]) -> str:
    if all(checks):
        return HOLDS
    return PARTLY if any(checks) else FAILS


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.4g}"


#: Convergence tolerance of the claims' convergence times (|e| <= TOLERANCE until t = 5).
TOLERANCE = 0.05


def _time(x: float) -> str:
    """A convergence time; one that never came reads as such (not ``inf``)."""
    return f"never within {TOLERANCE:g}" if math.isinf(x) else f"{x:.4g}"


def _amp(row: Row, rudder: str) -> float:
    return float(row[f"hf_amplitude_{rudder}"])


def _c1(a: Row, c1: Row) -> Claim:
    """C1 -- faster convergence than case 1, per channel."""
    claim = Claim(
        "C1",
        "Fig. 2",
        "The proposed controller converges faster than Bartoszewicz case 1 (per channel).",
    )
    checks = []
    for ch in ("y", "psi"):
        ta, tc = a[f"convergence_time_{ch}"], c1[f"convergence_time_{ch}"]
        checks.append(ta < tc)
        claim.evidence.append(
            f"{ch}: convergence time (|e| <= {TOLERANCE:g} until t = 5) proposed "
            f"{_time(ta)} vs case 1 {_time(tc)} -> {'yes' if ta < tc else 'no'}"
        )
    claim.verdict = _verdict(checks)
    return claim


def _c2(a: Row, b: Row, c1: Row) -> Claim:
    """C2 -- BLC's y converges fastest."""
    claim = Claim(
        "C2", "Fig. 3", "BLC's y converges faster than both the proposed controller and case 1."
    )
    tb = b["convergence_time_y"]
    checks = []
    for label, row in (("proposed", a), ("case 1", c1)):
        other = row["convergence_time_y"]
        checks.append(tb < other)
        claim.evidence.append(f"y convergence time: BLC {_time(tb)} vs {label} {_time(other)}")
    claim.verdict = _verdict(checks)
    return claim


def _c3(a: Row, b: Row, clean: Mapping[str, Row]) -> Claim:
    """C3 -- BLC chatters with high amplitude, the proposed controller does not."""
    claim = Claim(
        "C3",
        "Fig. 4, 6",
        "BLC's rudders chatter with high amplitude; the proposed controller's do not.",
    )
    blc_high = []
    asmc_smooth = []
    for rud in ("s", "b"):
        ab, aa = _amp(b, rud), _amp(a, rud)
        blc_high.append(ab > CHATTER_AMPLITUDE and ab >= HIGH_AMPLITUDE_RATIO * aa)
        asmc_smooth.append(aa <= CHATTER_AMPLITUDE)
        claim.evidence.append(
            f"delta_{rud} chattering amplitude (rad, with noise): BLC {_fmt(ab)}, proposed "
            f"{_fmt(aa)} (ratio {_fmt(ab / aa if aa else math.inf)}); without noise: BLC "
            f"{_fmt(_amp(clean['blc'], rud))}, proposed {_fmt(_amp(clean['asmc'], rud))}"
        )
    claim.evidence.append(
        f"criterion: chatters if amplitude > {CHATTER_AMPLITUDE} rad; high "
        f"amplitude if also >= {HIGH_AMPLITUDE_RATIO}x the proposed one's"
    )
    claim.verdict = _verdict([all(blc_high), all(asmc_smooth)])
    return claim


def _c4(c1: Row, clean: Mapping[str, Row]) -> Claim:
    """C4 -- case 1 chatters because of its sign term (also without noise)."""
    claim = Claim("C4", "Fig. 5", "Case 1's rudders chatter (sign term).")
    checks = []
    for rud in ("s", "b"):
        an, ac = _amp(c1, rud), _amp(clean["bartoszewicz-1"], rud)
        checks += [an > CHATTER_AMPLITUDE, ac > CHATTER_AMPLITUDE]
        claim.evidence.append(
            f"delta_{rud} chattering amplitude (rad): with noise {_fmt(an)}, "
            f"without noise {_fmt(ac)} (threshold {CHATTER_AMPLITUDE})"
        )
    claim.verdict = _verdict(checks)
    return claim


def _c5(c1: Row, c2: Row, clean: Mapping[str, Row]) -> Claim:
    """C5 -- case 2 converges faster than case 1, with lower chattering amplitude."""
    claim = Claim(
        "C5", "Fig. 7, 8", "Case 2 converges faster than case 1, with lower chattering amplitude."
    )
    checks = []
    for ch in ("y", "psi"):
        t2, t1 = c2[f"convergence_time_{ch}"], c1[f"convergence_time_{ch}"]
        checks.append(t2 < t1)
        claim.evidence.append(f"{ch} convergence time: case 2 {_time(t2)} vs case 1 {_time(t1)}")
    for rud in ("s", "b"):
        x2, x1 = _amp(c2, rud), _amp(c1, rud)
        checks.append(x2 < x1)
        claim.evidence.append(
            f"delta_{rud} chattering amplitude (rad, with noise): case 2 {_fmt(x2)} vs case 1 "
            f"{_fmt(x1)}; without noise: case 2 {_fmt(_amp(clean['bartoszewicz-2'], rud))} vs "
            f"case 1 {_fmt(_amp(clean['bartoszewicz-1'], rud))}"
        )
    claim.verdict = _verdict(checks)
    return claim


def _fixed_gains() -> dict[str, float]:
    """The fixed gains of the other controllers, as the registry (the paper) sets them."""
    blc, case1, case2 = (controller(n) for n in ("blc", "bartoszewicz-1", "bartoszewicz-2"))
    assert isinstance(blc, BoundaryLayerSMC) and isinstance(case1, BartoszewiczSMC)
    assert isinstance(case2, BartoszewiczSMC)
    return {"BLC k": max(blc.k), "case 1 k1": max(case1.k1), "case 2 k1": max(case2.k1)}


def _c6(a: Row) -> Claim:
    """C6 -- the adaptive gains stay below the fixed gains of the other methods."""
    bounds = _fixed_gains()
    claim = Claim(
        "C6",
        "Fig. 9",
        "The proposed controller's adaptive gains stay below BLC's "
        f"({bounds['BLC k']:g}) and case 1/2's k1 ({bounds['case 1 k1']:g}, "
        f"{bounds['case 2 k1']:g}).",
    )
    checks = []
    for i in (1, 2):
        kmax = float(a[f"k_hat_{i}_max"])
        checks += [kmax < bound for bound in bounds.values()]
        claim.evidence.append(
            f"max Khat_{i} = {_fmt(kmax)} over the run ("
            + ", ".join(f"below {name} = {b:g}: {kmax < b}" for name, b in bounds.items())
            + ")"
        )
    claim.evidence.append("Khat never decreases, so a longer run can only raise these values")
    claim.verdict = _verdict(checks)
    return claim


def _c7(noisy: Mapping[str, Row]) -> Claim:
    """C7 -- noise sensitivity of delta_b (Fig. 10): proposed least, Bartoszewicz below BLC."""
    claim = Claim(
        "C7",
        "Fig. 10",
        "With noise, the proposed controller's rudders are the least "
        "affected, and Bartoszewicz's less than BLC's.",
    )
    ns = {n: float(noisy[n]["noise_sensitivity_b"]) for n in noisy}
    least = ns["asmc"] < ns["blc"] and ns["asmc"] < ns["bartoszewicz-1"]
    bart_below = ns["bartoszewicz-1"] < ns["blc"]
    claim.evidence.append(
        "noise sensitivity of delta_b (chattering index with noise / without, SPEC §6): "
        + ", ".join(f"{n} {_fmt(v)}" for n, v in ns.items())
    )
    claim.evidence.append(
        "chattering index of delta_b with noise (rad per unit time): "
        + ", ".join(f"{n} {_fmt(float(noisy[n]['chattering_b']))}" for n in noisy)
    )
    lowest = min(noisy, key=lambda n: float(noisy[n]["chattering_b"]))
    claim.evidence.append(
        f"by the SPEC ratio: proposed least affected: {least}; Bartoszewicz "
        f"case 1 below BLC: {bart_below}"
    )
    claim.evidence.append(
        f"(in absolute terms, the lowest chattering index with noise is "
        f"{lowest}'s; the ratio decides the verdict)"
    )
    claim.verdict = _verdict([least, bart_below])
    return claim


def _mark_not_measured(claim: Claim, noisy: Mapping[str, Row], clean: Mapping[str, Row]) -> None:
    """A claim decided by a run that stopped early is ``not measured``, and says which."""
    failed = [
        f"{n} ({which}: {rows[n]['status']})"
        for n in _DECIDED_BY[claim.id]
        for which, rows in (("with noise", noisy), ("without noise", clean))
        if rows[n]["status"] != "ok"
    ]
    if failed:
        claim.verdict = NOT_MEASURED
        claim.evidence.insert(
            0, "a run that decides this claim stopped early: " + ", ".join(failed)
        )


def evaluate_claims(noisy: Mapping[str, Row], clean: Mapping[str, Row]) -> list[Claim]:
    """Decide C1-C7 from metric rows.

    Parameters
    ----------
    noisy, clean : mapping of controller name to metrics row
        :func:`auvsmc.sim.metrics.summary` rows of the paper scenario with and without the 40 dB
        noise (variation and disturbance on), for ``asmc``, ``blc``, ``bartoszewicz-1``,
        ``bartoszewicz-2``. The noisy rows also carry ``noise_sensitivity_s``/``_b``.

    Returns
    -------
    list of Claim
    """
    claims = _decide(noisy, clean)
    for claim, quiet in zip(claims, _decide(clean, clean), strict=True):
        _mark_not_measured(claim, noisy, clean)
        claim.without_noise = _without_noise(claim, quiet, clean)
    return claims


def _decide(rows: Mapping[str, Row], clean: Mapping[str, Row]) -> list[Claim]:
    """C1-C7 decided on ``rows`` (``clean`` gives the noise-free numbers some claims cite)."""
    a, b, c1, c2 = (rows[n] for n in ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2"))
    return [
        _c1(a, c1),
        _c2(a, b, c1),
        _c3(a, b, clean),
        _c4(c1, clean),
        _c5(c1, c2, clean),
        _c6(a),
        _c7(rows),
    ]


def _noise_free(evidence: str) -> str:
    """An evidence line decided on the noise-free runs, worded as such."""
    return evidence.split("; without noise")[0].replace(", with noise", ", without noise")


def _without_noise(claim: Claim, quiet: Claim, clean: Mapping[str, Row]) -> str:
    """One sentence: what the claim's criteria decide on the noise-free runs, and why."""
    if claim.id == "C7":
        return (
            "C7 is about noise: without it every noise sensitivity is 1 by definition, so "
            "there is no noise-free reading."
        )
    if claim.id == "C4":
        return "C4's criteria already use both runs: case 1 must chatter with and without noise."
    if claim.id == "C3":
        return _c3_without_noise(clean)
    same = quiet.verdict == claim.verdict
    verdict = (
        f"{quiet.verdict}, as with noise"
        if same
        else f"{quiet.verdict} (with noise: {claim.verdict})"
    )
    lines = [e for e in quiet.evidence if not e.startswith(("criterion", "Khat never"))]
    numbers = "; ".join(_noise_free(e) for e in lines)
    return f"On the noise-free runs the same criteria give {verdict}: {numbers}."


def _c3_without_noise(clean: Mapping[str, Row]) -> str:
    """C3 in words: whether BLC and the proposed controller chatter without noise."""

    def state(name: str) -> str:
        amps = [_amp(clean[name], rud) for rud in ("s", "b")]
        verb = "chatter" if max(amps) > CHATTER_AMPLITUDE else "do not chatter"
        return f"{verb} ({_fmt(amps[0])} / {_fmt(amps[1])} rad for delta_s / delta_b)"

    return (
        f"Without noise BLC's rudders {state('blc')} and the proposed controller's "
        f"{state('asmc')}, against the {CHATTER_AMPLITUDE} rad threshold: the contrast of "
        "Fig. 4 and Fig. 6 is an effect of the 40 dB noise (which BLC's boundary layer "
        "amplifies), not of the noise-free loop."
        if max(_amp(clean["blc"], r) for r in ("s", "b")) <= CHATTER_AMPLITUDE
        else f"Without noise BLC's rudders {state('blc')} and the proposed controller's "
        f"{state('asmc')}, against the {CHATTER_AMPLITUDE} rad threshold."
    )
