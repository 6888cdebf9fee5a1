"""Keeping freed memory for the next batch instead of handing it back to the system.

Every stage allocates its output arrays afresh (one to ten MB a batch). glibc serves
blocks that large with mmap and unmaps them on free, so the next batch touches new pages,
and on these virtual machines a page fault costs several microseconds: a kernel that
fills 4 MB of new arrays took 6.7 ms, against 0.45 ms once the blocks come from the heap
and stay there (measured with numba on this 2-core machine). So, once per process, large
blocks are taken from the heap and the heap is not trimmed while rendering; after a render
`release()` gives the free memory back (after the last of a run of renders held together,
held()). Only glibc has these knobs (mallopt,
malloc_trim); elsewhere, or if the host process brings its own allocator, nothing changes.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import sys
from contextlib import contextmanager

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
_KEEP = 1 << 30          # blocks up to 1 GiB come from the heap
_state = {"libc": None, "kept": False, "held": 0}


def _glibc():
    if _state["libc"] is None:
        _state["libc"] = False
        if sys.platform.startswith("linux"):
            try:
                libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                if hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim"):
                    _state["libc"] = libc
            except OSError:
                pass
    return _state["libc"]


def keep_freed_memory() -> bool:
    """Serve large blocks from the heap and keep freed ones; True if glibc took it."""
    libc = _glibc()
    if libc and not _state["kept"]:
        _state["kept"] = bool(libc.mallopt(_M_MMAP_THRESHOLD, _KEEP)
                              and libc.mallopt(_M_TRIM_THRESHOLD, _KEEP))
    return _state["kept"]


def release() -> None:
    """Give the heap's free memory back to the system (after a render), unless renders
    are being held together (held())."""
    libc = _glibc()
    if libc and _state["kept"] and not _state["held"]:
        libc.malloc_trim(0)


@contextmanager
def held():
    """The renders inside give nothing back between them, only at the end: a pilot's
    bands are many small renders, and each found its arrays' pages handed back by the one
    before and touched them anew (three spheres' bands cost 294 ns a ray that way,
    against 227 held, in one process; the frame's own rays 189)."""
    _state["held"] += 1
    try:
        yield
    finally:
        _state["held"] -= 1
        release()
