"""Ray counts, stage times and effect times of one render (or of one chunk, merged).

Stages say what kind of work the time went to (Embree queries, shading, ...); effects say
which effect of the image it bought: the camera rays' own hits, shadows, reflection,
refraction, and adaptive anti-aliasing's extra samples (the last is timed by core.render).
A bounce that traces reflected and refracted rays together is shared between the two in
proportion to their numbers; shadow rays' time is the shadow stage, wherever it happened.
"""
from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from .rays import RAY_KINDS, TRACED_KINDS, RayKind

STAGES = ("build", "camera", "intersect", "shadow", "shade", "spawn", "film", "total")
EFFECTS = ("camera", "shadows", "reflection", "refraction", "glossy", "adaptive")
BOUNCE_STAGES = ("intersect", "shadow", "shade", "spawn")   # what one bounce's time is


class Counters:
    """Stage times are exclusive: a stage timed inside another is not counted twice."""

    def __init__(self):
        self.rays = dict.fromkeys(RAY_KINDS, 0)
        self.seconds = dict.fromkeys(STAGES, 0.0)
        self.effects = dict.fromkeys(EFFECTS, 0.0)
        # Kernel-call batches (bounces and shadow batches) and camera chunks traced: each
        # batch costs Python a fixed time besides its rays (the prediction prices both).
        self.batches = self.chunks = 0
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

    @contextmanager
    def per_effect(self, kind: np.ndarray):
        """Share the stage time of a bounce of rays of the given kinds (camera, reflection,
        refraction, glossy) between those effects; its shadow rays' time goes to shadows."""
        before = [self.seconds[k] for k in BOUNCE_STAGES]
        try:
            yield
        finally:
            spent = dict(zip(BOUNCE_STAGES, (self.seconds[k] - b
                                             for k, b in zip(BOUNCE_STAGES, before))))
            shadow = spent.pop("shadow")
            rest = sum(spent.values())
            self.effects["shadows"] += shadow
            share = np.bincount(kind, minlength=len(RayKind)) / max(len(kind), 1)
            for k in TRACED_KINDS:
                self.effects[k.label] += rest * float(share[k])

    def merge(self, other: "Counters") -> None:
        for k, v in other.rays.items():
            self.rays[k] += v
        for k, v in other.seconds.items():
            self.seconds[k] += v
        for k, v in other.effects.items():
            self.effects[k] += v
        self.batches += other.batches
        self.chunks += other.chunks


def shares_text(seconds: dict, keys) -> str:
    """'shadows 41 %, reflection 20 %, ...' for the given keys, largest first, zeros left out."""
    total = sum(seconds.get(k, 0.0) for k in keys)
    if total <= 0:
        return "none"
    parts = sorted(((seconds.get(k, 0.0), k) for k in keys), reverse=True)
    return ", ".join(f"{k} {100 * v / total:.0f} %" for v, k in parts if v > 0)


def time_split_text(stats: dict) -> str:
    """Where a render's time went, by effect and by stage (from core.render's stats)."""
    stages = [s for s in STAGES if s != "total"]
    return (f"by effect: {shares_text(stats['effect_seconds'], EFFECTS)}; "
            f"by stage: {shares_text(stats['seconds'], stages)}")
