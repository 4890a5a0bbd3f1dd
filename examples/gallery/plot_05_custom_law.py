"""
A reaching law of your own
==========================

Subclass :class:`auvsmc.SlidingModeController` and write ``reach``: it takes the sliding
variables ``s = (s1, s2)`` and the controller state and returns the reaching term ``R(S)``.
The law runs on the same surfaces and equivalent control as the built-in ones, through the
plain-Python path of the same loop (about 100x slower than compiled, so this run is T = 4).
Here Gao–Hung's power-rate law, which is also built in (``power-rate``): both must agree.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import auvsmc


class PowerRate(auvsmc.SlidingModeController):
    """Gao-Hung power-rate law R_i = -k |s_i|^a sgn(s_i)."""

    k: float = 5.0
    a: float = 0.5

    def reach(self, s, state):
        return tuple(-self.k * abs(si) ** self.a * math.copysign(1.0, si) for si in s)


scenario = auvsmc.paper_scenario(duration=4.0)
mine = auvsmc.simulate(scenario, PowerRate(), seed=0)
builtin = auvsmc.simulate(scenario, auvsmc.controller("power-rate", k=5.0, a=0.5), seed=0)
print(mine.engine, builtin.engine)
print("largest difference in delta_b:", float(np.max(np.abs(mine.delta_b - builtin.delta_b))))

# %%
fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
ax.plot(mine.t, mine.s_1, label="s_1 (plain Python law)")
ax.plot(builtin.t, builtin.s_1, "--", label="s_1 (built-in, compiled)")
ax.set_xlabel("t (normalized)")
ax.set_ylabel("s_1")
ax.legend()
plt.show()
