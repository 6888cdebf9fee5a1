"""Python's cyclic garbage collector, paused while a process loads its kernels.

Start-up makes hundreds of thousands of objects that live as long as the process: Numba's
typing registries, the kernels' modules and dispatchers, their code loaded from the cache.
Collected as they came, generation after generation, they cost a 64x36 `python -m core
render` about 0.1 s of its 0.7-0.8 s (bench/performance/startup.py). A render itself makes
next to no cyclic garbage (9 objects in a whole 480x270 glass stack), so collection waits
until the first render in the process is over. A process of our own (python -m core) then
freezes what start-up made (gc.freeze): none of it is garbage, and later collections need
not walk it again. In Blender, whose objects are not ours to freeze, the collector simply
resumes. Kernels that compile (the first render after an install) are the exception:
Numba's compiler makes cyclic garbage, so it is collected meanwhile
(collecting_while_compiling).
"""
from __future__ import annotations

import gc
from contextlib import contextmanager

FREEZE_AFTER = False        # set by core/__main__.py: the whole process is ours
_started = False            # the first render began: later ones (and nested ones) run as is


@contextmanager
def paused_for_start_up():
    """No cyclic collection during the first render in the process (module docstring);
    a no-op afterwards, and where the collector was already off. Also a decorator."""
    global _started
    if _started or not gc.isenabled():
        yield
        return
    _started = True
    gc.disable()
    try:
        yield
    finally:
        if FREEZE_AFTER:
            gc.freeze()
        gc.enable()


# Young objects between collections while compiling (Python's default is 700).
COMPILE_THRESHOLD = 20000


@contextmanager
def collecting_while_compiling():
    """Collection on, if paused, while kernels compile: Numba's compiler makes cyclic
    garbage as it goes, and a first compile with none collected peaked at 1.23 GB against
    0.64 GB. Less often than Python's default, which spent a fifth of the compile walking
    the heap: the add-on's compile process into an empty cache took 60.7, 68.4 and 69.9 s
    (peak 0.70 GB) against 85.0, 87.3 and 94.3 s at Python's default, the two alternating."""
    enabled, before = gc.isenabled(), gc.get_threshold()
    gc.set_threshold(COMPILE_THRESHOLD, *before[1:])
    gc.enable()
    try:
        yield
    finally:
        gc.set_threshold(*before)
        if not enabled:
            gc.disable()
