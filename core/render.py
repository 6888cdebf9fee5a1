"""core.render: build the geometry, plan the effects, trace chunks of pixels on a thread pool."""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .accel import Geometry
from .errors import SceneError
from .integrator import ChunkResult, Tracer
from .plan import make_plan
from .scene import Scene
from .settings import RenderSettings
from .stats import Counters


@dataclass
class RenderResult:
    image: np.ndarray   # (H, W, 4) float32, linear, scene-referred, row 0 at the top
    stats: dict


def pixel_ranges(pixel_count: int, samples: int, chunk_size: int) -> list[tuple[int, int]]:
    """Split the image into runs of whole pixels holding about chunk_size camera rays each."""
    per_chunk = max(1, chunk_size // samples)
    return [(s, min(s + per_chunk, pixel_count)) for s in range(0, pixel_count, per_chunk)]


def render(scene: Scene, settings: RenderSettings | None = None, *,
           progress: Callable[[int, int], None] | None = None,
           cancel: Callable[[], bool] | None = None) -> RenderResult:
    """Render `scene`. progress(done_pixels, total_pixels) is called after each chunk;
    when cancel() returns True the remaining chunks are skipped (left black)."""
    start = time.perf_counter()
    settings = settings or RenderSettings()
    settings.validate()
    if not isinstance(scene, Scene):
        raise SceneError(f"render: expected a core.Scene, got {type(scene).__name__}")
    scene.validate()
    counters = Counters()
    with counters.timed("build"):
        geometry = Geometry(scene)
        plan = make_plan(scene, settings)
        tracer = Tracer(scene, settings, geometry, plan)

    width, height = scene.camera.width, scene.camera.height
    total = width * height
    rgb = np.zeros((total, 3), dtype=np.float32)
    alpha = np.zeros(total, dtype=np.float32)
    ranges = pixel_ranges(total, settings.samples, settings.chunk_size)
    cancelled = False

    def run(span):
        if cancel is not None and cancel():
            return None
        return tracer.trace_chunk(*span)

    def collect(results):
        nonlocal cancelled
        done = 0
        for part in results:
            if part is None:
                cancelled = True
                continue
            _store(part, rgb, alpha, counters)
            done += len(part.alpha)
            if progress is not None:
                progress(done, total)

    threads = min(settings.thread_count, len(ranges))
    if threads <= 1:
        collect(map(run, ranges))
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            collect(pool.map(run, ranges))

    image = np.concatenate([rgb, alpha[:, None]], axis=1).reshape(height, width, 4)
    bad = ~np.isfinite(image).all(axis=2)
    image[bad] = 0.0
    counters.seconds["total"] = time.perf_counter() - start
    stats = {
        "rays": dict(counters.rays),
        "seconds": dict(counters.seconds),
        "plan": plan.as_dict(),
        "samples_per_pixel": settings.samples,
        "pixels": total,
        "threads": threads,
        "chunks": len(ranges),
        "cancelled": cancelled,
        "nonfinite_pixels": int(bad.sum()),
    }
    return RenderResult(image=image, stats=stats)


def _store(part: ChunkResult, rgb, alpha, counters: Counters) -> None:
    end = part.first_pixel + len(part.alpha)
    rgb[part.first_pixel:end] = part.rgb
    alpha[part.first_pixel:end] = part.alpha
    counters.merge(part.counters)
