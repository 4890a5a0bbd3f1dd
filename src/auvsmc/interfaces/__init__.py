"""Interfaces to other loops and libraries: a real-time controller, python-control systems and
a Gymnasium environment, each built on the simulation's own controller step.

May import: :mod:`auvsmc.sim`, :mod:`auvsmc.control`, :mod:`auvsmc.model` and the top-level
helpers. python-control and Gymnasium are optional: import their modules explicitly.
"""
