"""Tiles of one frame: how to cut it, how to render one tile exactly, how to put them back.

A tile is rendered as core.render's window grown by a halo and then cropped, because
adaptive anti-aliasing decides which pixels to refine by comparing each pixel with its
four neighbours after the first pass (core/wavefront/adaptive.py's neighbour_contrast): a pixel
on a tile's edge must see its neighbour in the next tile. That comparison reaches one pixel;
everything else is per pixel (random numbers are keyed by the pixel's place in the full
image, and small_object_pixels projects objects in full-image coordinates), so with a
halo of HALO pixels the assembled frame equals the single-machine render bit for bit.
"""
from __future__ import annotations

import os
import socket
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import SettingsError
from ..integrator.presets import preset_settings
from ..integrator.shutter import render
from ..wavefront.adaptive import NEIGHBOUR_REACH

HALO = NEIGHBOUR_REACH     # what adaptive anti-aliasing looks across
Window = tuple[int, int, int, int]


@dataclass
class TileResult:
    window: Window                  # the pixels delivered, in full-image coordinates
    image: np.ndarray               # (h, w, 4)
    passes: dict
    stats: dict
    worker: str = ""                # host:pid that rendered it
    seconds: float = 0.0


# -- layouts ---------------------------------------------------------------------------------
def grid_tiles(width: int, height: int, cols: int, rows: int) -> list[Window]:
    """cols × rows tiles of (nearly) equal area, row by row from the top left."""
    _check_grid(width, height, cols, rows)
    xs = _even_cuts(width, cols)
    ys = _even_cuts(height, rows)
    return [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for j in range(rows) for i in range(cols)]


def grid_for_size(width: int, height: int, size: int) -> tuple[int, int]:
    """Columns and rows of tiles at most size × size pixels."""
    if size < 1:
        raise SettingsError(f"tile size must be at least 1 pixel, got {size}")
    return -(-width // size), -(-height // size)


def balanced_tiles(cost: np.ndarray, cols: int, rows: int) -> list[Window]:
    """cols × rows tiles of equal predicted cost: `rows` strips of equal summed cost, each
    cut into `cols` tiles of equal cost. cost is (height, width), e.g. rays per pixel."""
    height, width = cost.shape
    _check_grid(width, height, cols, rows)
    cost = np.asarray(cost, dtype=np.float64) + 1e-9     # no zero-cost stretch is free
    ys = _weighted_cuts(cost.sum(axis=1), rows)
    tiles = []
    for j in range(rows):
        xs = _weighted_cuts(cost[ys[j]:ys[j + 1]].sum(axis=0), cols)
        tiles += [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for i in range(cols)]
    return tiles


def parse_grid(text: str) -> tuple[int, int]:
    """'4x4' → (4, 4): columns × rows."""
    try:
        cols, rows = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise SettingsError(f"tiles must be COLSxROWS such as 4x4, got {text!r}") from None
    if cols < 1 or rows < 1:
        raise SettingsError(f"tiles must be at least 1x1, got {text!r}")
    return cols, rows


def _check_grid(width: int, height: int, cols: int, rows: int) -> None:
    if not (1 <= cols <= width and 1 <= rows <= height):
        raise SettingsError(f"{cols}x{rows} tiles do not fit a {width}x{height} image: each "
                            f"tile needs at least one pixel")


def _even_cuts(length: int, parts: int) -> list[int]:
    return [length * i // parts for i in range(parts + 1)]


def _weighted_cuts(weights: np.ndarray, parts: int) -> list[int]:
    """Cut positions 0 = c0 < c1 < … < c_parts = len(weights) with equal weight between."""
    total = np.cumsum(weights)
    targets = total[-1] * np.arange(1, parts) / parts
    cuts = [0] + list(np.searchsorted(total, targets, side="left") + 1) + [len(weights)]
    for i in range(1, parts):            # every part keeps at least one pixel
        cuts[i] = int(min(max(cuts[i], cuts[i - 1] + 1), len(weights) - (parts - i)))
    return cuts


# -- predicted cost --------------------------------------------------------------------------
def draft_cost(scene, settings, scale: int = 4) -> np.ndarray:
    """Rays per pixel of a Draft-preset render at 1/scale of the resolution, stretched back
    to (height, width): where the frame is expensive (glass, mirrors, many lights)."""
    cam = scene.camera
    small = replace(scene, camera=cam.with_resolution(max(1, cam.width // scale),
                                                      max(1, cam.height // scale)))
    rays = render(small, preset_settings("draft", settings)).passes["rays"]
    ys = np.arange(cam.height) * rays.shape[0] // cam.height
    xs = np.arange(cam.width) * rays.shape[1] // cam.width
    return rays[np.ix_(ys, xs)]


# -- one tile --------------------------------------------------------------------------------
def halo_window(window: Window, halo: int, width: int, height: int) -> Window:
    x0, y0, x1, y1 = window
    return (max(0, x0 - halo), max(0, y0 - halo), min(width, x1 + halo), min(height, y1 + halo))


def render_tile(scene, settings, window: Window, halo: int = HALO) -> TileResult:
    """Render one tile as the full frame would have it: with a halo, then cropped."""
    outer = halo_window(window, halo, scene.camera.width, scene.camera.height)
    result = render(scene, settings, window=outer)
    x0, y0, x1, y1 = window
    inner = (slice(y0 - outer[1], y1 - outer[1]), slice(x0 - outer[0], x1 - outer[0]))
    return TileResult(window=tuple(window), image=result.image[inner].copy(),
                      passes={k: v[inner].copy() for k, v in result.passes.items()},
                      stats=result.stats, worker=f"{socket.gethostname()}:{os.getpid()}",
                      seconds=result.stats["seconds"]["total"])


# -- assembly --------------------------------------------------------------------------------
@dataclass
class Assembly:
    """The full frame's image and passes, filled tile by tile."""
    width: int
    height: int
    image: np.ndarray | None = None
    passes: dict = field(default_factory=dict)
    filled: np.ndarray | None = None

    def add(self, tile: TileResult) -> None:
        if self.image is None:
            self.image = self._canvas(tile.image)
            self.passes = {k: self._canvas(v) for k, v in tile.passes.items()}
            self.filled = np.zeros((self.height, self.width), dtype=bool)
        x0, y0, x1, y1 = tile.window
        self.image[y0:y1, x0:x1] = tile.image
        for name, values in tile.passes.items():
            self.passes[name][y0:y1, x0:x1] = values
        self.filled[y0:y1, x0:x1] = True

    def _canvas(self, like: np.ndarray) -> np.ndarray:
        return np.zeros((self.height, self.width) + like.shape[2:], dtype=like.dtype)

    @property
    def complete(self) -> bool:
        return self.filled is not None and bool(self.filled.all())
