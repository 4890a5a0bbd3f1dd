"""Interfaces to other loops and libraries: a real-time controller, python-control systems and
a Gymnasium environment, each built on the simulation's own controller step.

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers. python-control and Gymnasium are optional: import their modules explicitly.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
