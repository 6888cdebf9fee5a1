"""Core pixels (row 0 at the top) → Blender's render result (row 0 at the bottom).

The core delivers runs of finished pixels in image order; as soon as whole rows are
done they are written as one tile, so the image fills in top-down while it renders. The
writer keeps no copy of the frame: only the part of a row that is not finished yet, and
one tile at a time on its way to Blender, so at 8000x8000 the film is the only
full-frame buffer of ours. The final write-back goes in tiles too, and polls cancel
between them, so Esc returns at once whatever the resolution.
"""
from __future__ import annotations

import numpy as np

from ..core.wavefront.film import MISS_DEPTH
from ..core.wavefront.rays import Branch
from . import data_passes, light_passes

# Pixels per tile of the final write-back: a few milliseconds of foreach_set each.
TILE_PIXELS = 1 << 20


def core_passes(view_layer, effect_passes: bool) -> tuple[str, ...]:
    """The optional core passes (core.wavefront.film.OPTIONAL_PASSES) this view layer shows."""
    wanted = []
    if view_layer.use_pass_z:
        wanted.append("depth")
    if view_layer.use_pass_normal:
        wanted.append("normal")
    if effect_passes:
        wanted += ["effects", "rays", "error"]
    if light_passes.wanted(view_layer):
        wanted.append("light")
    return tuple(wanted)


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
        # Pixels of the row being finished, which later runs will complete (< one row).
        self._carry = np.zeros((0, 4), dtype=np.float32)

    def add(self, first_pixel: int, rgba: np.ndarray) -> None:
        """A run of finished pixels; runs come in image order (a gap, after a cancel,
        drops the unfinished row before it: that part of the image stays black)."""
        if first_pixel != self.rows_written * self.width + len(self._carry):
            self._carry = self._carry[:0]
            self.rows_written = -(-first_pixel // self.width)
            rgba = rgba[self.rows_written * self.width - first_pixel:]
        run = np.concatenate([self._carry, rgba]) if len(self._carry) else rgba
        rows_done = len(run) // self.width
        if rows_done:
            last = self.rows_written + rows_done
            self._write_rows(self.rows_written, last, run[:rows_done * self.width])
            self.rows_written = last
        self._carry = np.array(run[rows_done * self.width:], dtype=np.float32)

    def _write_rows(self, first_row: int, last_row: int, rgba: np.ndarray,
                    passes: dict | None = None) -> None:
        """Rows first_row..last_row of the window (top-down) as one bottom-up tile."""
        count = last_row - first_row
        # Result coordinates start at the border's lower-left corner and run up.
        bottom = self.height - last_row
        result = self.engine.begin_result(0, bottom, self.width, count, layer=self.layer_name)
        layer = result.layers[0]
        tile = np.array(rgba.reshape(count, self.width, 4)[::-1], dtype=np.float32)
        if self.opaque:
            tile[..., 3] = 1.0
        fill_rect(layer.passes["Combined"].rect, tile.reshape(-1, 4))
        for name, image in (passes or {}).items():
            target = layer.passes.find_by_name(name, "")
            if target is not None:      # the view layer asked for this pass
                rows = _bottom_up(image[first_row:last_row])
                if name == "Depth":
                    np.minimum(rows, MISS_DEPTH, out=rows)
                self._write_pass(target, rows)
        self.engine.end_result(result)

    @staticmethod
    def _write_pass(target, rows: np.ndarray) -> None:
        fill_rect(target.rect, rows.reshape(-1, target.channels))

    def write_first_row(self, image: np.ndarray) -> None:
        self._write_rows(0, 1, image.reshape(-1, 4)[:self.width])

    def finish(self, image: np.ndarray, passes: dict, changed: bool = True,
               cancel=None) -> bool:
        """Write the window once more, in tiles: the passes, and the colour if `changed`
        (adaptive anti-aliasing refined pixels after they were first shown). Stops, and
        returns False, as soon as cancel() is True between two tiles."""
        named = blender_passes(passes)
        if not named and not changed:
            return True
        rows_per_tile = max(1, TILE_PIXELS // max(self.width, 1))
        flat = image.reshape(-1, 4)
        for first in range(0, self.height, rows_per_tile):
            if cancel is not None and cancel():
                return False
            last = min(first + rows_per_tile, self.height)
            self._write_rows(first, last, flat[first * self.width:last * self.width], named)
        return True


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
                 "rays": ("Whitted Rays", 1, "X", "VALUE"),
                 "error": ("Whitted Error", 1, "X", "VALUE")}


def blender_passes(passes: dict) -> dict:
    """The core's pass arrays that Blender shows, under Blender's names (views, not
    copies: each tile is converted on its way out)."""
    named = {}
    if "depth" in passes:
        named["Depth"] = passes["depth"]
    if "normal" in passes:
        named["Normal"] = passes["normal"]
    for key, (name, *_rest) in EFFECT_PASSES.items():
        if key in passes:
            named[name] = passes[key]
    first_hit = [(p.blender_4,) for p in data_passes.FIRST_HIT_PASSES] + [
        (p.blender_5,) for p in data_passes.FIRST_HIT_PASSES]
    for name, *_rest in (data_passes.VECTOR, data_passes.POSITION, *data_passes.DENOISING,
                         *first_hit):
        if name in passes:        # already under Blender's name (addon/data_passes.py)
            named[name] = passes[name]
    if "diffuse_direct" in passes:
        import bpy
        named.update(light_passes.blender_arrays(passes, bpy.app.version))
    return named
