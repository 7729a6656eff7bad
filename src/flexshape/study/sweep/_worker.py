"""How a local sweep worker process keeps its memory: the freed blocks of one chunk serve the next.

Each move of a chunk allocates megabytes (its reference at 2 kHz over the
move and the hold, the simulation's traces) and frees them when the chunk is
done.  With glibc's defaults the freed heap top is returned to the operating
system and large blocks are mapped afresh, so every chunk faults its pages in
again and the kernel zeroes them: about a third of the evaluator's time was
system time.  A worker process serves only the sweep, so it keeps what it
freed (up to :data:`TRIM_BYTES`) for the next chunk.  Nothing computed
changes, only where the memory comes from.
"""

from __future__ import annotations

import ctypes

__all__ = ["MMAP_BYTES", "TRIM_BYTES", "keep_freed_memory"]

#: Free heap a worker keeps instead of returning it to the system (``M_TRIM_THRESHOLD``).
TRIM_BYTES = 256 << 20
#: Blocks below this come from the heap, not from fresh mappings (``M_MMAP_THRESHOLD``; glibc's largest is 32 MiB).
MMAP_BYTES = 32 << 20
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters


def keep_freed_memory() -> bool:
    """Set this process's allocator to reuse freed memory (glibc); False where the C library has no ``mallopt``.

    Call it only in a process of its own (a pool worker): it holds up to
    :data:`TRIM_BYTES` of freed memory for the rest of the process's life.
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    trim = mallopt(_M_TRIM_THRESHOLD, TRIM_BYTES)
    mapped = mallopt(_M_MMAP_THRESHOLD, MMAP_BYTES)
    return bool(trim and mapped)
