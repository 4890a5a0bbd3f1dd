"""The vehicle and its test conditions (SPEC §1, §4): the lowest layer.

Owns the plant coefficients (Table 1, eqs. (1)-(2)), the plant's equations of motion
(eqs. (3)-(7), variation (39)), the time-dependent inputs (references, disturbances, ocean
current and the time tables of the loop), the hull's cross-flow drag (``drag``, the d1, d2 of
eqs. (1)-(2)), the rudders as actuators (limits, servo, delay, dead
band, quantisation), and the validated :class:`Scenario` model with its packed, kernel-ready
form. The scenario's parts: ``bounds`` (shared bounds and field types), ``parts`` (reference,
initial state, parameter variation, noise), ``disturbances`` (disturbances and the ocean
current), ``actuators`` (the rudders); ``scenario`` composes and packs them.

May import: :mod:`auvsmc._jit` and :mod:`auvsmc.io` only; nothing of the other layers.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
