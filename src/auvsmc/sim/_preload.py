"""Imported by the fork server of :func:`auvsmc.simulate_many`: it loads the compiled kernels
(the scalar one and the lane engine's) once, so that every worker forked from the server
starts with them (instead of each loading them from numba's cache)."""

from auvsmc.control.controllers import controller
from auvsmc.model.scenario import paper_scenario
from auvsmc.sim.engine import simulate
from auvsmc.sim.lanes import LaneRun, run_lanes

simulate(paper_scenario(duration=0.01), controller("asmc"), seed=0)
run_lanes([LaneRun(paper_scenario(duration=0.01), controller("asmc"), 0)])
