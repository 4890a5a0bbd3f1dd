"""Scenario files: the TOML format, its study sections, error messages and field paths.

Owns loading and validating a scenario file into the models (every error at once, with the
field path and a "did you mean"), the ``[study]``, ``[uncertainty]`` and ``[sweep]`` sections
with their distributions, and dotted paths into a file's document.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control`, :mod:`auvsmc.sim` and the top-level
helpers.
"""
