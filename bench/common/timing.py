"""Median wall times, the one way every benchmark here times things."""
from __future__ import annotations

import statistics
import time


def median_seconds(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def timed_render(scene, settings, runs: int):
    """core.render `runs` times: the last result and the median wall time."""
    import core
    result = {}

    def run():
        result["r"] = core.render(scene, settings)

    seconds = median_seconds(run, runs)
    return result["r"], seconds
