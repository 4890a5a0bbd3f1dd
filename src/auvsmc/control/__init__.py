"""The controllers (SPEC §2-§3): sliding surfaces, equivalent control and reaching laws.

Owns the sliding variables and the equivalent control of eqs. (13)-(23), the compiled reaching
laws with their parameter layouts and state rates, and the validated controller models with the
registry of named controllers.

May import: :mod:`auvsmc.model` (the plant's coefficient type and names) and the top-level
helpers; never the simulation, files, studies or interfaces.
"""
