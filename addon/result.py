"""Core pixels (row 0 at the top) → Blender's render result (row 0 at the bottom).

The core delivers runs of finished pixels in image order; as soon as whole rows are
done they are written as one tile, so the image fills in top-down while it renders and
no pixel is copied twice.
"""
from __future__ import annotations

import numpy as np

from ..core.film import MISS_DEPTH
from ..core.rays import Branch


class RowWriter:
    def __init__(self, engine, window: tuple[int, int, int, int], layer_name: str = "",
                 opaque: bool = True):
        self.engine = engine
        x0, y0, x1, y1 = window
        self.width = x1 - x0
        self.height = y1 - y0
        self.layer_name = layer_name
        self.opaque = opaque      # no transparent film: alpha is 1 everywhere, as in Cycles
        self.rows_written = 0
        self._pending = np.zeros((self.width * self.height, 4), dtype=np.float32)
        self._pixels_done = 0

    def add(self, first_pixel: int, rgba: np.ndarray) -> None:
        end = first_pixel + len(rgba)
        self._pending[first_pixel:end] = rgba
        if self.opaque:
            self._pending[first_pixel:end, 3] = 1.0
        self._pixels_done = max(self._pixels_done, end)
        rows_done = self._pixels_done // self.width
        if rows_done > self.rows_written:
            self._write_rows(self.rows_written, rows_done)
            self.rows_written = rows_done

    def _write_rows(self, first_row: int, last_row: int, passes: dict | None = None) -> None:
        """Rows first_row..last_row of the window (top-down) as one bottom-up tile."""
        count = last_row - first_row
        # Result coordinates start at the border's lower-left corner and run up.
        bottom = self.height - last_row
        result = self.engine.begin_result(0, bottom, self.width, count, layer=self.layer_name)
        layer = result.layers[0]
        rows = slice(first_row * self.width, last_row * self.width)
        tile = self._pending[rows].reshape(count, self.width, 4)[::-1]
        fill_rect(layer.passes["Combined"].rect, np.ascontiguousarray(tile).reshape(-1, 4))
        for name, image in (passes or {}).items():
            target = layer.passes.find_by_name(name, "")
            if target is not None:      # the view layer asked for this pass
                self._write_pass(target, _bottom_up(image[first_row:last_row]))
        self.engine.end_result(result)

    @staticmethod
    def _write_pass(target, rows: np.ndarray) -> None:
        fill_rect(target.rect, rows.reshape(-1, target.channels))

    def finish(self, image: np.ndarray, passes: dict) -> None:
        """Write the whole window once more: the final image (adaptive anti-aliasing may
        have refined pixels since they were first shown) and the passes."""
        self._pending[:] = image.reshape(-1, 4)
        if self.opaque:
            self._pending[:, 3] = 1.0
        self._write_rows(0, self.height, blender_passes(passes))


def fill_rect(rect, pixels: np.ndarray) -> None:
    """foreach_set on a pass rect: Blender 4 wants the flat floats, Blender 3 one row per
    pixel. Feature-detected, not version-checked."""
    try:
        rect.foreach_set(pixels.ravel())
    except TypeError:
        rect.foreach_set(pixels)


def _bottom_up(image: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(image[::-1], dtype=np.float32)


# Whitted's own passes (core name → Blender pass name, channels, chan_id, type).
EFFECT_PASSES = {**{b.label: (f"Whitted {b.label.title()}", 3, "RGB", "COLOR") for b in Branch},
                 "rays": ("Whitted Rays", 1, "X", "VALUE")}


def blender_passes(passes: dict) -> dict:
    """Core pass arrays under the names Blender gives the same passes."""
    depth = passes["depth"]
    named = {"Depth": np.where(depth >= MISS_DEPTH, MISS_DEPTH, depth),
             "Normal": passes["normal"]}
    for key, (name, *_rest) in EFFECT_PASSES.items():
        named[name] = passes[key]
    return named
