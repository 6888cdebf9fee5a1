"""The film: the pixel window being rendered and the buffers each traced chunk lands in.

A window is (x0, y0, x1, y1) in pixels of the full camera image, row 0 at the top, x1 and
y1 exclusive; Blender's render border becomes one. Besides the colour, the film keeps two
passes of the first hit per pixel: the depth along the camera's view axis (nearest over
the pixel's samples, MISS_DEPTH where nothing was hit, as Blender writes it) and the
average shading normal in world space; the image split by effect (core/wavefront/samples.py); the
rays traced and the samples taken per pixel; and the first two moments of each pixel's
samples, clipped to the displayable [0, 1], from which the "error" pass estimates the
pixel's standard error as a viewer sees it (core/wavefront/error.py); and Cycles' light
passes (core/wavefront/light_passes.py), kept raw with their colours and divided on the way
out as Cycles divides them.

Only the colour and the sample counts are always kept (20 bytes a pixel, float32 and
int32); each other pass is kept only when the caller asks for it (`passes=`), because at
8000x8000 every 4 bytes a pixel are 256 MB. A pass that is not kept is a zero-length array,
so the compiled store kernel sees the same types either way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SettingsError
from .data_passes import DATA_PASSES
from .error import standard_error
from .light_passes import COLOUR_PASSES, DIVIDED, RAW_PASSES, safe_divide_even_color
from .rays import Branch

MISS_DEPTH = 1.0e10
# Passes a render may keep besides colour and samples; "effects" is the image split into
# direct / reflection / refraction (core.wavefront.rays.Branch).
OPTIONAL_PASSES = ("depth", "normal", "effects", "rays", "error")
# Passes kept only when named (passes=None keeps OPTIONAL_PASSES, not these): "light" is
# Cycles' Diffuse / Glossy / Transmission Direct, Indirect and Color, Emission, Environment
# and Volume Direct / Indirect; "position" the first hit's world position (0 on a miss);
# "mist", "index" (Object and Material Index), "uv" and "ao" (Ambient Occlusion) Cycles'
# data passes (core/wavefront/data_passes.py).
NAMED_PASSES = ("light", "position") + DATA_PASSES
KNOWN_PASSES = OPTIONAL_PASSES + NAMED_PASSES


def check_passes(passes) -> frozenset:
    """The optional passes to keep: all of them for None (the API's default)."""
    if passes is None:
        return frozenset(OPTIONAL_PASSES)
    if isinstance(passes, str):
        passes = (passes,)
    try:
        chosen = frozenset(passes)
    except TypeError:
        raise SettingsError(f"render: passes must be a list of names from "
                            f"{KNOWN_PASSES}, got {passes!r}") from None
    unknown = sorted(str(p) for p in chosen - set(KNOWN_PASSES))
    if unknown:
        raise SettingsError(f"render: unknown pass {', '.join(unknown)}; "
                            f"passes are {', '.join(KNOWN_PASSES)}")
    return chosen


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
    # (n,2,3) mean and mean square of the samples' radiance clipped to [0, 1]
    moments: np.ndarray | None = None
    # (len(RAW_PASSES),n,3) and (len(COLOUR_PASSES),n,3) means, where light passes are kept
    lights: np.ndarray | None = None
    colours: np.ndarray | None = None
    position: np.ndarray | None = None   # (n,3) mean first-hit position, where kept
    data: dict | None = None    # the kept data passes' pixel values (DataSampleBuffers.means)


class Film:
    def __init__(self, window: tuple[int, int, int, int], passes=None):
        x0, y0, x1, y1 = window
        self.width, self.height = x1 - x0, y1 - y0
        n = self.width * self.height
        self.kept = check_passes(passes)
        size = lambda name: n if name in self.kept else 0
        self.rgba = np.zeros((n, 4), dtype=np.float32)
        self.samples = np.zeros(n, dtype=np.int32)
        self.depth = np.full(size("depth"), MISS_DEPTH, dtype=np.float32)
        self.normal = np.zeros((size("normal"), 3), dtype=np.float32)
        self.branches = np.zeros((3, size("effects"), 3), dtype=np.float32)
        self.rays = np.zeros(size("rays"), dtype=np.float32)
        self.moments = np.zeros((size("error"), 2, 3), dtype=np.float32)
        # one-sample pixels' squared error from probes (core/integrator/error_probes.py)
        self.probed = np.full(size("error"), np.nan, dtype=np.float32)
        self.lights = np.zeros((len(RAW_PASSES), size("light"), 3), dtype=np.float32)
        self.colours = np.zeros((len(COLOUR_PASSES), size("light"), 3), dtype=np.float32)
        self.position = np.zeros((size("position"), 3), dtype=np.float32)
        self.mist = np.ones(size("mist"), dtype=np.float32)
        self.object_index = np.zeros(size("index"), dtype=np.float32)
        self.material_index = np.zeros(size("index"), dtype=np.float32)
        self.uv = np.zeros((size("uv"), 3), dtype=np.float32)
        self.ao = np.zeros(size("ao"), dtype=np.float32)
        self.nonfinite_pixels = 0
        self.first_nonfinite: int | None = None   # window pixel index of the first one

    @property
    def pixel_count(self) -> int:
        return self.width * self.height

    def store(self, part: ChunkPixels) -> None:
        """Add a set of pixels' samples: the first set replaces, later ones are averaged in
        by sample count (adaptive anti-aliasing's extra samples)."""
        px = part.pixels
        self.store_moments(part)
        self.store_lights(part)
        self.store_data(part)
        before = self.samples[px].astype(np.float64)
        w_old = (before / (before + part.spp))[:, None]
        w_new = 1.0 - w_old
        blend = lambda old, new: old * w_old + new * w_new
        self.rgba[px, :3] = blend(self.rgba[px, :3], part.rgb)
        self.rgba[px, 3] = blend(self.rgba[px, 3:4], part.alpha[:, None])[:, 0]
        if "normal" in self.kept:
            self.normal[px] = blend(self.normal[px], part.normal)
        if "effects" in self.kept:
            for b in range(3):
                self.branches[b, px] = blend(self.branches[b, px], part.branches[b])
        if "depth" in self.kept:
            self.depth[px] = np.minimum(self.depth[px], part.depth)
        if "rays" in self.kept:
            self.rays[px] += part.rays
        self.samples[px] += part.spp
        self._zero_nonfinite(px)

    def store_moments(self, part: ChunkPixels) -> None:
        """Blend the set's sample moments in by sample count; before the counts change."""
        if "error" not in self.kept or part.moments is None:
            return
        px = part.pixels
        before = self.samples[px]
        if not before.any():            # the first pass: nothing to blend with
            self.moments[px] = part.moments
            return
        w_old = (before / (before + part.spp)).astype(np.float32)[:, None, None]
        self.moments[px] = self.moments[px] * w_old + part.moments * (1.0 - w_old)

    def store_lights(self, part: ChunkPixels) -> None:
        """Blend the set's light passes and position in by sample count; before the counts
        change. A light value that is not finite is zeroed, as the colour is."""
        px = part.pixels
        before = self.samples[px].astype(np.float64)
        w_old = (before / (before + part.spp))[None, :, None]
        if "position" in self.kept and part.position is not None:
            self.position[px] = self.position[px] * w_old[0] + part.position * (1.0 - w_old[0])
        if "light" not in self.kept or part.lights is None:
            return
        for film, new in ((self.lights, part.lights), (self.colours, part.colours)):
            blended = film[:, px] * w_old + new * (1.0 - w_old)
            film[:, px] = np.where(np.isfinite(blended), blended, 0.0)

    def store_data(self, part: ChunkPixels) -> None:
        """Mist and UV blended in by sample count, before the counts change; the indices
        are the pixel's first sample's, so only a pixel's first set writes them."""
        if part.data is None:
            return
        px = part.pixels
        before = self.samples[px].astype(np.float64)
        w_old = before / (before + part.spp)
        for name in ("mist", "ao"):
            if name in part.data:
                film = getattr(self, name)
                film[px] = film[px] * w_old + part.data[name] * (1.0 - w_old)
        if "uv" in part.data:
            self.uv[px] = (self.uv[px] * w_old[:, None]
                           + part.data["uv"] * (1.0 - w_old[:, None]))
        if "object_index" in part.data:
            new = before == 0
            self.object_index[px[new]] = part.data["object_index"][new]
            self.material_index[px[new]] = part.data["material_index"][new]

    def _zero_nonfinite(self, px: np.ndarray) -> None:
        """No NaN or Inf may reach a pixel (none should exist); count any that would have."""
        bad = px[~np.isfinite(self.rgba[px]).all(axis=1)]
        if len(bad):
            self.rgba[bad] = 0.0
            if "effects" in self.kept:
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
        """The kept passes as image-shaped views of the film (no copies)."""
        h, w = self.height, self.width
        passes = {"samples": self.samples.reshape(h, w)}
        if "depth" in self.kept:
            passes["depth"] = self.depth.reshape(h, w)
        if "normal" in self.kept:
            passes["normal"] = self.normal.reshape(h, w, 3)
        if "rays" in self.kept:
            passes["rays"] = self.rays.reshape(h, w)
        if "error" in self.kept:
            passes["error"] = standard_error(self.moments, self.samples,
                                             self.probed).reshape(h, w)
        if "effects" in self.kept:
            for b in Branch:
                passes[b.label] = self.branches[b].reshape(h, w, 3)
        if "light" in self.kept:
            passes.update(self.light_passes())
        if "position" in self.kept:
            passes["position"] = self.position.reshape(h, w, 3)
        if "mist" in self.kept:
            passes["mist"] = self.mist.reshape(h, w)
        if "index" in self.kept:
            passes["object_index"] = self.object_index.reshape(h, w)
            passes["material_index"] = self.material_index.reshape(h, w)
        if "uv" in self.kept:
            passes["uv"] = self.uv.reshape(h, w, 3)
        if "ao" in self.kept:       # Cycles' AO is a colour: the same in R, G and B
            passes["ao"] = np.broadcast_to(self.ao.reshape(h, w, 1), (h, w, 3))
        return passes

    def light_passes(self) -> dict:
        """Cycles' light passes: Direct and Indirect divided by their Color (copies)."""
        h, w = self.height, self.width
        out = {name: self.colours[c].reshape(h, w, 3) for c, name in enumerate(COLOUR_PASSES)}
        for r, name in enumerate(RAW_PASSES):
            raw = self.lights[r].reshape(h, w, 3)
            out[name] = (safe_divide_even_color(raw, out[DIVIDED[name]]) if name in DIVIDED
                         else raw)
        out["diffuse_indirect"] = np.zeros((h, w, 3), np.float32)
        return out
