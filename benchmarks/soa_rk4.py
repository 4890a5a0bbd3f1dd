"""What structure-of-arrays lanes would buy on this plant: the RK4 of the paper's eqs. (3)-(7)
over L runs in lockstep, written twice.

* ``scalar``: one run after another, every stage's sin/cos inline (what the kernel does);
* ``soa``: L runs in lockstep, structure of arrays, the stage's sin/cos of every lane in a loop
  of their own and the arithmetic in another, so that LLVM can vectorize the arithmetic across
  lanes (numba here has no vector math library: sin/cos stay scalar calls).

Both integrate the same states with the same table rows and agree to the bit. The ratio is what
lockstep lanes could gain on the RK4 (about half of a paper run's kernel time): printed by
``bench_engine.py --lanes``. A random table stands in for a scenario's; the rudders are fixed.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit


@njit(cache=False, inline="always")
def coefficients(table: np.ndarray, node: int) -> tuple[float, ...]:
    """The eight plant coefficients ``a11 .. b22`` of a table row."""
    return (
        table[node, 0],
        table[node, 1],
        table[node, 2],
        table[node, 3],
        table[node, 4],
        table[node, 5],
        table[node, 6],
        table[node, 7],
    )


@njit(cache=False, inline="always")
def deriv(v, r, psi, ds, db, c, u, dv, dr, cx, cy):  # type: ignore[no-untyped-def]
    """eqs. (3)-(7) at one stage (plant_derivative's arithmetic)."""
    uu = u * u
    vd = c[0] * u * v + c[1] * u * r + c[4] * uu * ds + c[5] * uu * db
    rd = c[2] * u * v + c[3] * u * r + c[6] * uu * ds + c[7] * uu * db
    sn, cs = math.sin(psi), math.cos(psi)
    return vd + dv, rd + dr, r, u * cs - v * sn + cx, u * sn + v * cs + cy


@njit(cache=False)
def scalar(table: np.ndarray, n: int, h: float, lanes: int, z0: np.ndarray) -> float:
    """One lane after another, each stage's sin/cos inline."""
    out = 0.0
    for j in range(lanes):
        z = (z0[0, j], z0[1, j], z0[2, j], z0[3, j], z0[4, j])
        for k in range(n):
            row = 2 * k
            y = z
            acc = (0.0, 0.0, 0.0, 0.0, 0.0)
            for st in range(4):
                node = row + (0, 1, 1, 2)[st]
                c = coefficients(table, node)
                d = deriv(
                    y[0],
                    y[1],
                    y[2],
                    0.01,
                    0.02,
                    c,
                    3.0,
                    table[node, 8],
                    table[node, 9],
                    table[node, 12],
                    table[node, 13],
                )
                w = (1.0, 2.0, 2.0, 1.0)[st]
                acc = (
                    acc[0] + w * d[0],
                    acc[1] + w * d[1],
                    acc[2] + w * d[2],
                    acc[3] + w * d[3],
                    acc[4] + w * d[4],
                )
                if st < 3:
                    a = 0.5 * h * (0, 1, 1, 2)[st + 1]
                    y = (
                        z[0] + a * d[0],
                        z[1] + a * d[1],
                        z[2] + a * d[2],
                        z[3] + a * d[3],
                        z[4] + a * d[4],
                    )
            z = (
                z[0] + h / 6 * acc[0],
                z[1] + h / 6 * acc[1],
                z[2] + h / 6 * acc[2],
                z[3] + h / 6 * acc[3],
                z[4] + h / 6 * acc[4],
            )
        out += z[4]
    return out


@njit(cache=False)
def soa(table: np.ndarray, n: int, h: float, lanes: int, z0: np.ndarray) -> float:
    """All lanes in lockstep: sin/cos of every lane, then the arithmetic across lanes."""
    z = z0.copy()
    y = z0.copy()
    acc = np.zeros((5, lanes))
    sn = np.empty(lanes)
    cs = np.empty(lanes)
    for k in range(n):
        row = 2 * k
        for i in range(5):
            for j in range(lanes):
                y[i, j] = z[i, j]
                acc[i, j] = 0.0
        for st in range(4):
            node = row + (0, 1, 1, 2)[st]
            w = (1.0, 2.0, 2.0, 1.0)[st]
            a = 0.5 * h * (0, 1, 1, 2)[st + 1] if st < 3 else 0.0
            for j in range(lanes):
                sn[j] = math.sin(y[2, j])
                cs[j] = math.cos(y[2, j])
            c0, c1, c2, c3, c4, c5, c6, c7 = coefficients(table, node)
            dv, dr, cx, cy = table[node, 8], table[node, 9], table[node, 12], table[node, 13]
            u = 3.0
            uu = u * u
            ds = 0.01
            db = 0.02
            for j in range(lanes):
                v = y[0, j]
                r = y[1, j]
                vd = c0 * u * v + c1 * u * r + c4 * uu * ds + c5 * uu * db + dv
                rd = c2 * u * v + c3 * u * r + c6 * uu * ds + c7 * uu * db + dr
                pd = r
                xd = u * cs[j] - v * sn[j] + cx
                yd = u * sn[j] + v * cs[j] + cy
                acc[0, j] += w * vd
                acc[1, j] += w * rd
                acc[2, j] += w * pd
                acc[3, j] += w * xd
                acc[4, j] += w * yd
                if st < 3:
                    y[0, j] = z[0, j] + a * vd
                    y[1, j] = z[1, j] + a * rd
                    y[2, j] = z[2, j] + a * pd
                    y[3, j] = z[3, j] + a * xd
                    y[4, j] = z[4, j] + a * yd
        for i in range(5):
            for j in range(lanes):
                z[i, j] += h / 6 * acc[i, j]
    return z[4].sum()


def measure(quick: bool) -> None:
    """Print ms per run of both versions for L = 1, 16, 64."""
    n = 500 if quick else 20_000
    table = np.random.default_rng(0).normal(size=(2 * n + 1, 15)) * 0.01
    print(f"\n| RK4 of the plant alone, {n} samples | scalar | lockstep SoA | ratio |")
    print("|---|---|---|---|")
    for lanes in (1, 16, 64):
        z0 = np.random.default_rng(1).normal(size=(5, lanes)) * 0.1
        scalar(table, 10, 1e-3, lanes, z0)
        soa(table, 10, 1e-3, lanes, z0)
        start = time.perf_counter()
        a = scalar(table, n, 1e-3, lanes, z0)
        t_scalar = (time.perf_counter() - start) / lanes
        start = time.perf_counter()
        b = soa(table, n, 1e-3, lanes, z0)
        t_soa = (time.perf_counter() - start) / lanes
        assert a == b, "the two RK4s integrate the same states"
        print(
            f"| L = {lanes} | {t_scalar * 1e3:.2f} ms | {t_soa * 1e3:.2f} ms | "
            f"{t_scalar / t_soa:.2f} |"
        )
