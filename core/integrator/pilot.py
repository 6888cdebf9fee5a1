"""The pilot of a render: a few bands of the frame, traced with the render's knobs.

The bands (a few whole rows each) are evenly spaced from top to bottom, each of the
frame's full width, so that sky, glass, mirrors and lit floor are all met in their share,
and traced at the frame's own resolution, so that a pixel costs and spreads what it will
in the render. Bands of at least BAND_RAYS camera samples, not single rows or small
squares: a band is a batch of the kind a render traces, so the kernels' per-call cost
weighs on each ray about as it will then (8x8 squares of 4 samples made a ray look twice
as dear, single rows of 960 pixels 1.3-1.5x). What is left of that cost, a batch's fixed
Python, is priced by the render's batch count: timed apart (batch_overhead) where it could
move the render's time or a ray's price by a few per cent (batches_matter), else taken as
typical. The middle band, traced first and untimed, builds the whole scene's BVH, which
the others reuse. One thread traces them; then a compiled loop on one thread and on the
render's threads measures what the cores give now (core/integrator/cores.py). (Tracing
the bands on the render's threads at once was tried instead: their small batches fight
over the GIL more than a render's do, and the time came out 1.04-1.5x over on 10 of 11
scenes and sizes, against 0.62-1.24x this way, in one run.)
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..scene.scene import Scene
from ..settings import RenderSettings
from ..wavefront.adaptive import refinement_stages
from ..wavefront.rays import RAY_KINDS
from . import allocator, collection
from .calibration import traced_seconds
from .cores import compute_speedup
from .prices import load_calibration
from .render import render
from .time_limit import check_time

PILOT_CAMERA_RAYS = 49152     # about this many camera samples in all rows together
BAND_RAYS = 4096              # camera samples of a band at least: a batch of a render's kind
MIN_BANDS, MAX_BANDS = 4, 64
MAX_PILOT_SECONDS = 5.0       # by the time limit's upper estimate of the pilot's rays
OUTLIER = 3.0                 # a row this much dearer per priced ray than the median's
TINY_CHUNK = 32               # camera rays per chunk when the batches' own cost is timed
OVERHEAD_ROWS = 2             # bands traced again to time the batches and the threads
OVERHEAD_SHARE = 16           # of each, the middle sixteenth
# A batch's own cost where a short time budget leaves no time to measure it: the bundled
# scenes measured 45-100 us (0 priced every batch's Python as rays, too dear).
TYPICAL_BATCH_SECONDS = 70e-6
# How far a scene's batch cost strays from the typical one (50-150 us measured): where
# that much per batch would move neither the render's time nor the price of a ray in the
# pilot's rows by BATCH_SHARE, the typical figure is taken and the batches are not timed
# (timing them cost the glass stack's pilot 0.49 s at 960x540).
BATCH_SECONDS_SPREAD = 100e-6
BATCH_SHARE = 0.03


@dataclass
class Pilot:
    pixels: int                 # pixels traced
    samples: int                # camera samples per pixel asked for
    rays: dict                  # rays of each kind traced
    trace_seconds: float        # single-thread time spent tracing them
    row_times: list             # (seconds, rays by kind, batches) of each row
    build_seconds: float        # the scene's BVH and stages, built once
    fixed_seconds: float        # what any render costs besides that and its rays
    squared_error: float | None  # mean squared standard error per pixel, display units
    speedup: float | None = None  # of the cores for the render's threads, now (None: one)
    batch_seconds: float = 0.0  # Python's own cost of a batch of kernel calls, this scene
    batches_per_chunk: float = 0.0
    refined_share: float = 0.0  # of the pixels, refined by adaptive anti-aliasing
    max_samples: int = 0        # the pilot's own ceiling for a refined pixel
    geometry: object = field(default=None, repr=False, compare=False)  # its BVH, reusable

    def ray_seconds(self, seconds: float, batches: int) -> float:
        """Of `seconds` traced in `batches`, what the rays took: a row is a batch a few
        hundred rays long where a render's are tens of thousands, so its batches' fixed
        cost would otherwise be priced as rays (1.4x too dear on the three spheres)."""
        return max(seconds - self.batch_seconds * batches, 0.1 * seconds)

    def ray_scale(self, settings: RenderSettings, pixels: int) -> float:
        """A render's rays over the pilot's, for `pixels` pixels at `settings`: the camera
        samples it takes over the pilot's, every kind of ray following them. Its refined
        pixels are the pilot's share, each given the same part of its possible extra
        samples as the pilot's were. (Scaling all the pilot's rays by samples over the
        pilot's samples also scaled the refinement: a 1-sample adaptive render, piloted at
        2, was priced at 0.6-0.8 of its rays.)"""
        if settings.adaptive_threshold > 0 and (settings.samples, settings.max_samples) == (
                self.samples, self.max_samples):
            return pixels / self.pixels     # the pilot's own refinement and error probes
        camera = pixels * settings.samples
        refined = self.refined_share * self.pixels
        possible = self.max_samples - self.samples
        if settings.adaptive_threshold > 0 and refined > 0 and possible > 0:
            extra = (self.rays["camera"] - self.pixels * self.samples) / refined
            part = min(max(extra / possible, 0.0), 1.0)
            camera += (self.refined_share * pixels * part
                       * max(settings.max_samples - settings.samples, 0))
        return camera / max(self.rays["camera"], 1)

    def render_batches(self, settings: RenderSettings, pixels: int) -> float:
        """Batches a render of `pixels` pixels at `settings` runs: its chunks, first pass
        and adaptive stages (chunk_size camera rays each), times the pilot's batches per
        chunk."""
        chunks = math.ceil(pixels * settings.samples / settings.chunk_size)
        if settings.adaptive_threshold > 0:
            refined = self.refined_share * pixels
            chunks += sum(math.ceil(refined * extra / settings.chunk_size)
                          for extra in refinement_stages(settings.samples,
                                                         settings.max_samples))
        return chunks * self.batches_per_chunk

    def scene_factor(self, calibration) -> float:
        """This scene's tracing time against what calibrated ray costs give for its rays:
        dearer shaders or a deeper BVH than the calibration scenes'. A ratio of sums over
        the rows, leaving out any row over OUTLIER times the median row's ratio (one the
        OS preempted: these cores are shared; rows differ too much, sky against glass,
        for the median alone to be the answer); clamped, so that a pilot too short to
        time cannot throw the prediction far."""
        price = lambda rays: sum(rays.get(k, 0) * calibration.ray_seconds[k]
                                 for k in RAY_KINDS)
        rows = [(self.ray_seconds(seconds, batches), price(rays))
                for seconds, rays, batches in self.row_times if price(rays) > 0]
        if not rows:
            return 1.0
        median = float(np.median([seconds / cost for seconds, cost in rows]))
        kept = [(seconds, cost) for seconds, cost in rows if seconds <= OUTLIER * median * cost]
        factor = sum(seconds for seconds, _ in kept) / sum(cost for _, cost in kept)
        return float(np.clip(factor, 0.2, 5.0))


def pilot_settings(settings: RenderSettings) -> RenderSettings:
    """One thread; at least two samples, so that their spread can be measured, except
    where adaptive anti-aliasing starts from one: which pixels it refines depends on the
    first pass's samples (piloted at 2, a 1-sample first pass's rays came out 1.3x on the
    glass stack and 0.86x on the three spheres at 960x540), and a one-sample band's error
    comes from its error probes (core/integrator/error_probes.py), as the render's does."""
    first = 1 if settings.adaptive_threshold > 0 and settings.samples == 1 else 2
    return replace(settings, threads=1, samples=max(settings.samples, first),
                   max_samples=max(settings.max_samples, settings.samples * 4, 2))


