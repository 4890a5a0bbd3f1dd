"""Scenario files: the TOML format, its study sections, error messages and field paths.

Owns loading and validating a scenario file into the models (every error at once, with the
field path and a "did you mean"), the ``[study]``, ``[uncertainty]`` and ``[sweep]`` sections
with their distributions, and dotted paths into a file's document.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control`, :mod:`auvsmc.sim` and the top-level
helpers.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
