"""Progressive refinement for an interactive view: coarse levels first, restart on change.

A viewport shows level after level of the same view: 1/8 of the resolution at one sample,
then 1/4, 1/2 and full resolution, then adaptive anti-aliasing up to the viewport's sample
count. Each level is an ordinary core.render of the scene, so the view at level k *is* the
final image with level k's settings: no denoiser. The levels before the last are quick
(one ray per light and per rough lobe, Draft's depth and cutoff); the last has the scene's
own knobs.

The render thread works only on core objects (a Scene, a Camera, RenderSettings) handed
over by the caller; what it makes goes into a locked FrameBuffer, and `notify()` tells the
caller that a new level is there (in Blender: RenderEngine.tag_redraw, which only sets a
flag that the window manager polls). A change (submit) bumps a generation number; the
level in flight sees it at its next chunk and the thread starts again from the coarsest.
"""
from __future__ import annotations

import copy
import threading
import time
import traceback
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..errors import SceneError, SettingsError
from ..scene.camera import Camera
from ..scene.scene import Scene
from ..settings import RenderSettings
from ..wavefront.film import OPTIONAL_PASSES
from .presets import PRESETS
from .render import render

# Adaptive threshold of the anti-aliasing level when the scene's own is off.
VIEWPORT_THRESHOLD = 0.02
# Rays per chunk: a change is seen after at most one chunk (milliseconds at 1 spp).
VIEWPORT_CHUNK = 8192
# Largest finite half float is 65504: brighter values would turn into Inf in RGBA16F.
HALF_MAX = 65000.0
# A quick level is a preview whose error nobody reads: without the error pass, a level of
# one sample traces no error probes (core/integrator/error_probes.py; up to half again
# its camera samples on a small level).
QUICK_PASSES = tuple(p for p in OPTIONAL_PASSES if p != "error")


@dataclass(frozen=True)
class Level:
    divider: int                 # the image is (width / divider) x (height / divider)
    settings: RenderSettings
    quick: bool = False          # with quick_settings

    @property
    def label(self) -> str:
        size = "full resolution" if self.divider == 1 else f"1/{self.divider} resolution"
        if self.settings.adaptive_threshold > 0:
            return f"{size}, adaptive up to {self.settings.max_samples} samples"
        text = f"{size}, {self.settings.samples} sample" + ("s" * (self.settings.samples > 1))
        return text + (", quick" if self.quick else "")


def quick_settings(settings: RenderSettings) -> RenderSettings:
    """A quick level's knobs: one shadow ray per light (the world's light too) and one ray
    per rough lobe, and no deeper or weaker branches than the Draft preset traces."""
    draft = PRESETS["draft"]
    return replace(settings, area_samples=1, glossy_samples=1, world_samples=1,
                   max_depth=min(settings.max_depth, draft["max_depth"]),
                   cutoff=max(settings.cutoff, draft["cutoff"]))


def levels(base: RenderSettings, start_divider: int = 8, samples: int = 16) -> list[Level]:
    """The refinement plan: start_divider, halving to 1, at one sample; then adaptive AA.

    `base` gives the other knobs (depth, cutoff, area and glossy samples, threads); its own
    threshold, if on, is the anti-aliasing level's. Every level but the last is quick
    (quick_settings; docs/performance.md has what that saves); the last level has all of
    base's knobs, so the picture the viewport settles on is the final render at Viewport
    Samples.
    """
    if start_divider < 1 or samples < 1:
        raise SettingsError(f"viewport: start divider ({start_divider}) and samples "
                            f"({samples}) must be at least 1")
    one_sample = replace(base, samples=1, adaptive_threshold=0.0)
    quick = quick_settings(one_sample)
    plan, divider = [], int(start_divider)
    while divider > 1:
        plan.append(Level(divider, quick, quick=True))
        divider //= 2
    if samples > 1:
        threshold = base.adaptive_threshold or VIEWPORT_THRESHOLD
        plan.append(Level(1, quick, quick=True))
        plan.append(Level(1, replace(one_sample, adaptive_threshold=threshold,
                                     max_samples=int(samples))))
    else:
        plan.append(Level(1, one_sample))
    return plan


def texture_pixels(image: np.ndarray, opaque: bool) -> np.ndarray:
    """A level as a float texture wants it: flat float32 RGBA, row 0 at the bottom (GL's,
    where the core's row 0 is the top), finite and below half-float overflow."""
    pixels = np.nan_to_num(image[::-1], nan=0.0, posinf=HALF_MAX, neginf=0.0)
    pixels = np.clip(pixels, 0.0, HALF_MAX).astype(np.float32)
    if opaque:
        pixels[..., 3] = 1.0
    return np.ascontiguousarray(pixels).reshape(-1)


