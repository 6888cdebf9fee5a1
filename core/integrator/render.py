"""core.render: build the geometry, plan the effects, trace chunks of pixels on a thread pool."""
from __future__ import annotations

import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Callable

import numpy as np

from ..embree.bvh import BuildCancelled
from ..errors import SceneError, SettingsError
from ..reference import occlusion
from ..reference.hit_data import HitData
from ..scene.scene import Scene
from ..settings import RenderSettings
from ..wavefront.adaptive import AdaptiveSampler
from ..wavefront.data_passes import DATA_PASSES, DataPassSetup
from ..wavefront.error import estimated_rmse
from ..wavefront.film import check_passes, check_window
from ..wavefront.media import warn_if_nested_too_deep
from ..wavefront.plan import make_plan
from ..wavefront.rays import RayKind
from ..wavefront.stats import EFFECTS, Counters
from . import allocator, backend, collection
from .budget import fit as fit_budget
from .error_probes import PROBES, probe_estimates, probe_jobs, probed_pixels
from .time_limit import check_time
from .tracer import Tracer
from .warmup import warm_up


@dataclass
class RenderResult:
    image: np.ndarray   # (H, W, 4) float32, linear, scene-referred, row 0 at the top
    stats: dict
    # "depth" (H, W), "normal" (H, W, 3), "direct" / "reflection" / "refraction" (H, W, 3)
    # summing to the image, "rays" and "samples" (H, W) per pixel; only those asked for
    # (render's passes=), "samples" always
    passes: dict = field(default_factory=dict)
    # With render(keep_geometry=True): the BVH and shape arrays this render traced (None if
    # cancelled while building), for the next render of the same shapes (geometry=).
    # Otherwise None, so that the BVH's memory is freed before the caller writes back.
    geometry: object = None

# on_chunk(first_pixel, rgba, rays): a run of finished window pixels, row-major, as (n, 4)
# float32, and the rays traced so far per kind
ChunkCallback = Callable[[int, np.ndarray, dict], None]


