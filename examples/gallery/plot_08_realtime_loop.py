"""
A fixed-rate real-time loop
===========================

:class:`auvsmc.interfaces.realtime.RealTimeController` runs the very controller step of the
simulation loop on measurements that come from outside (a vehicle, another simulator). Here
the outside world is the nominal plant, integrated by the caller with one RK4 step per 1 ms
sample with the rudders held, for T = 4 (4,000 samples). The constructor also takes the
rudder limits of your vehicle (``max_angle``, ``max_rate``); the paper's rudders are
unlimited, as here.
"""

import math
import time

import matplotlib.pyplot as plt
import numpy as np

from auvsmc import controller
from auvsmc.interfaces import RealTimeController
from auvsmc.model import NO_FORCING, plant_derivative

TS, STEPS = 1e-3, 4000
rt = RealTimeController(controller("asmc"), ts=TS)
rt.reset()
coef = rt.coefficients


def f(x, d):
    return np.array(plant_derivative(x[0], x[1], x[2], (d[0], d[1]), coef, 3.0, NO_FORCING))


x = np.array([0.0, 0.0, -math.pi / 6, 0.0, 0.8])  # the paper's initial state
log, step_times = [], []
for k in range(STEPS):  # your fixed-rate loop
    t = k * TS
    ref = (
        2 * math.sin(t),
        2 * math.cos(t),
        -2 * math.sin(t),  # y_d, y_d', y_d''
        math.sin(t),
        math.cos(t),
        -math.sin(t),
    )  # psi_d, psi_d', psi_d''
    start = time.perf_counter()
    d = rt.step(t, (x[0], x[1], x[2], x[4]), ref)  # measured v, r, psi, y
    step_times.append(time.perf_counter() - start)
    k1 = f(x, d)  # the "vehicle": one RK4 step, rudders held
    k2 = f(x + TS / 2 * k1, d)
    k3 = f(x + TS / 2 * k2, d)
    k4 = f(x + TS * k3, d)
    x = x + TS / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    log.append((t, x[4], ref[0], x[2], ref[3], *d))

# %%
# The first call loads the compiled step; after it, one step takes microseconds.
times = np.array(step_times[1:]) * 1e6
print(
    f"first step {step_times[0] * 1e3:.1f} ms; later steps: median {np.median(times):.1f} us, "
    f"99th percentile {np.percentile(times, 99):.1f} us"
)
t, y, y_d, psi, psi_d, ds, db = np.array(log).T
fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True, layout="constrained")
axes[0].plot(t, y, label="y")
axes[0].plot(t, y_d, "k--", lw=1, label="y_d")
axes[0].plot(t, psi, label="psi")
axes[0].plot(t, psi_d, "k:", lw=1, label="psi_d")
axes[0].legend(fontsize=8)
axes[1].plot(t, ds, lw=0.7, label="δ_s")
axes[1].plot(t, db, lw=0.7, label="δ_b")
axes[1].set_xlabel("t (normalized)")
axes[1].set_ylabel("rudders (rad)")
axes[1].legend(fontsize=8)
plt.show()
