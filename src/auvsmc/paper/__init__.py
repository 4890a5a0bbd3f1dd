"""The paper: the reproduction of its runs, figures 2-10 and claims C1-C7 (SPEC §7-§8).

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers.
"""
