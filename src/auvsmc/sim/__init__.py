"""Simulation (SPEC §4-§6): the compiled closed loop, one run, many runs, results, metrics.

Owns the vehicle families (``families``: each family's scenario type, engine and episode;
the paper's in ``paper_family``, ``paper_engine``, ``paper_episode``), the paper's closed-loop
kernel (zero-order hold, RK4; its named inputs in ``kernel_inputs``, the sample step in
``sample_step``, the rudders' actuator step in ``rudders``), :func:`simulate`,
:func:`simulate_many`, the :class:`SimulationResult` with its exports, and every SPEC §6
metric with its windows.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control` and the top-level helpers.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
