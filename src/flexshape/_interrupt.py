"""Ctrl-C that takes effect within a second, even during a long compiled call.

Python takes a signal only between bytecodes of its main thread.  A long call
into compiled code that releases the GIL (LAPACK, HiGHS) is therefore made in a
helper thread while the main thread waits in short steps (:func:`interruptible`),
and :class:`CtrlC` notes a press even when a library turns the KeyboardInterrupt
into an error of its own.  The CLI exits 130 with one line.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["CtrlC", "interruptible"]

T = TypeVar("T")


def interruptible(func: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``func(*args, **kwargs)`` in a helper thread while this one waits, so that Ctrl-C stops the wait at once.

    Python takes a signal only between bytecodes of the main thread, so one long
    compiled call (a LAPACK SVD, a HiGHS solve, both of which release the GIL)
    would hold Ctrl-C until it returns.  Here the main thread waits in short
    joins and raises KeyboardInterrupt within one of them; the helper thread is
    a daemon, abandoned when the process exits.  Off the main thread (a sweep
    worker's thread) the call is made directly.

    Examples
    --------
    >>> interruptible(sum, [1, 2, 3])
    6
    """
    if threading.current_thread() is not threading.main_thread():
        return func(*args, **kwargs)
    box: dict[str, Any] = {}

    def call() -> None:
        try:
            box["value"] = func(*args, **kwargs)
        except BaseException as exc:  # handed to the waiting thread, raised there
            box["error"] = exc

    worker = threading.Thread(target=call, name=f"flexshape-{getattr(func, '__name__', 'call')}", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if "error" in box:
        raise box["error"]
    return box["value"]


class CtrlC:
    """Context manager that watches Ctrl-C in the main thread, so that no library can hide it.

    Inside it, :attr:`pressed` tells whether Ctrl-C came, even when a library
    turned the KeyboardInterrupt into an error of its own (numba mid-compile).
    A KeyboardInterrupt raised inside a C callback, where Python can only
    report it as "ignored", is sent again 50 ms later.  Outside the main
    thread, or where SIGINT is not Python's default handler (ignored by the
    shell), it changes nothing.

    >>> with CtrlC() as ctrl_c:
    ...     ctrl_c.pressed
    False
    """

    def __init__(self) -> None:
        self.pressed = False
        self._previous: Any = None
        self._hook: Any = None

    def __enter__(self) -> CtrlC:
        if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._previous = signal.signal(signal.SIGINT, self._on_sigint)
            self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        return self

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            sys.unraisablehook = self._hook

    def _on_sigint(self, signum: int, frame: object) -> None:
        self.pressed = True
        raise KeyboardInterrupt

    def _unraisable(self, info: Any) -> None:
        if isinstance(info.exc_value, KeyboardInterrupt):  # raised in a C callback: deliver it again once back in Python
            threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
            return
        self._hook(info)
