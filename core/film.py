"""The film: the pixel window being rendered and the buffers each traced chunk lands in.

A window is (x0, y0, x1, y1) in pixels of the full camera image, row 0 at the top, x1 and
y1 exclusive; Blender's render border becomes one. Besides the colour, the film keeps two
passes of the first hit per pixel: the depth along the camera's view axis (nearest over
the pixel's samples, MISS_DEPTH where nothing was hit, as Blender writes it) and the
average shading normal in world space.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SettingsError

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
    """What one traced run of window pixels contributes to the film."""
    first_pixel: int
    rgb: np.ndarray      # (n,3) mean radiance
    alpha: np.ndarray    # (n,) share of camera samples that hit a surface
    depth: np.ndarray    # (n,) nearest view-axis depth, MISS_DEPTH on a miss
    normal: np.ndarray   # (n,3) mean shading normal of the hits, 0 on a miss


class Film:
    def __init__(self, window: tuple[int, int, int, int]):
        x0, y0, x1, y1 = window
        self.width, self.height = x1 - x0, y1 - y0
        n = self.width * self.height
        self.rgba = np.zeros((n, 4), dtype=np.float32)
        self.depth = np.full(n, MISS_DEPTH, dtype=np.float32)
        self.normal = np.zeros((n, 3), dtype=np.float32)
        self.nonfinite_pixels = 0

    @property
    def pixel_count(self) -> int:
        return self.width * self.height

    def store(self, part: ChunkPixels) -> slice:
        span = slice(part.first_pixel, part.first_pixel + len(part.alpha))
        self.rgba[span, :3] = part.rgb
        self.rgba[span, 3] = part.alpha
        self.depth[span] = part.depth
        self.normal[span] = part.normal
        self._zero_nonfinite(span)
        return span

    def _zero_nonfinite(self, span: slice) -> None:
        """No NaN or Inf may reach a pixel (none should exist); count any that would have."""
        rgba = self.rgba[span]
        bad = ~np.isfinite(rgba).all(axis=1)
        if bad.any():
            rgba[bad] = 0.0
            self.nonfinite_pixels += int(bad.sum())

    def image(self) -> np.ndarray:
        return self.rgba.reshape(self.height, self.width, 4)

    def passes(self) -> dict:
        return {"depth": self.depth.reshape(self.height, self.width),
                "normal": self.normal.reshape(self.height, self.width, 3)}
