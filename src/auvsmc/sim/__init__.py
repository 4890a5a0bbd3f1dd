"""Simulation (SPEC §4-§6): the compiled closed loop, one run, many runs, results, metrics.

Owns the closed-loop kernel (zero-order hold, RK4; its named inputs in ``kernel_inputs``, the
sample step in ``sample_step``, the rudders' actuator step in ``rudders``), :func:`simulate`,
:func:`simulate_many`, the :class:`SimulationResult` and every SPEC §6 metric with its windows.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control` and the top-level helpers.
"""
