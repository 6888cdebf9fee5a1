"""core.render: build the geometry, plan the effects, trace chunks of pixels on a thread pool."""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Callable

import numpy as np

from .accel import Geometry
from .adaptive import (adaptive_jobs, mean_shift, neighbour_contrast, refinement_stages,
                       small_object_pixels)
from .errors import SceneError
from .film import Film, check_window
from .integrator import Tracer
from .plan import make_plan
from .scene import Scene
from .settings import RenderSettings
from .stats import EFFECTS, Counters


@dataclass
class RenderResult:
    image: np.ndarray   # (H, W, 4) float32, linear, scene-referred, row 0 at the top
    stats: dict
    # "depth" (H, W), "normal" (H, W, 3), "direct" / "reflection" / "refraction" (H, W, 3)
    # summing to the image, "rays" and "samples" (H, W) per pixel
    passes: dict = field(default_factory=dict)

# on_chunk(first_pixel, rgba, rays): a run of finished window pixels, row-major, as (n, 4)
# float32, and the rays traced so far per kind
ChunkCallback = Callable[[int, np.ndarray, dict], None]


def pixel_ranges(pixel_count: int, samples: int, chunk_size: int) -> list[tuple[int, int]]:
    """Split the image into runs of whole pixels holding about chunk_size camera rays each."""
    per_chunk = max(1, chunk_size // samples)
    return [(s, min(s + per_chunk, pixel_count)) for s in range(0, pixel_count, per_chunk)]


def render(scene: Scene, settings: RenderSettings | None = None, *,
           progress: Callable[[int, int], None] | None = None,
           cancel: Callable[[], bool] | None = None,
           on_chunk: ChunkCallback | None = None,
           window: tuple[int, int, int, int] | None = None) -> RenderResult:
    """Render `scene`, or only the pixel `window` (x0, y0, x1, y1) of it, row 0 at the top.

    progress(done_pixels, total_pixels) and on_chunk are called after each chunk, on the
    calling thread; when cancel() returns True the remaining chunks are skipped (left
    black) and stats["cancelled"] says so. The image is the window's size.
    """
    start = time.perf_counter()
    settings = settings or RenderSettings()
    settings.validate()
    if not isinstance(scene, Scene):
        raise SceneError(f"render: expected a core.Scene, got {type(scene).__name__}")
    scene.validate()
    window = check_window(window, scene.camera.width, scene.camera.height)
    counters = Counters()
    with counters.timed("build"):
        geometry = Geometry(scene, settings.offset_epsilon)
        plan = make_plan(scene, settings)
        tracer = Tracer(scene, settings, geometry, plan, window)

    film = Film(window)
    total = film.pixel_count
    ranges = pixel_ranges(total, settings.samples, settings.chunk_size)
    threads = min(settings.thread_count, len(ranges))
    state = {"cancelled": False, "done": 0}
    refine = np.zeros(total, dtype=bool)

    def run(job):
        if cancel is not None and cancel():
            return None
        return job()

    def collect(results, first_pass: bool):
        for part in results:
            if part is None:
                state["cancelled"] = True
                continue
            px = part.pixels.pixels
            if part.refine is not None:
                refine[px] = part.refine
                if not first_pass:
                    refine[px] |= mean_shift(film.rgba[px, :3], part.pixels.rgb,
                                             settings.adaptive_threshold)
            film.store(part.pixels)
            if not first_pass:      # all the refinement's work is anti-aliasing's cost
                effects = part.counters.effects
                effects["adaptive"] = sum(effects.values())
                for name in EFFECTS[:-1]:
                    effects[name] = 0.0
            counters.merge(part.counters)
            if not first_pass:
                continue
            state["done"] += len(px)
            if on_chunk is not None:
                on_chunk(int(px[0]), film.rgba[px[0]:px[-1] + 1], dict(counters.rays))
            if progress is not None:
                progress(state["done"], total)

    first = [partial(tracer.trace_chunk, a, b) for a, b in ranges]
    with ThreadPoolExecutor(max_workers=max(threads, 1)) as pool:
        dispatch = pool.map if threads > 1 else map     # one thread: no hand-offs
        collect(dispatch(run, first), True)
        if settings.adaptive_threshold > 0 and not state["cancelled"]:
            # Samples that all missed a sub-pixel object cannot tell it is there: its
            # pixels go through every stage.
            small = small_object_pixels(scene, window)
            refine |= small | neighbour_contrast(film.rgba, film.width, film.height,
                                                 settings.adaptive_threshold)
            refined = refine.copy()
            stages = refinement_stages(settings.samples, settings.max_samples)
            for stage, extra in enumerate(stages, start=1):
                pixels = np.flatnonzero(refine | small)
                if not len(pixels) or state["cancelled"]:
                    break
                collect(dispatch(run, adaptive_jobs(tracer, pixels, extra, stage,
                                                    settings.chunk_size)), False)
            refine = refined

    counters.seconds["total"] = time.perf_counter() - start
    stats = {
        "rays": dict(counters.rays),
        "seconds": dict(counters.seconds),
        "effect_seconds": dict(counters.effects),
        "plan": plan.as_dict(),
        "samples_per_pixel": float(film.samples.mean()),
        "refined_pixels": int(refine.sum()) if settings.adaptive_threshold > 0 else 0,
        "pixels": total,
        "threads": threads,
        "chunks": len(ranges),
        "cancelled": state["cancelled"],
        "nonfinite_pixels": film.nonfinite_pixels,
        "window": window,
    }
    return RenderResult(image=film.image(), stats=stats, passes=film.passes())
