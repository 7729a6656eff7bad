"""How flexshape starts worker processes (the sweep's pool, the report's figure pool)."""

from __future__ import annotations

import multiprocessing
import multiprocessing.context

__all__ = ["clean_process_context"]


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
