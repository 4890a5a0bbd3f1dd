"""The paper: the reproduction of its runs, figures 2-10 and claims C1-C7 (SPEC §7-§8).

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
