"""How much `threads` threads give over one right now: the same nogil compiled loop on one
thread and on `threads` at once (core/kernels/spin.py). These 2 cores are shared with other
work: the figure moves from 1.0x to 2.0x within minutes, so the prediction measures it
rather than calibrating it once. Tracing itself is a poor probe: short traces on threads
are dominated by Python holding the GIL and by the pool's start, and measured 1.0-1.5x
where the render then ran at 1.9x."""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

from .backend import backend_name

PROBE_SECONDS = 0.01       # of one thread's loop, each time
PROBES = 2                 # fastest of this many, in turn


def compute_speedup(threads: int, seconds: float = PROBE_SECONDS) -> float | None:
    """threads x (one thread's time for n) / (time for n on each of `threads` at once),
    between 1 and threads; None with one thread or without the compiled back end."""
    if threads <= 1 or backend_name() != "numba":
        return None
    one, many = compute_times(threads, seconds)
    return min(max(threads * one / many, 1.0), float(threads))


def compute_times(threads: int, seconds: float, probes: int = PROBES) -> tuple[float, float]:
    """(fastest time of one thread's loop, fastest time of that loop on each of `threads`
    at once), the loop sized to take `seconds` on one thread. Compiled back end only."""
    from ..kernels.spin import spin
    spin(10)
    n = 200_000
    start = time.perf_counter()
    spin(n)
    n = max(1000, int(n * seconds / max(time.perf_counter() - start, 1e-6)))
    one = many = float("inf")
    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(spin, [10] * threads))          # the pool's threads started
        for _ in range(probes):
            start = time.perf_counter()
            spin(n)
            one = min(one, time.perf_counter() - start)
            start = time.perf_counter()
            list(pool.map(spin, [n] * threads))
            many = min(many, time.perf_counter() - start)
    return one, many
