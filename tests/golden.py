"""The paper runs' reference values, and the script that regenerates them.

``tests/data/golden.json`` holds, for seed 0:

- every signal of the four paper runs (``simulate(paper_scenario(), controller(law))``),
  sampled every :data:`STRIDE` samples plus the last one;
- every number of ``reproduce``'s ``metrics.csv`` (16 rows: four laws with and without noise);
- the verdict, statement and evidence of each claim of ``claims.json``.

They pin the paper runs across refactors *and across machines*: :func:`compare` checks them
value by value with the tolerances of :data:`TOLERANCES`, never bytes, because the last bit of
a float follows the CPU's SIMD path (numpy picks its kernels when it is imported, numba
compiles for the host CPU). Bit identity is a property of one machine and is tested where it
holds (workers, resume, Dask: see docs/development.md).

Regenerate after a change that is *meant* to move the numbers, and say why in the commit::

    python tests/golden.py --update

``python tests/golden.py`` (no option) compares this machine's values with the file and
prints the largest relative differences; CI runs the golden tests a second time with numpy's
dispatch forced to its baseline and numba's CPU set to ``generic`` (``.ci/run``).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

REFERENCE = Path(__file__).resolve().parent / "data" / "golden.json"
LAWS = ("asmc", "blc", "bartoszewicz-1", "bartoszewicz-2")
#: Every STRIDE-th sample of each signal is kept (plus the last): 20,001 samples -> 201.
STRIDE = 100

#: Relative tolerance of every float. Measured between numpy's X86_V3 kernels with numba's
#: host CPU and numpy's baseline kernels with numba's ``generic`` CPU (docs/development.md):
#: the signals were equal and the metrics differed by at most 1.4e-16, so 1e-12 leaves a wide
#: margin for other CPUs and library versions and still catches any change of a formula.
RTOL = 1e-12


@dataclass(frozen=True)
class Tolerance:
    """``|a - b| <= max(rtol * max(|a|, |b|), atol)``; ``atol`` is the floor near zero."""

    rtol: float
    atol: float


#: Absolute floors per kind of quantity (name patterns, first match wins). A signal or metric
#: that is zero in exact arithmetic comes out as a rounding residue whose size follows the
#: quantity's own scale, not its value: the floor is 1e-12 of that scale.
TOLERANCES: tuple[tuple[str, Tolerance], ...] = (
    # times (s): convergence and reaching times are multiples of Ts = 1e-3, exact where equal
    (r"(^t$|_time)", Tolerance(RTOL, 1e-12)),
    # chattering index (rad per unit time, up to ~3e3) and effort (rad^2 t, ~1e3)
    (r"(chattering|effort|max_rate|noise_sensitivity)", Tolerance(RTOL, 1e-9)),
    # shares (0..1) and counts of saturated samples
    (r"(share|saturated)", Tolerance(RTOL, 1e-12)),
    # everything else: states (m, rad, m/s, rad/s), rudders (rad), gains, errors, integrals
    (r".", Tolerance(RTOL, 1e-12)),
)


def tolerance(quantity: str) -> Tolerance:
    """The tolerance of one quantity, from the last part of its name."""
    name = quantity.rsplit("/", 1)[-1]
    for pattern, tol in TOLERANCES:
        if re.search(pattern, name):
            return tol
    raise AssertionError(f"no tolerance for {quantity}")  # unreachable: '.' matches all


def _finite(value: float) -> float | str:
    """JSON has no inf/NaN: store them as strings."""
    return value if math.isfinite(value) else str(value)


def _float(value: float | str) -> float:
    return float(value)


def compute() -> dict[str, Any]:
    """This machine's reference values (the paper runs, then ``reproduce``'s tables)."""
    import pandas as pd

    from auvsmc import controller, paper_scenario, simulate
    from auvsmc.paper.reproduce import reproduce

    signals: dict[str, dict[str, list[float | str]]] = {}
    for law in LAWS:
        result = simulate(paper_scenario(), controller(law), seed=0)
        n = len(result["t"])
        keep = [*range(0, n, STRIDE), *([n - 1] if (n - 1) % STRIDE else [])]
        signals[law] = {
            name: [_finite(float(result[name][i])) for i in keep] for name in result.names
        }
    with tempfile.TemporaryDirectory() as tmp:
        reproduce(Path(tmp) / "out", seed=0, figures=False)
        frame = pd.read_csv(Path(tmp) / "out" / "metrics.csv")
        claims = json.loads((Path(tmp) / "out" / "claims.json").read_text())
    metrics = [
        {k: (_finite(float(v)) if isinstance(v, float) else v) for k, v in row.items()}
        for row in frame.to_dict(orient="records")
    ]
    return {"stride": STRIDE, "signals": signals, "metrics": metrics, "claims": claims}


@dataclass(frozen=True)
class Difference:
    """One quantity that differs from the reference."""

    quantity: str
    expected: Any
    actual: Any

    @property
    def relative(self) -> float:
        try:
            a, b = _float(self.expected), _float(self.actual)
        except (TypeError, ValueError):
            return math.inf
        if a == b:
            return 0.0
        scale = max(abs(a), abs(b))
        return abs(a - b) / scale if scale else math.inf

    def __str__(self) -> str:
        return (
            f"{self.quantity}: expected {self.expected!r}, got {self.actual!r} "
            f"(relative difference {self.relative:.3g})"
        )


def _close(quantity: str, expected: Any, actual: Any) -> bool:
    if isinstance(expected, int) and isinstance(actual, int):  # bools and counts: exactly
        return bool(expected == actual)
    if isinstance(expected, str) and expected not in ("inf", "-inf", "nan"):
        return bool(expected == actual)
    a, b = _float(expected), _float(actual)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    tol = tolerance(quantity)
    return abs(a - b) <= max(tol.rtol * max(abs(a), abs(b)), tol.atol)


#: Numbers printed inside a claim's evidence text, compared as numbers (to the printed digits).
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _last_digit(printed: str) -> float:
    """The value of one unit in the last printed digit of a number ("0.703" -> 0.001)."""
    mantissa, _, exponent = printed.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def _evidence_close(expected: str, actual: str) -> bool:
    """Same words; numbers equal, or one unit of their last printed digit apart (rounding)."""
    if _NUMBER.sub("#", expected) != _NUMBER.sub("#", actual):
        return False
    for e, a in zip(_NUMBER.findall(expected), _NUMBER.findall(actual), strict=True):
        unit = max(_last_digit(e), _last_digit(a))
        if e != a and abs(float(e) - float(a)) > 1.001 * unit:
            return False
    return True


def differences(reference: dict[str, Any], current: dict[str, Any]) -> Iterator[Difference]:
    """Every quantity of ``current`` that is not within its tolerance of ``reference``."""
    for law, signals in reference["signals"].items():
        for name, values in signals.items():
            got = current["signals"].get(law, {}).get(name)
            if got is None or len(got) != len(values):
                yield Difference(f"signals/{law}/{name}", f"{len(values)} samples", got)
                continue
            for i, (e, a) in enumerate(zip(values, got, strict=True)):
                if not _close(f"signals/{law}/{name}", e, a):
                    yield Difference(f"signals/{law}/{name}[{i * reference['stride']}]", e, a)
                    break  # the first sample that differs is enough per signal
    if len(current["metrics"]) != len(reference["metrics"]):
        yield Difference("metrics rows", len(reference["metrics"]), len(current["metrics"]))
    for row_e, row_a in zip(reference["metrics"], current["metrics"], strict=False):
        key = f"{row_e['controller']} noise={row_e['noise']}"
        for column, e in row_e.items():
            if column not in row_a or not _close(f"metrics/{column}", e, row_a[column]):
                yield Difference(f"metrics/{key}/{column}", e, row_a.get(column))
    for claim_e, claim_a in zip(reference["claims"], current["claims"], strict=True):
        cid = claim_e["id"]
        for field in ("id", "figure", "statement", "verdict"):
            if claim_e[field] != claim_a[field]:  # discrete: exactly
                yield Difference(f"claims/{cid}/{field}", claim_e[field], claim_a[field])
        for field in ("evidence", "without_noise"):
            e_texts, a_texts = claim_e.get(field), claim_a.get(field)
            e_list = e_texts if isinstance(e_texts, list) else [e_texts]
            a_list = a_texts if isinstance(a_texts, list) else [a_texts]
            if len(e_list) != len(a_list) or not all(
                _evidence_close(str(e), str(a)) for e, a in zip(e_list, a_list, strict=True)
            ):
                yield Difference(f"claims/{cid}/{field}", e_texts, a_texts)


def max_relative(reference: dict[str, Any], current: dict[str, Any]) -> dict[str, float]:
    """The largest relative difference per group (signals, metrics), for the update log."""
    out = {"signals": 0.0, "metrics": 0.0}
    for law, signals in reference["signals"].items():
        for name, values in signals.items():
            for e, a in zip(values, current["signals"][law][name], strict=True):
                d = Difference(name, e, a).relative
                if math.isfinite(d):
                    out["signals"] = max(out["signals"], d)
    for row_e, row_a in zip(reference["metrics"], current["metrics"], strict=True):
        for column, e in row_e.items():
            if isinstance(e, float):
                d = Difference(column, e, row_a[column]).relative
                if math.isfinite(d):
                    out["metrics"] = max(out["metrics"], d)
    return out


def load() -> dict[str, Any]:
    """The committed reference values."""
    return dict(json.loads(REFERENCE.read_text()))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--update", action="store_true", help=f"rewrite {REFERENCE.name}")
    parser.add_argument("--write", type=Path, help="write this machine's values to a file")
    args = parser.parse_args(argv)
    current = compute()
    if args.write:
        args.write.write_text(json.dumps(current, indent=1) + "\n")
    if args.update:
        REFERENCE.parent.mkdir(exist_ok=True)
        REFERENCE.write_text(json.dumps(current, indent=1) + "\n")
        print(f"wrote {REFERENCE}")
        return 0
    reference = load()
    found = list(differences(reference, current))
    for difference in found:
        print(difference)
    print("largest relative differences:", max_relative(reference, current))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
