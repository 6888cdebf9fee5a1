"""The film: the pixel window being rendered and the buffers each traced chunk lands in.

A window is (x0, y0, x1, y1) in pixels of the full camera image, row 0 at the top, x1 and
y1 exclusive; Blender's render border becomes one. Besides the colour, the film keeps two
passes of the first hit per pixel: the depth along the camera's view axis (nearest over
the pixel's samples, MISS_DEPTH where nothing was hit, as Blender writes it) and the
average shading normal in world space; the image split by effect (core/samples.py); the
rays traced and the samples taken per pixel.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SettingsError
from .rays import Branch

MISS_DEPTH = 1.0e10


def full_window(width: int, height: int) -> tuple[int, int, int, int]:
    return (0, 0, width, height)


def check_window(window, width: int, height: int) -> tuple[int, int, int, int]:
    if window is None:
        return full_window(width, height)
    try:
        x0, y0, x1, y1 = (int(v) for v in window)
    except (TypeError, ValueError):
        raise SettingsError(f"render: window must be (x0, y0, x1, y1) in pixels, "
                            f"got {window!r}") from None
    if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
        raise SettingsError(f"render: window {window!r} must lie inside the {width}x{height} "
                            f"image and hold at least one pixel")
    return (x0, y0, x1, y1)


@dataclass
class ChunkPixels:
    """What one traced set of window pixels contributes to the film."""
    pixels: np.ndarray   # (n,) window pixel indices, row-major
    spp: int             # camera samples each pixel got in this set
    rgb: np.ndarray      # (n,3) mean radiance
    alpha: np.ndarray    # (n,) share of camera samples that hit a surface
    depth: np.ndarray    # (n,) nearest view-axis depth, MISS_DEPTH on a miss
    normal: np.ndarray   # (n,3) mean shading normal of the hits, 0 on a miss
    branches: np.ndarray  # (3,n,3) mean radiance via direct / reflection / refraction
    rays: np.ndarray     # (n,) rays traced for the pixel, of every kind


class Film:
    def __init__(self, window: tuple[int, int, int, int]):
        x0, y0, x1, y1 = window
        self.width, self.height = x1 - x0, y1 - y0
        n = self.width * self.height
        self.rgba = np.zeros((n, 4), dtype=np.float32)
        self.depth = np.full(n, MISS_DEPTH, dtype=np.float32)
        self.normal = np.zeros((n, 3), dtype=np.float32)
        self.branches = np.zeros((3, n, 3), dtype=np.float32)
        self.rays = np.zeros(n, dtype=np.float32)
        self.samples = np.zeros(n, dtype=np.int32)
        self.nonfinite_pixels = 0
        self.first_nonfinite: int | None = None   # window pixel index of the first one

    @property
    def pixel_count(self) -> int:
        return self.width * self.height

    def store(self, part: ChunkPixels) -> None:
        """Add a set of pixels' samples: the first set replaces, later ones are averaged in
        by sample count (adaptive anti-aliasing's extra samples)."""
        px = part.pixels
        before = self.samples[px].astype(np.float64)
        w_old = (before / (before + part.spp))[:, None]
        w_new = 1.0 - w_old
        blend = lambda old, new: old * w_old + new * w_new
        self.rgba[px, :3] = blend(self.rgba[px, :3], part.rgb)
        self.rgba[px, 3] = blend(self.rgba[px, 3:4], part.alpha[:, None])[:, 0]
        self.normal[px] = blend(self.normal[px], part.normal)
        for b in range(3):
            self.branches[b, px] = blend(self.branches[b, px], part.branches[b])
        self.depth[px] = np.minimum(self.depth[px], part.depth)
        self.rays[px] += part.rays
        self.samples[px] += part.spp
        self._zero_nonfinite(px)

    def _zero_nonfinite(self, px: np.ndarray) -> None:
        """No NaN or Inf may reach a pixel (none should exist); count any that would have."""
        bad = px[~np.isfinite(self.rgba[px]).all(axis=1)]
        if len(bad):
            self.rgba[bad] = 0.0
            self.branches[:, bad] = 0.0
            self.count_nonfinite(len(bad), int(bad[0]))

    def count_nonfinite(self, count: int, first: int) -> None:
        self.nonfinite_pixels += count
        if count and self.first_nonfinite is None:
            self.first_nonfinite = first

    @property
    def first_nonfinite_pixel(self) -> tuple[int, int] | None:
        """(x, y) in the window of the first pixel that came out non-finite, if any."""
        if self.first_nonfinite is None:
            return None
        return self.first_nonfinite % self.width, self.first_nonfinite // self.width

    def image(self) -> np.ndarray:
        return self.rgba.reshape(self.height, self.width, 4)

    def passes(self) -> dict:
        h, w = self.height, self.width
        passes = {"depth": self.depth.reshape(h, w), "normal": self.normal.reshape(h, w, 3),
                  "rays": self.rays.reshape(h, w), "samples": self.samples.reshape(h, w)}
        for b in Branch:
            passes[b.label] = self.branches[b].reshape(h, w, 3)
        return passes
