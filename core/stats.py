"""Ray counts and stage times of one render (or of one chunk, merged afterwards)."""
from __future__ import annotations

import time
from contextlib import contextmanager

RAY_KINDS = ("camera", "shadow", "reflection", "refraction")
STAGES = ("build", "camera", "intersect", "shadow", "shade", "film", "total")


class Counters:
    """Stage times are exclusive: a stage timed inside another is not counted twice."""

    def __init__(self):
        self.rays = dict.fromkeys(RAY_KINDS, 0)
        self.seconds = dict.fromkeys(STAGES, 0.0)
        self._nested = []   # per open stage: seconds spent in stages opened inside it

    @contextmanager
    def timed(self, stage: str):
        start = time.perf_counter()
        self._nested.append(0.0)
        try:
            yield
        finally:
            elapsed = time.perf_counter() - start
            inner = self._nested.pop()
            self.seconds[stage] += elapsed - inner
            if self._nested:
                self._nested[-1] += elapsed

    def merge(self, other: "Counters") -> None:
        for k, v in other.rays.items():
            self.rays[k] += v
        for k, v in other.seconds.items():
            self.seconds[k] += v
