"""The vehicle and its test conditions (SPEC §1, §4): the lowest layer.

Owns the plant coefficients (Table 1, eqs. (1)-(2)), the plant's equations of motion
(eqs. (3)-(7), variation (39)), the time-dependent inputs (references, disturbances, ocean
current and the time tables of the loop), the rudders as actuators (limits, servo, delay, dead
band, quantisation), and the validated :class:`Scenario` model with its packed, kernel-ready
form. The scenario's parts: ``bounds`` (shared bounds and field types), ``parts`` (reference,
initial state, parameter variation, noise), ``disturbances`` (disturbances and the ocean
current), ``actuators`` (the rudders); ``scenario`` composes and packs them.

May import: :mod:`auvsmc._jit` and :mod:`auvsmc.io` only; nothing of the other layers.
"""
