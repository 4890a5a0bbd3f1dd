"""Imported by the fork server of :func:`auvsmc.simulate_many`: it loads the compiled kernel
once, so that every worker forked from the server starts with it (instead of each loading it
from numba's cache)."""

from auvsmc.control.controllers import controller
from auvsmc.model.scenario import paper_scenario
from auvsmc.sim.engine import simulate

simulate(paper_scenario(duration=0.01), controller("asmc"), seed=0)
