"""Imported first by the fork server of the worker pools (:mod:`auvsmc.sim.batch`): the server
exits when the command that started it dies, so that its workers (which die with the server)
never outlive a killed command. Imported anywhere else, it does nothing."""

import sys

from auvsmc.sim.batch import die_with_parent

if "multiprocessing.forkserver" in sys.modules and sys.argv[:1] == ["-c"]:
    die_with_parent()
