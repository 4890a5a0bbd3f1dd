"""The engine's defaults that a command line shows before it runs anything.

A module of constants only, so that ``auvsmc --help`` and a command's options read them
without importing the engine (numba and the compiled kernel, most of a second).
"""

__all__ = ["CHUNK_SIZE", "DEFAULT_LANES"]

#: Runs per task sent to a worker (the one default of every batch and study): large enough
#: that task overhead is small against the few-millisecond runs, small enough that an
#: interrupt loses little, the load balances and the progress bar moves.
CHUNK_SIZE = 250

#: Runs per batch of the lane engine (:mod:`auvsmc.sim.lanes`) when the caller does not say:
#: beyond a few lanes the batch's cost per run is flat (docs/performance.md, the L sweep of
#: benchmarks/bench_engine.py), and a smaller batch wastes less of a chunk's last one.
DEFAULT_LANES = 16