def pilot_windows(width: int, height: int, samples: int,
                  camera_rays: int = PILOT_CAMERA_RAYS) -> list[tuple[int, int, int, int]]:
    """Bands of BAND_RAYS camera samples or more, of whole rows, evenly spaced from top to
    bottom (MIN_BANDS at least), about `camera_rays` in all; the whole frame if it is
    small. Where `camera_rays` is less than MIN_BANDS rows, MIN_BANDS pieces of rows from
    the middle of the frame's width, as long as it allows (a pixel at least)."""
    per_row = width * samples
    if camera_rays < MIN_BANDS * per_row:
        length = min(width, max(1, camera_rays // (MIN_BANDS * samples)))
        x0 = (width - length) // 2
        rows = sorted({min(int((r + 0.5) * height / MIN_BANDS), height - 1)
                       for r in range(MIN_BANDS)})
        return [(x0, y, x0 + length, y + 1) for y in rows]
    band = max(1, math.ceil(BAND_RAYS / per_row))
    wanted = min(MAX_BANDS, max(MIN_BANDS, camera_rays // (per_row * band)))
    if wanted * band >= height:
        return [(0, 0, width, height)]
    tops = sorted({min(int((r + 0.5) * height / wanted + 0.5 - band / 2), height - band)
                   for r in range(wanted)})
    return [(0, max(y, 0), width, max(y, 0) + band) for y in tops]


@collection.paused_for_start_up()      # it loads the kernels where it comes first
def run_pilot(scene: Scene, settings: RenderSettings, cancel=None,
              time_limit: float | None = None) -> Pilot:
    """The pilot (module docstring); with `time_limit`, rows stop once it has spent that long
    (a time budget must not go on the pilot), after two at least. Its renders keep their
    freed memory for each other, as a render's chunks do (allocator.held)."""
    with allocator.held():
        return _run_pilot(scene, settings, cancel, time_limit)


def _run_pilot(scene: Scene, settings: RenderSettings, cancel,
               time_limit: float | None) -> Pilot:
    cam = scene.camera
    # Before the pilot, whose rows trace as the frame does: a frame over the time limit
    # is refused here, not priced by a pilot as long as itself.
    estimate = check_time(scene, settings, cam.width * cam.height)
    knobs = pilot_settings(settings)
    # No pilot longer than MAX_PILOT_SECONDS by the (upper) estimate: a frame of a
    # thousand area lights of 4,096 samples at 32x24 is smaller than a pilot, which
    # would then have traced all of it (16 minutes), and then the render again.
    per_sample = estimate.seconds(load_calibration()) / max(estimate.camera_rays, 1)
    budget = int(min(PILOT_CAMERA_RAYS, MAX_PILOT_SECONDS / max(per_sample, 1e-12)))
    time_limit = min(time_limit or MAX_PILOT_SECONDS, MAX_PILOT_SECONDS)
    rays = dict.fromkeys(RAY_KINDS, 0)
    pixels, trace = 0, 0.0
    chunks = batches = refined = 0
    fixed, errors, row_times = [], [], []
    windows = pilot_windows(cam.width, cam.height, knobs.samples, budget)
    # The middle band once, untimed, first: it builds the BVH, which every timed band is
    # handed, and loads the kernels the scene needs. A one-off process loads each kernel
    # on its first call, which would otherwise be timed as rays; loading every kernel
    # instead (the warm-up's renders) took 0.85 s, most of a small frame's pilot.
    first = render(scene, knobs, window=windows[len(windows) // 2], passes=("error",),
                   cancel=cancel, keep_geometry=True)
    geometry = first.geometry
    build_seconds = first.stats["seconds"]["build"]
    start = time.perf_counter()
    over = lambda i: (time_limit is not None and i >= 2  # noqa: E731
                      and time.perf_counter() - start > time_limit)
    traced_bands = trace_bands(scene, knobs, windows, geometry, over, cancel)
    windows = windows[:len(traced_bands)]
    for window, result in zip(windows, traced_bands):
        seconds = result.stats["seconds"]
        traced = traced_seconds(result.stats)
        trace += traced
        row_times.append((traced, result.stats["rays"], result.stats["batches"]))
        chunks += result.stats["traced_chunks"]
        batches += result.stats["batches"]
        refined += result.stats["refined_pixels"]
        fixed.append(seconds["total"] - traced)
        rays = {k: rays[k] + result.stats["rays"][k] for k in RAY_KINDS}
        band_pixels = (window[2] - window[0]) * (window[3] - window[1])
        band_error = result.stats["estimated_rmse"]
        if band_error is not None:
            errors.append((band_error ** 2, band_pixels))
        pixels += band_pixels
    # What a render costs besides its BVH and its rays: the rows' median, whose "build"
    # is only the plan and the stages, their BVH being handed over.
    per_render = float(np.median(fixed))
    # Timing the batches costs more traces: only where they fit in the pilot's time.
    fits = lambda seconds: (time_limit is None  # noqa: E731
                            or time.perf_counter() - start + seconds <= time_limit)
    typical_row = float(np.median([t for t, _, _ in row_times]))
    # Always, even past a time budget's share: 40-50 ms, where the calibrated figure
    # priced the glass stack's samples 1.8x too dear for a 2-second budget at 240x135.
    speedup = compute_speedup(settings.thread_count)
    pilot = Pilot(pixels=pixels, samples=knobs.samples, rays=rays, trace_seconds=trace,
                  batches_per_chunk=batches / max(chunks, 1),
                  refined_share=refined / max(pixels, 1), max_samples=knobs.max_samples,
                  row_times=row_times, build_seconds=build_seconds, fixed_seconds=per_render,
                  squared_error=(sum(e * n for e, n in errors) / sum(n for _, n in errors)
                                 if errors else None), speedup=speedup, geometry=geometry)
    if len(windows) < 2:        # the whole frame: the render runs the pilot's batches again
        return pilot
    timed = (batches_matter(pilot, settings, cam.width * cam.height)
             and fits(4 * OVERHEAD_ROWS * typical_row / OVERHEAD_SHARE))
    return replace(pilot, batch_seconds=batch_overhead(scene, knobs, windows, row_times,
                                                       geometry)
                   if timed else TYPICAL_BATCH_SECONDS)


def batches_matter(pilot: Pilot, settings: RenderSettings, frame_pixels: int) -> bool:
    """Whether a scene's own batch cost, off the typical one by BATCH_SECONDS_SPREAD, would
    move by BATCH_SHARE or more either the render's time or the price of a ray, which the
    pilot's short rows give once their batches are taken out (Pilot.ray_seconds): only
    then is it worth timing. (Left to the render's batches alone, the typical cost priced
    the 2 s budgets at 240x135, which then planned a third to a half of the samples.)"""
    render_rays = pilot.trace_seconds * frame_pixels / max(pilot.pixels, 1)
    in_rows = sum(batches for _, _, batches in pilot.row_times)
    return (BATCH_SECONDS_SPREAD * pilot.render_batches(settings, frame_pixels)
            >= BATCH_SHARE * render_rays
            or BATCH_SECONDS_SPREAD * in_rows >= BATCH_SHARE * pilot.trace_seconds)


def trace_bands(scene, knobs, windows, geometry, over, cancel) -> list:
    """The bands' renders, in order, one after another; none is started once over(its
    index) says the pilot's time is up."""
    results = []
    for i, window in enumerate(windows):
        if over(i):
            break
        results.append(render(scene, knobs, window=window, passes=("error",), cancel=cancel,
                              geometry=geometry))
    return results


def batch_overhead(scene, knobs, windows, row_times, geometry) -> float:
    """Seconds a batch of kernel calls costs besides its rays, in this scene: the middle
    1/OVERHEAD_SHARE of OVERHEAD_ROWS rows of median cost, traced in one chunk and again in
    chunks of TINY_CHUNK camera rays (the same rays in many more batches); the mean of the
    extra time per extra batch. It was 50-150 us a batch here, by scene, so it is measured,
    not calibrated. (Whole rows cost the glass stack 2.4-3.0 s this way at 960x540, nearly
    half its pilot, and their middle quarters 1.6-2.3 s, adaptive 1 -> 16; a sixteenth
    takes 0.5 s and gives the same 45-75 us a batch.) 0 where the pilot is the
    whole frame: the render then runs the pilot's batches again."""
    if len(windows) < 2:
        return 0.0
    tiny = replace(knobs, chunk_size=max(TINY_CHUNK, knobs.samples))
    per_batch = []
    for i in typical_bands(row_times):
        part = middle_part(windows[i])
        one = render(scene, knobs, window=part, passes=("error",), geometry=geometry).stats
        many = render(scene, tiny, window=part, passes=("error",), geometry=geometry).stats
        extra = many["batches"] - one["batches"]
        if extra > 0:
            per_batch.append((traced_seconds(many) - traced_seconds(one)) / extra)
    return max(float(np.mean(per_batch)), 0.0) if per_batch else 0.0


def middle_part(window: tuple) -> tuple:
    """The middle 1/OVERHEAD_SHARE of a band's width (at least one pixel), where the
    frame's subject usually is."""
    x0, y0, x1, y1 = window
    width = max((x1 - x0) // OVERHEAD_SHARE, 1)
    left = x0 + (x1 - x0 - width) // 2
    return left, y0, left + width, y1


def typical_bands(row_times) -> list[int]:
    """OVERHEAD_ROWS bands of median cost (their indices): neither sky nor the dearest glass."""
    by_cost = sorted(range(len(row_times)), key=lambda i: row_times[i][0])
    middle = len(by_cost) // 2
    return by_cost[max(middle - OVERHEAD_ROWS // 2, 0):][:OVERHEAD_ROWS]
