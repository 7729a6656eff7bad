"""How flexshape starts worker processes (the sweep's pool, the report's figure pool).

:func:`process_pool` is a :class:`~concurrent.futures.ProcessPoolExecutor` of
clean processes (:func:`clean_process_context`) that leave Ctrl-C to this
process, which then stops them at once, and that exit when this process is
gone (SIGKILLed, say) instead of waiting forever on their task queue.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import multiprocessing.context
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["clean_process_context", "process_pool"]


def clean_process_context() -> multiprocessing.context.BaseContext:
    """Start workers from a clean process ("forkserver", else "spawn"), never by forking this one.

    Forking a process that already ran OpenMP or numba threads (e.g. a report
    that simulated a move before sweeping) kills the children
    ("fork() called from a process already using GNU OpenMP").

    Examples
    --------
    >>> clean_process_context().get_start_method() in ("forkserver", "spawn")
    True
    """
    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    return multiprocessing.get_context(method)


@contextmanager
def process_pool(workers: int, setup: Callable[[], object] | None = None) -> Iterator[cf.ProcessPoolExecutor]:
    """``workers`` clean processes, each running ``setup()`` (picklable) first; shut down on every exit.

    On Ctrl-C the workers are terminated at once, so that running tasks stop
    now rather than when they finish (no public call for it before Python 3.14).

    Examples
    --------
    >>> with process_pool(1) as pool:
    ...     pool.submit(abs, -3).result()
    3
    """
    pool = cf.ProcessPoolExecutor(workers, mp_context=clean_process_context(), initializer=_worker_start, initargs=(os.getpid(), setup))
    try:
        yield pool
    except KeyboardInterrupt:
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _worker_start(parent_pid: int, setup: Callable[[], object] | None, poll_s: float = 0.5) -> None:
    """Worker initializer: leave Ctrl-C to the parent, run ``setup``, and exit when the parent is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group: the parent handles it, and stops us
    if setup is not None:
        setup()

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            try:
                os.kill(parent_pid, 0)
            except (ProcessLookupError, PermissionError):  # gone (or its pid reused by another user)
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()
