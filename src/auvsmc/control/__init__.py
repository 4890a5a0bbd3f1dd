"""The controllers (SPEC §2-§3): sliding surfaces, equivalent control and reaching laws.

Owns the sliding variables and the equivalent control of eqs. (13)-(23), the compiled reaching
laws with their parameter layouts and state rates, and the validated controller models with the
registry of named controllers.

May import: :mod:`auvsmc.model` (the plant's coefficient type and names) and the top-level
helpers; never the simulation, files, studies or interfaces.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