def pixel_ranges(pixel_count: int, samples: int, chunk_size: int) -> list[tuple[int, int]]:
    """Split the image into runs of whole pixels holding about chunk_size camera rays each."""
    per_chunk = max(1, chunk_size // samples)
    return [(s, min(s + per_chunk, pixel_count)) for s in range(0, pixel_count, per_chunk)]


# A process's first render loads its kernels: no cyclic collection meanwhile.
@collection.paused_for_start_up()
def render(scene: Scene, settings: RenderSettings | None = None, *,
           progress: Callable[[int, int], None] | None = None,
           cancel: Callable[[], bool] | None = None,
           on_chunk: ChunkCallback | None = None,
           window: tuple[int, int, int, int] | None = None,
           notify: Callable[[str], None] | None = None,
           passes=None, geometry=None, keep_geometry: bool = False,
           sample_block: tuple[int, int] | None = None) -> RenderResult:
    """Render `scene`, or only the pixel `window` (x0, y0, x1, y1) of it, row 0 at the top.

    progress(done_pixels, total_pixels) and on_chunk are called after each chunk, on the
    calling thread; when cancel() returns True the remaining chunks are skipped (left
    black) and stats["cancelled"] says so. The image is the window's size. notify(text)
    hears of slow one-off work before it starts (compiling the kernels after an install).
    cancel is polled between the meshes' BVH builds too. passes names the optional passes
    to keep (core.wavefront.film.OPTIONAL_PASSES; None keeps all of those) and those kept
    only when named (NAMED_PASSES: Cycles' light passes, position, and the data passes
    mist, index, uv, ao of core/wavefront/data_passes.py): each costs film memory.
    geometry is an earlier RenderResult.geometry of a scene with the same meshes, spheres,
    planes and materials (only the camera and the settings may differ), used instead of
    building the BVH again: the viewport's levels share one (keep_geometry=True returns
    it in the result; such a result cannot be pickled). One built by another back end or
    for another offset_epsilon is not used. sample_block (first, total) makes this
    render's samples samples first … first + samples − 1 of `total` per pixel,
    stratified over all of them (a shutter's time slice, core/integrator/shutter.py).
    """
    start = time.perf_counter()
    settings = settings or RenderSettings()
    settings.validate()
    if settings.target_error or settings.time_budget:
        raise SettingsError("render: target_error and time_budget are core.render's "
                            "(core/integrator/target.py), not one pass's")
    if not isinstance(scene, Scene):
        raise SceneError(f"render: expected a core.Scene, got {type(scene).__name__}")
    scene.validate()
    if geometry is None:          # a handed-over BVH: the same shapes, already checked
        warn_if_nested_too_deep(scene)
    window = check_window(window, scene.camera.width, scene.camera.height)
    check_sample_block(sample_block, settings.samples)
    kept = check_passes(passes)
    # Before any work: the estimated time and peak memory must fit (a smaller chunk for
    # memory, or an error).
    pixels = (window[2] - window[0]) * (window[3] - window[1])
    check_time(scene, settings, pixels)     # the estimated rays: the time limit
    settings = fit_budget(scene, settings, pixels, None if passes is None else kept)
    kernels = prepare_backend(notify)
    allocator.keep_freed_memory()
    job = _RenderJob(scene, settings, window, progress, cancel, on_chunk, kept, geometry,
                     sample_block)
    with ThreadPoolExecutor(max_workers=max(job.threads, 1)) as pool:
        # one thread: no hand-offs
        dispatch = partial(in_flight_map, pool, job) if job.threads > 1 else map
        job.first_pass(dispatch)
        if job.adaptive.on and not job.cancelled:
            job.refine_in_stages(dispatch)
        if not job.cancelled:
            job.probe_one_sample_pixels(dispatch)
    allocator.release()
    job.counters.seconds["total"] = time.perf_counter() - start
    stats = job.stats() | kernels
    return RenderResult(image=job.film.image(), stats=stats, passes=job.film.passes(),
                        geometry=job.geometry if keep_geometry else None)


AFTER_TIMEOUT = 300.0     # seconds prepare_backend waits for another process's compile


def prepare_backend(notify=None, complete: bool = False, after=None) -> dict:
    """Compile (or load from Numba's cache) every kernel before the first render, once per
    process, by a tiny render; benchmarks call it so that no timed render pays for it, and
    interactive sessions with `complete` (core/integrator/backend.py's prepare). `after`:
    an event (threading.Event) to wait for first, set when another process has filled the
    cache (the add-on's background compile); AFTER_TIMEOUT at most (the compile took 52 s
    here), after which this process compiles what it needs itself."""
    if after is not None:
        after.wait(timeout=AFTER_TIMEOUT)
    return backend.prepare(partial(warm_up, render), notify, complete)


def in_flight_map(pool, job, fn, items):
    """pool.map that keeps only two jobs a thread submitted and stops submitting once the
    render is cancelled: pool.map would queue every chunk at once (3,900 at 8000x8000 and
    1 sample), and after Esc each would still go through a worker to be skipped."""
    pending = deque()
    items = iter(items)

    def submit_next() -> None:
        if not job.stopping():
            item = next(items, None)
            if item is not None:
                pending.append(pool.submit(fn, item))

    for _ in range(2 * job.threads):
        submit_next()
    while pending:
        result = pending.popleft().result()
        yield result
        submit_next()


def check_sample_block(block, samples: int) -> None:
    if block is None:
        return
    first, total = block
    if not (isinstance(first, int) and isinstance(total, int) and 0 <= first
            and first + samples <= total):
        raise SettingsError(f"render: sample_block {block!r} must be (first, total) whole "
                            f"numbers with 0 <= first and first + samples ({samples}) <= "
                            f"total")


def reusable(geometry, geometry_class, settings: RenderSettings) -> bool:
    """A handed-over geometry serves only the back end and ray offset it was built for."""
    return (type(geometry) is geometry_class
            and geometry.offset_epsilon == float(settings.offset_epsilon))


class _RenderJob:
    """One render's film, counters and adaptive state, filled pass by pass."""

    def __init__(self, scene, settings, window, progress, cancel, on_chunk, passes,
                 geometry=None, sample_block=None):
        self.scene, self.settings, self.window = scene, settings, window
        self.geometry = geometry
        self.sample_block = sample_block
        self.progress, self.cancel, self.on_chunk = progress, cancel, on_chunk
        self.kept = passes
        self.counters = Counters()
        self.cancelled = False
        stages = backend.stages_class()
        with self.counters.timed("build"):
            self.plan = make_plan(scene, settings)
            self.tracer = self._build(stages)
        self.film = stages.film_class(window, passes)
        self.ranges = pixel_ranges(self.film.pixel_count, settings.samples,
                                   settings.chunk_size)
        self.threads = min(settings.thread_count, len(self.ranges))
        self.done = 0
        self.adaptive = AdaptiveSampler(scene, settings, window, self.film.pixel_count)
        self.probe_samples, self.probe_seconds = 0, 0.0      # core/integrator/error_probes.py

    def _build(self, stages) -> Tracer | None:
        """The geometry (BVH) and the stages; None if cancelled between mesh builds."""
        if not reusable(self.geometry, stages.geometry_class, self.settings):
            try:
                self.geometry = stages.geometry_class(self.scene, self.settings.offset_epsilon,
                                                      cancel=self.cancel)
            except BuildCancelled:
                self.cancelled = True
                return None
        # The UV pass needs texture coordinates even where no material reads them.
        self.geometry.needs_uv = self.geometry.textured or "uv" in self.kept
        staged = stages(self.scene, self.settings, self.geometry, self.plan, self.window)
        staged.sample_block = self.sample_block
        return Tracer(staged, self.settings, self.plan, light_passes="light" in self.kept,
                      position="position" in self.kept, data=self._data_passes())

    def _data_passes(self) -> DataPassSetup | None:
        """What Mist, the indices and UV need, where one is kept (else nothing is built)."""
        if not self.kept & set(DATA_PASSES):
            return None
        unoccluded = partial(occlusion.unoccluded, self.geometry,
                             distance=self.scene.world.ao_distance, seed=self.settings.seed)
        return DataPassSetup.of(self.scene, self.kept, HitData(self.scene, self.geometry),
                                unoccluded)

    def run(self, job):
        if self.cancel is not None and self.cancel():
            return None
        return job()

    def stopping(self) -> bool:
        """Cancelled already, or cancel() says so now (then it is cancelled)."""
        if not self.cancelled and self.cancel is not None and self.cancel():
            self.cancelled = True
        return self.cancelled

    def first_pass(self, dispatch) -> None:
        if self.tracer is None:      # cancelled while building: the film stays black
            return
        jobs = [partial(self.tracer.trace_chunk, a, b) for a, b in self.ranges]
        for part in dispatch(self.run, jobs):
            if self.store(part, first=True):
                self.report(part.pixels.pixels)

    def refine_in_stages(self, dispatch) -> None:
        """Adaptive anti-aliasing: stages of fourfold samples while pixels disagree."""
        for jobs in self.adaptive.stages(self.tracer, self.film):
            if self.cancelled:
                break
            for part in dispatch(self.run, jobs):
                self.store(part, first=False)

    def probe_one_sample_pixels(self, dispatch) -> None:
        """Two more samples on a few one-sample pixels, for the error pass alone
        (core/integrator/error_probes.py); not for a time slice's stratum."""
        film = self.film
        if self.tracer is None or "error" not in self.kept or self.sample_block is not None \
                or self.settings.samples != 1:
            return
        start = time.perf_counter()
        cam = self.scene.camera
        pixels = probed_pixels(self.window, cam.width, cam.height, self.settings.seed)
        pixels = pixels[film.samples[pixels] == 1]
        if not len(pixels):
            return
        parts = list(dispatch(self.run, probe_jobs(self.tracer, pixels,
                                                   self.settings.chunk_size)))
        if any(p is None for p in parts):
            self.cancelled = True
            return
        for part in parts:
            self.counters.merge(part.counters)
        probed, se2 = probe_estimates(film, parts)
        film.probed[probed] = se2
        self.probe_samples = PROBES * len(probed)
        self.probe_seconds = time.perf_counter() - start

    def store(self, part, first: bool) -> bool:
        """Put a traced chunk on the film; False if it was cancelled instead."""
        if part is None:
            self.cancelled = True
            return False
        self.adaptive.update(part, self.film, first)
        self.film.store(part.pixels)
        if not first:      # all the refinement's work is anti-aliasing's cost
            effects = part.counters.effects
            effects["adaptive"] = sum(effects.values())
            for name in EFFECTS[:-1]:
                effects[name] = 0.0
        self.counters.merge(part.counters)
        return True

    def report(self, px: np.ndarray) -> None:
        self.done += len(px)
        if self.on_chunk is not None:
            self.on_chunk(int(px[0]), self.film.rgba[px[0]:px[-1] + 1],
                          dict(self.counters.rays))
        if self.progress is not None:
            self.progress(self.done, self.film.pixel_count)

    def stats(self) -> dict:
        c, film = self.counters, self.film
        return {
            "rays": dict(c.rays),
            "seconds": dict(c.seconds),
            "effect_seconds": dict(c.effects),
            "plan": self.plan.as_dict(),
            # Every camera sample but the error probes' lands on the film: no pass over
            # the frame's counts.
            "samples_per_pixel": (c.rays[RayKind.CAMERA.label] - self.probe_samples)
            / film.pixel_count,
            "refined_pixels": self.adaptive.refined_pixels,
            "pixels": film.pixel_count,
            "threads": self.threads,
            "chunks": len(self.ranges),
            "traced_chunks": c.chunks,      # adaptive stages' chunks too
            "batches": c.batches,
            "cancelled": self.cancelled,
            "nonfinite_pixels": film.nonfinite_pixels,
            "first_nonfinite_pixel": film.first_nonfinite_pixel,
            "window": self.window,
            "estimated_rmse": estimated_rmse(film.moments, film.samples, film.probed),
            "error_probes": {"samples": self.probe_samples, "seconds": self.probe_seconds},
            # A render to a target fills these in (core/integrator/target.py).
            "predicted_seconds": None,
            "predicted_rmse": None,
        }