def level_camera(camera: Camera, divider: int) -> Camera:
    return camera.with_resolution(max(1, camera.width // divider),
                                  max(1, camera.height // divider))


@dataclass
class Frame:
    """One finished level, as the thread published it."""
    image: np.ndarray            # (h, w, 4) float32, row 0 at the top
    level: int                   # index into the plan
    label: str
    final: bool                  # the last level of the plan: nothing more will come
    generation: int
    seconds: float               # since the change that started this generation
    # texture_pixels(image) when the job asked for it, made on the render thread so that
    # the drawing thread only uploads
    display: np.ndarray | None = None


class FrameBuffer:
    """The newest finished level, guarded by a lock; `version` grows with every publish."""

    def __init__(self):
        self._lock = threading.Lock()
        self._frame: Frame | None = None
        self.version = 0
        self.error: str | None = None

    def publish(self, frame: Frame) -> None:
        with self._lock:
            self._frame = frame
            self.version += 1

    def fail(self, message: str) -> None:
        with self._lock:
            self.error = message
            self.version += 1

    def latest(self) -> tuple[Frame | None, int]:
        with self._lock:
            return self._frame, self.version


@dataclass
class _Job:
    scene: Scene
    camera: Camera
    plan: list
    generation: int
    submitted: float
    opaque: bool | None = None       # not None: make Frame.display, alpha 1 if True


class ProgressiveRenderer:
    """A background thread that renders the newest submitted job level by level."""

    def __init__(self, notify: Callable[[], None] = lambda: None, render_fn=render,
                 prepare: Callable[[], object] | None = None):
        """`prepare()`, if given, runs first on the thread: loading every kernel there
        (render.prepare_backend(complete=True)) keeps loads out of the levels."""
        self.notify = notify
        self.render_fn = render_fn
        self._prepare = prepare
        self.buffer = FrameBuffer()
        self.levels_done: list[tuple[int, int]] = []    # (generation, level), for tests
        self._cond = threading.Condition()
        self._job: _Job | None = None
        self._generation = 0
        self._closing = False
        self._thread = threading.Thread(target=self._run, name="whitted-viewport",
                                        daemon=True)
        self._thread.start()

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    @property
    def generation(self) -> int:
        return self._generation

    def submit(self, scene: Scene, camera: Camera, plan: list[Level],
               opaque: bool | None = None) -> int:
        """Render `scene` through `camera` with `plan`; whatever was in flight stops.
        With `opaque` given, each frame also carries its texture_pixels (Frame.display)."""
        if not isinstance(scene, Scene) or not isinstance(camera, Camera):
            raise SceneError("viewport: submit takes a core.Scene and a core.Camera")
        with self._cond:
            self._generation += 1
            self.buffer.error = None            # a new scene may render where the old failed
            self._job = _Job(scene, camera, list(plan), self._generation, time.perf_counter(),
                             opaque)
            self._cond.notify()
            return self._generation

    def close(self, timeout: float = 5.0) -> None:
        with self._cond:
            self._closing = True
            self._generation += 1
            self._cond.notify()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def _stale(self, generation: int) -> bool:
        return self._closing or self._generation != generation

    def _next_job(self) -> _Job | None:
        with self._cond:
            while not self._closing and self._job is None:
                self._cond.wait()
            job, self._job = self._job, None
            return None if self._closing else job

    def _run(self) -> None:
        if self._prepare is not None:
            try:
                self._prepare()
            except Exception:            # the first level's render meets it and reports it
                traceback.print_exc()
        while True:
            job = self._next_job()
            if job is None:
                return
            try:
                self._refine(job)
            except Exception as err:          # shown in the viewport's status, not lost
                traceback.print_exc()
                self.buffer.fail(f"{type(err).__name__}: {err}")
                self.notify()

    def _refine(self, job: _Job) -> None:
        cancel = lambda: self._stale(job.generation)      # noqa: E731 - read per chunk
        geometry = None          # one BVH for all levels: only the camera differs
        for index, level in enumerate(job.plan):
            if cancel():
                return
            scene = copy.copy(job.scene)        # shallow: only the camera differs per level
            scene.camera = level_camera(job.camera, level.divider)
            passes = {"passes": QUICK_PASSES} if level.quick else {}
            result = self.render_fn(scene, level.settings, cancel=cancel, geometry=geometry,
                                    keep_geometry=True, **passes)
            geometry = result.geometry
            if result.stats["cancelled"] or cancel():
                return
            display = None if job.opaque is None else texture_pixels(result.image, job.opaque)
            self.buffer.publish(Frame(result.image, index, level.label,
                                      index == len(job.plan) - 1, job.generation,
                                      time.perf_counter() - job.submitted, display))
            self.levels_done.append((job.generation, index))
            self.notify()
