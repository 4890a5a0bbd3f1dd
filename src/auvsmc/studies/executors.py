"""Executors for studies besides the default local process pool: Dask.

:func:`dask_executor` gives a :class:`concurrent.futures.Executor` on a Dask cluster (a new
local one, or a running one), for :func:`auvsmc.studies.runner.run_study`.
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import os
from collections.abc import Iterator
from concurrent.futures import Executor, InvalidStateError

from auvsmc.sim.batch import ignore_interrupts

__all__ = ["dask_executor"]


def _quiet_logs() -> None:
    """Silence distributed's log in this (worker or nanny) process: the command stops it, and
    a worker that meets the closing scheduler would log a traceback of the broken heartbeat."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    # tornado's loop logs the callbacks of the futures cancelled as the cluster closes.
    logging.getLogger("tornado.application").setLevel(logging.CRITICAL)


def _not_a_cancelled_future(record: logging.LogRecord) -> bool:
    """False for distributed's known noise: its executor sets the result of a future that the
    study had cancelled (after Ctrl-C), and tornado's loop logs the InvalidStateError."""
    exc = record.exc_info[1] if record.exc_info else None
    return not isinstance(exc, InvalidStateError)


@contextlib.contextmanager
def dask_executor(address: str | None = None, workers: int | None = None) -> Iterator[Executor]:
    """A :class:`concurrent.futures.Executor` on Dask: a new local cluster, or ``address``.

    Parameters
    ----------
    address : str, optional
        Scheduler of a running cluster (``tcp://HOST:PORT``); ``None`` starts a local cluster
        of single-threaded worker processes.
    workers : int, optional
        Workers of the local cluster; ``None``: every core.

    Raises
    ------
    ImportError
        If dask.distributed is not installed (``pip install 'auvsmc[dask]'``).
    """
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError("--dask needs dask.distributed: pip install 'auvsmc[dask]'") from None
    with contextlib.ExitStack() as stack:
        tornado_log = logging.getLogger("tornado.application")
        tornado_log.addFilter(_not_a_cancelled_future)
        stack.callback(tornado_log.removeFilter, _not_a_cancelled_future)
        if address is None:
            # The workers' statistical profiler samples every thread's stack every 10 ms;
            # measured here, it costs about a tenth of the throughput of these short tasks.
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                cluster = stack.enter_context(
                    LocalCluster(
                        n_workers=workers or os.cpu_count() or 1,
                        threads_per_worker=1,
                        processes=True,
                        # Its HTTP server on any free port: the default 8787 may be taken.
                        dashboard_address=":0",
                    )
                )
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(address))
        # Every worker imports auvsmc and loads the compiled kernel now, as the fork server
        # of the process pool does, so that the first chunks do not pay for it (and a worker
        # that cannot import auvsmc fails here, with its error).
        client.run(importlib.import_module, "auvsmc.sim._preload")
        if address is None:
            # Ctrl-C reaches the local workers too (one process group); the command stops them
            # itself, so their own KeyboardInterrupt tracebacks would only be noise.
            client.run(ignore_interrupts)
        try:
            yield client.get_executor()
        except KeyboardInterrupt:
            # Stopping the cluster mid-task makes distributed log each cancelled task, killed
            # worker and broken heartbeat, here and in the local workers; after Ctrl-C the
            # command says what happened itself.
            _quiet_logs()
            if address is None:
                with contextlib.suppress(Exception):
                    client.run(_quiet_logs)
                    client.run(_quiet_logs, nanny=True)
            raise
