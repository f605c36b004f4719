"""glibc's allocator told to keep freed memory, so that a training step's large tensors reuse it.

A Q-learner's step allocates tens of megabytes of fresh tensors (64-episode
batches through every layer, online and target, and back).  With glibc's
defaults those blocks are mapped anew or the heap trimmed between steps, so
every step page-faults its memory back in: ≈ 10 % of a Mac-Dec-Q step on
Warehouse-A.  Only where memory comes from changes, never a value computed;
the process keeps its peak footprint instead of returning it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3   # mallopt parameters (malloc.h)
_MMAP_THRESHOLD = 32 << 20    # blocks below this come from the heap (glibc's maximum on 64-bit)
_TRIM_THRESHOLD = 1 << 30     # free memory at the heap's top kept up to this before trimming


@functools.cache
def keep_freed_memory() -> bool:
    """Set the thresholds (once per process); False where the C library is not glibc and nothing changed."""
    try:
        mallopt = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD)) and bool(mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD))
