"""A hand-written, allocation-free numba loop of the paper run: the speed baseline of auvsmc.

Everything is specialised to the paper scenario (SPEC §4): scalars only, one ``sin`` for the
parameter variation per RK4 stage, the 0.5 step disturbance on v' and r', noise on y and psi.
It records the same signals as ``auvsmc.simulate`` (state, S, rudders, Khat, disturbance), so
that it does the same work, and it is written independently of auvsmc's kernels: the test
``tests/test_batch.py::test_handwritten_baseline_agrees`` checks that both agree to
rounding.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

A = np.array([[-1.4776, -0.3083], [-1.8673, -1.2682]])
B = np.array([[0.2271, 0.1454], [-1.9159, 1.2112]])

#: Law ids of this baseline.
ASMC, BLC, BART = 0, 1, 2


@numba.njit(cache=True, nogil=True, fastmath=False)
def run(
    law: int,
    p: NDArray[np.float64],
    noise_y: NDArray[np.float64],
    noise_psi: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    out_x: NDArray[np.float64],
    out_s: NDArray[np.float64],
    out_delta: NDArray[np.float64],
    out_k: NDArray[np.float64],
    out_d: NDArray[np.float64],
) -> None:
    """Paper run, Ts = 1e-3, RK4 with one step per sample; ``p`` holds the law's parameters.

    ASMC: ``p = [eps, omega, alpha1, alpha2, beta1, beta2]``; BLC: ``[k1, k2, phi]``;
    Bartoszewicz: ``[k1, k2, s0]``.
    """
    u = 3.0
    uu = u * u
    lam1 = lam2 = 5.0
    ts = 1e-3
    a11, a12, a21, a22 = a[0, 0], a[0, 1], a[1, 0], a[1, 1]
    b11, b12, b21, b22 = b[0, 0], b[0, 1], b[1, 0], b[1, 1]
    v, r, psi, xn, y = 0.0, 0.0, -math.pi / 6, 0.0, 0.8
    kh1 = kh2 = 0.0
    kv = np.empty(4)
    kr = np.empty(4)
    kp = np.empty(4)
    kx = np.empty(4)
    ky = np.empty(4)
    n = out_x.shape[0]
    for k in range(n):
        t = k * ts
        out_x[k, 0], out_x[k, 1], out_x[k, 2], out_x[k, 3], out_x[k, 4] = v, r, psi, xn, y
        out_k[k, 0], out_k[k, 1] = kh1, kh2
        dist = 0.5 if 5.0 <= t < 10.0 else 0.0
        out_d[k, 0] = dist
        out_d[k, 1] = dist
        # Reference [2 sin t, sin t] and derivatives.
        st, ct = math.sin(t), math.cos(t)
        yd, yd1, yd2 = 2.0 * st, 2.0 * ct, -2.0 * st
        pd, pd1, pd2 = st, ct, -st
        # Measurement and surfaces.
        ym = y + noise_y[k]
        pm = psi + noise_psi[k]
        sp, cp = math.sin(pm), math.cos(pm)
        ydot = u * sp + v * cp
        s1 = (ydot - yd1) + lam1 * (ym - yd)
        s2 = (r - pd1) + lam2 * (pm - pd)
        out_s[k, 0], out_s[k, 1] = s1, s2
        # Reaching term.
        if law == ASMC:
            nrm = math.sqrt(s1 * s1 + s2 * s2)
            den1 = p[4] + math.exp(-p[2] * nrm)
            den2 = p[5] + math.exp(-p[3] * nrm)
            r1 = -kh1 * (s1 + p[0]) / den1
            r2 = -kh2 * (s2 + p[0]) / den2
            kh1 += ts * p[1] * (s1 + p[0]) ** 2 / den1
            kh2 += ts * p[1] * (s2 + p[0]) ** 2 / den2
        elif law == BLC:
            r1 = -p[0] * min(1.0, max(-1.0, s1 / p[2]))
            r2 = -p[1] * min(1.0, max(-1.0, s2 / p[2]))
        else:
            r1 = -p[0] * p[2] / (p[2] + abs(s1)) * s1 - p[1] * ((s1 > 0) - (s1 < 0))
            r2 = -p[0] * p[2] / (p[2] + abs(s2)) * s2 - p[1] * ((s2 > 0) - (s2 < 0))
        # Equivalent control (eq. 18 with the nominal coefficients).
        w1 = yd2 - lam1 * (ydot - yd1) - ((a11 * u * cp - r * sp) * v + (u * cp + a12 * u * cp) * r)
        w1 += r1
        w2 = pd2 - lam2 * (r - pd1) - (a21 * u * v + a22 * u * r) + r2
        m11, m12, m21, m22 = b11 * uu * cp, b12 * uu * cp, b21 * uu, b22 * uu
        det = m11 * m22 - m12 * m21
        ds = (m22 * w1 - m12 * w2) / det
        db = (-m21 * w1 + m11 * w2) / det
        out_delta[k, 0], out_delta[k, 1] = ds, db
        if k == n - 1:
            break
        # RK4 over [t, t + ts], coefficients varied at every stage.
        h = ts
        for stage in range(4):
            c = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
            ts_ = t + c * h
            if stage == 0:
                vv, rr, pp = v, r, psi
            else:
                vv = v + c * h * kv[stage - 1]
                rr = r + c * h * kr[stage - 1]
                pp = psi + c * h * kp[stage - 1]
            f = 1.0 + 0.5 * math.sin(0.5 * ts_)
            dd = 0.5 if 5.0 <= ts_ < 10.0 else 0.0
            kv[stage] = f * (a11 * u * vv + a12 * u * rr + b11 * uu * ds + b12 * uu * db) + dd
            kr[stage] = f * (a21 * u * vv + a22 * u * rr + b21 * uu * ds + b22 * uu * db) + dd
            kp[stage] = rr
            sn, cs = math.sin(pp), math.cos(pp)
            kx[stage] = u * cs - vv * sn
            ky[stage] = u * sn + vv * cs
        v += h / 6.0 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3])
        r += h / 6.0 * (kr[0] + 2.0 * kr[1] + 2.0 * kr[2] + kr[3])
        psi += h / 6.0 * (kp[0] + 2.0 * kp[1] + 2.0 * kp[2] + kp[3])
        xn += h / 6.0 * (kx[0] + 2.0 * kx[1] + 2.0 * kx[2] + kx[3])
        y += h / 6.0 * (ky[0] + 2.0 * ky[1] + 2.0 * ky[2] + ky[3])


PARAMS = {
    "asmc": (ASMC, np.array([0.05, 3.0, 0.05, 1.0, 0.1, 0.2])),
    "blc": (BLC, np.array([8.0, 8.0, 0.1])),
    "bartoszewicz-1": (BART, np.array([6.0, 1.0, 0.1])),
    "bartoszewicz-2": (BART, np.array([15.0, 0.2, 1.0])),
}


def simulate_handwritten(
    name: str, noise_y: NDArray[np.float64], noise_psi: NDArray[np.float64]
) -> dict[str, NDArray[np.float64]]:
    """Run the baseline for controller ``name`` with the given noise samples (N+1 each)."""
    law, p = PARAMS[name]
    n = noise_y.shape[0]
    out = {
        "x": np.empty((n, 5)),
        "s": np.empty((n, 2)),
        "delta": np.empty((n, 2)),
        "k": np.empty((n, 2)),
        "d": np.empty((n, 2)),
    }
    run(law, p, noise_y, noise_psi, A, B, out["x"], out["s"], out["delta"], out["k"], out["d"])
    return out
