"""Imported first by the fork server of the worker pools (:mod:`auvsmc.sim.batch`): the server
exits when the command that started it dies, and so does every worker it forks
(:mod:`auvsmc.sim.pool_lifetime`). Imported anywhere else, it does nothing."""

import sys

from auvsmc.sim.pool_lifetime import arm_fork_server

if "multiprocessing.forkserver" in sys.modules and sys.argv[:1] == ["-c"]:
    arm_fork_server()
