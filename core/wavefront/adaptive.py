"""Adaptive anti-aliasing in the spirit of Whitted (1980): after a first pass, pixels whose
samples disagree, or that an object smaller than a pixel or two may cover, get more, in
stages of four times as many samples; a pixel goes on to the next stage only while its
samples still disagree, so a pixel beside an edge that its samples show does not cross it
stops early.

Disagreement is judged per chunk as it is traced (core/wavefront/samples.py). Small objects are
found up front: each sphere, and each mesh by its bounding sphere, is projected into the
image, and if it spans less than SMALL_PIXELS the pixels its disk touches are refined.
So a thin sphere that every first-pass sample happened to miss is still found.
"""
from __future__ import annotations

from functools import partial

import numpy as np

from ..arrays import channel_max
from ..scene.instances import prototypes, world_bounds

SMALL_PIXELS = 2.0
# How far, in pixels, a pixel's refinement depends on others (neighbour_contrast compares
# 4-neighbours): a tile rendered with this much halo refines exactly as the whole frame.
NEIGHBOUR_REACH = 1


def bounding_spheres(scene) -> list[tuple[np.ndarray, float]]:
    spheres = [(s.center, s.radius) for s in scene.spheres]
    hidden = prototypes(scene)
    for i, mesh in enumerate(scene.meshes):
        if i not in hidden:
            lo, hi = mesh.bounds()
            spheres.append(((lo + hi) / 2, float(np.linalg.norm(hi - lo) / 2)))
    if scene.instances:     # an instance's box (core/scene/instances.py)
        lo, hi = world_bounds(scene)
        spheres += zip((lo + hi) / 2, (np.linalg.norm(hi - lo, axis=1) / 2).tolist())
    return spheres


def small_object_pixels(scene, window) -> np.ndarray:
    """Window pixels (row-major) that a sub-pixel object's projected disk touches."""
    cam = scene.camera
    x0, y0, x1, y1 = window
    mask = np.zeros((y1 - y0, x1 - x0), dtype=bool)
    for center, radius in bounding_spheres(scene):
        if cam.projection == "perspective":
            if float((np.asarray(center) - cam.position) @ cam.forward) <= radius:
                continue        # behind the camera, or around it: not small
        px, py, pixels_per_unit = cam.project(center)
        r_px = radius * pixels_per_unit
        if r_px >= SMALL_PIXELS:
            continue
        reach = r_px + 1.0
        xs = slice(max(int(np.floor(px - reach)) - x0, 0), max(int(np.ceil(px + reach)) - x0, 0))
        ys = slice(max(int(np.floor(py - reach)) - y0, 0), max(int(np.ceil(py + reach)) - y0, 0))
        mask[ys, xs] = True
    return mask.reshape(-1)


def neighbour_contrast(rgba: np.ndarray, width: int, height: int,
                       threshold: float) -> np.ndarray:
    """Pixels that differ from a 4-neighbour by more than `threshold` (clipped to [0, 1]).

    Whitted compared the corners a pixel shares with its neighbours; this is the same test
    on pixel means. It catches an edge that all of one pixel's first samples missed but
    the next pixel's saw."""
    rgb = np.clip(rgba[:, :3], 0.0, 1.0).reshape(height, width, 3)
    # Channel by channel: max(axis=2) over this strided layout took 40 ms at 1080p.
    jump_x = np.zeros((height, max(width - 1, 0)), dtype=bool)
    jump_y = np.zeros((max(height - 1, 0), width), dtype=bool)
    for c in range(3):
        channel = rgb[:, :, c]
        jump_x |= np.abs(np.diff(channel, axis=1)) > threshold
        jump_y |= np.abs(np.diff(channel, axis=0)) > threshold
    mask = np.zeros((height, width), dtype=bool)
    mask[:, 1:] |= jump_x
    mask[:, :-1] |= jump_x
    mask[1:, :] |= jump_y
    mask[:-1, :] |= jump_y
    return mask.reshape(-1)


def refinement_stages(samples: int, max_samples: int) -> list[int]:
    """Extra samples per refined pixel at each stage: totals grow fourfold (Whitted's
    subdivision of a pixel into four) up to max_samples, e.g. 1 -> 4 -> 16 gives [3, 12]."""
    totals = [samples]
    while totals[-1] < max_samples:
        totals.append(min(totals[-1] * 4, max_samples))
    return [b - a for a, b in zip(totals, totals[1:])]


def mean_shift(before: np.ndarray, added: np.ndarray, threshold: float) -> np.ndarray:
    """Pixels whose new samples' mean moved more than `threshold` from the old mean (both
    clipped to [0, 1]): the old and new samples disagree even if each set agrees."""
    jump = np.abs(np.clip(before, 0.0, 1.0) - np.clip(added, 0.0, 1.0))
    return channel_max(jump) > threshold


def adaptive_jobs(tracer, pixels: np.ndarray, extra: int, stage: int, chunk_size: int) -> list:
    """One refinement stage: `extra` samples for each pixel, in chunks of about
    chunk_size camera rays."""
    per_chunk = max(1, chunk_size // extra)
    return [partial(tracer.trace_pixels, pixels[i:i + per_chunk], extra, stage)
            for i in range(0, len(pixels), per_chunk)]


class AdaptiveSampler:
    """Which pixels get more samples, stage after stage, for one render's film."""

    def __init__(self, scene, settings, window, pixel_count: int):
        self.scene, self.settings, self.window = scene, settings, window
        self.threshold = settings.adaptive_threshold
        # for the next stage; a byte a pixel, so only when refinement is on
        self.refine = np.zeros(pixel_count if self.on else 0, dtype=bool)
        self.refined = self.refine                         # ever refined

    @property
    def on(self) -> bool:
        return self.threshold > 0

    def stages(self, tracer, film):
        """The jobs of each refinement stage in turn, chosen after the stage before it
        has been stored (the caller stores each stage's parts through `update`)."""
        # Samples that all missed a sub-pixel object cannot tell it is there: its pixels
        # go through every stage.
        small = small_object_pixels(self.scene, self.window)
        self.refine |= small | tracer.stages.neighbour_contrast(film.rgba, film.width,
                                                                film.height, self.threshold)
        self.refined = self.refine.copy()
        s = self.settings
        for stage, extra in enumerate(refinement_stages(s.samples, s.max_samples), start=1):
            pixels = np.flatnonzero(self.refine | small)
            if not len(pixels):
                return
            yield adaptive_jobs(tracer, pixels, extra, stage, s.chunk_size)

    def update(self, part, film, first: bool) -> None:
        """Note which of a traced part's pixels still disagree, before it is stored."""
        if part.refine is None:
            return
        px = part.pixels.pixels
        self.refine[px] = part.refine
        if not first:
            self.refine[px] |= mean_shift(film.rgba[px, :3], part.pixels.rgb, self.threshold)

    @property
    def refined_pixels(self) -> int:
        return int(self.refined.sum()) if self.on else 0
