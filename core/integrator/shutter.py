"""Motion blur: a scene that moves over the shutter rendered as time slices, averaged.

core/scene/motion.py says what moves and at which instants the slices sit. Here: slice k
is one ordinary render (core/integrator/render.py) of the scene as it stands at its
instant, with its share of the samples: a block of the pixel's samples (render's
sample_block), so that the slices' pixel jitter and light samples are the strata and keys
of one render of all the samples, each block at its instant. The slices are averaged by
their pixels' sample counts (core/integrator/combine.py), as a target's passes are. So
every ray of one sample sees one instant, and both back ends trace exactly what they trace
without motion. The price: each slice builds its BVH again (the instances moved; not where
only the camera moves) and pays a render's fixed cost; docs/accuracy.md measures it.

A scene without motion, or whose motion moves nothing, is one render, as before.
"""
from __future__ import annotations

import time
from dataclasses import replace

from ..scene.scene import Scene
from ..settings import RenderSettings
from .combine import combine
from .render import RenderResult
from .render import render as render_instant
from .time_limit import check_time


def slice_count(settings: RenderSettings) -> int:
    """Time slices of a moving scene: time_samples, but never more than the samples."""
    return max(1, min(settings.time_samples, settings.samples))


def slice_samples(samples: int, count: int) -> list[int]:
    """samples shared among count slices, the first ones taking the remainder."""
    return [samples // count + (k < samples % count) for k in range(count)]


def render(scene, settings: RenderSettings | None = None, **kwargs) -> RenderResult:
    """core.render's one pass: over the shutter when the scene moves, else one instant."""
    settings = settings or RenderSettings()
    settings.validate()
    motion = scene.motion if isinstance(scene, Scene) else None
    if motion is None or not motion.moves:
        return render_instant(scene, settings, **kwargs)
    scene.validate()
    window = kwargs.get("window")
    w, h = scene.camera.width, scene.camera.height
    pixels = (w * h if window is None else (window[2] - window[0]) * (window[3] - window[1]))
    check_time(scene, settings, pixels)      # all slices together, before any is traced
    return render_slices(scene, motion, settings, **kwargs)


def render_slices(scene, motion, settings: RenderSettings, *, progress=None, cancel=None,
                  geometry=None, keep_geometry: bool = False, **kwargs) -> RenderResult:
    """The slices one after another (module docstring). Where only the camera moves, the
    shapes stand still and every slice traces one BVH (a handed-over one too); where
    anything else moves, each slice builds its own."""
    start = time.perf_counter()
    count = slice_count(settings)
    times = motion.slice_times(count)
    shares = slice_samples(settings.samples, count)
    still_shapes = not motion.instances and not motion.meshes
    shared = geometry if still_shapes else None
    results, first = [], 0
    for k, (t, samples) in enumerate(zip(times, shares)):
        step = None if progress is None else \
            (lambda done, total, k=k: progress(k * total + done, count * total))
        results.append(render_instant(motion.scene_at(scene, float(t)),
                                      slice_settings(settings, samples), progress=step,
                                      cancel=cancel, sample_block=(first, settings.samples),
                                      geometry=shared, keep_geometry=still_shapes,
                                      **kwargs))
        shared = results[-1].geometry if still_shapes else None
        first += samples
        if results[-1].stats["cancelled"]:
            break
    out = combine(results, shares[:len(results)])
    out.geometry = shared if keep_geometry else None
    out.stats["time_slices"] = {"count": count, "times": [float(t) for t in times],
                                "samples": shares}
    out.stats["seconds"]["total"] = time.perf_counter() - start
    return out


def slice_settings(settings: RenderSettings, samples: int) -> RenderSettings:
    """A slice's settings: its samples, adaptive refinement scaled alike."""
    extra = {}
    if settings.adaptive_threshold > 0:
        scaled = round(settings.max_samples * samples / settings.samples)
        extra["max_samples"] = max(samples + 1, scaled)
    return replace(settings, samples=samples, **extra)
