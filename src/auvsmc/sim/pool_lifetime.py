"""Worker processes that die with the command that started them, however it dies.

A pool on Linux runs behind a fork server (:func:`auvsmc.sim.batch.worker_pool`): the command
starts the server, the server forks the workers. Python's own shutdown signal cannot stop
them after a ``kill -9`` of the command: every worker holds a copy of the pipe by which the
server learns that the command is gone, and the workers wait for tasks on queues they hold
both ends of. So each process asks the kernel to kill it when its parent dies
(``prctl(PR_SET_PDEATHSIG)``; elsewhere a daemon thread watches the parent's PID), and checks,
*after* asking, that its parent is still the process that started it. The check compares PIDs
and is race-free: a parent that died before the request has handed its child to another
process (``getppid()`` changes), whereas a test of whether the old PID still exists would take
a dead, not yet reaped parent for a living one.

- The fork server arms itself when it imports :mod:`auvsmc.sim._forkserver` (its parent: the
  command, named by :data:`POOL_OWNER` in the environment).
- It arms each worker in the child right after ``fork()`` (:func:`arm_forked_children`),
  before the worker reads its task, so that no worker is ever unarmed while the server lives.
- A worker started otherwise ("spawn", where there is no fork server) arms itself in its
  initializer (:func:`arm_worker`); its parent is the command.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time

__all__ = [
    "POOL_OWNER",
    "arm_fork_server",
    "arm_forked_children",
    "arm_worker",
    "die_with_parent",
]

_PR_SET_PDEATHSIG = 1
#: Environment variable naming the PID of the command that started a worker pool.
POOL_OWNER = "AUVSMC_POOL_OWNER"

# Whether this process is armed already (a worker forked by the fork server is armed by the
# server's at-fork hook, before its initializer runs).
_armed = False


def die_with_parent(expected_parent: int) -> None:
    """Make this process exit when its parent dies, and exit now if it has already.

    Parameters
    ----------
    expected_parent : int
        PID of the process that started this one. If ``os.getppid()`` differs once the kernel
        watches the parent, the parent died before: the process exits at once (status 1).
    """
    global _armed
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
                if os.getppid() != expected_parent:
                    os._exit(1)  # the parent died before the kernel watched it
                _armed = True
                return
    threading.Thread(target=_watch_parent, args=(expected_parent,), daemon=True).start()
    _armed = True


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def _owner() -> int:
    """The command that started the pool (:data:`POOL_OWNER`), else this process's parent."""
    with contextlib.suppress(KeyError, ValueError):
        return int(os.environ[POOL_OWNER])
    return os.getppid()


def arm_forked_children() -> None:
    """In a fork server: arm every child right after ``fork()``, against this server."""
    server = os.getpid()

    def arm_child() -> None:
        die_with_parent(server)

    os.register_at_fork(after_in_child=arm_child)


def arm_worker() -> None:
    """In a worker's initializer: arm it against the command if the fork server has not."""
    if not _armed:
        die_with_parent(_owner())


def arm_fork_server() -> None:
    """In a fork server: arm it against the command, then each worker it forks."""
    die_with_parent(_owner())
    arm_forked_children()
