"""A one-sample picture's error estimate: two more samples on one pixel in 4 to 16.

A pixel of one sample holds its centre's radiance, so nothing of the pixel says how far
that is from the pixel's mean. Neighbouring pixels' differences do not say it either:
they take the picture's own detail for error, 1.2 (three_spheres) to 2.0 (terrain) times
the RMSE measured against a 256-sample reference at 240x135 (1.1 to 1.7 by second
differences). So one pixel of each b x b block of the full image (which one, a hash of
the block and the seed: a tile picks the same as its frame; b by probe_block) that
still has one sample after adaptive anti-aliasing gets PROBES more samples, each jittered
over the whole pixel by keys of a stage of its own, and core/wavefront/error.py's
probe_squared_error turns them and the centre into that pixel's squared error. They are
not put in the picture, which stays the one-sample one; their rays count in the stats'
rays (stats["error_probes"] says how many samples and seconds), not in
samples_per_pixel. A render given a sample_block (a shutter's time slice) is not probed:
its one sample is a stratum of the pixel's, not its centre.
"""
from __future__ import annotations

from functools import partial

import numpy as np

from ..sampling import uniform
from ..wavefront.error import probe_squared_error

BLOCKS = (4, 3, 2)           # the block's side, cheapest first
# Probes enough for the estimate to hold: over 10 seeds at 240x135, one in 16 pixels
# (2,025) gave terrain 0.65-1.08 of the measured RMSE, one in 4 (8,100) 0.82-1.04.
MIN_PROBES = 8000
PROBES = 2
# Stages of their own (keys: core/reference/stages.py's STAGE_BIT), above any adaptive one.
PROBE_STAGES = (254, 255)
DIM_PROBE_PIXEL = 5          # the hash picking a block's pixel (camera: 0-4)


def probe_block(width: int, height: int) -> int:
    """The block's side for a full image: the largest whose blocks number MIN_PROBES (one
    in 16 pixels from 480x270 on, +12.5 % camera samples), else 2 (one in 4, +50 %)."""
    return next((b for b in BLOCKS if width * height >= MIN_PROBES * b * b), BLOCKS[-1])


def probed_pixels(window, width: int, height: int, seed: int) -> np.ndarray:
    """Window pixels (row-major indices) probed: one per block of the full image, where
    the block's chosen pixel lies in the image and the window."""
    x0, y0, x1, y1 = window
    side = probe_block(width, height)
    cols, rows = -(-width // side), -(-height // side)
    block = np.arange(cols * rows, dtype=np.uint64)
    cell = (uniform(block, DIM_PROBE_PIXEL, seed) * side * side).astype(np.int64)
    bx, by = np.arange(cols * rows) % cols, np.arange(cols * rows) // cols
    px = bx * side + cell % side
    py = by * side + cell // side
    inside = (px >= x0) & (px < x1) & (py >= y0) & (py < y1)
    return np.sort((py[inside] - y0) * (x1 - x0) + px[inside] - x0)


def probe_jobs(tracer, pixels: np.ndarray, chunk_size: int) -> list:
    """Each probe stage's one sample for the pixels, in chunks of about chunk_size rays."""
    return [partial(tracer.trace_pixels, pixels[i:i + chunk_size], 1, stage)
            for stage in PROBE_STAGES for i in range(0, len(pixels), chunk_size)]


def probe_estimates(film, parts) -> tuple[np.ndarray, np.ndarray]:
    """(pixels, squared display errors) from the probe stages' traced parts (ChunkResults
    in probe_jobs' order), against the film's one-sample values."""
    half = len(parts) // PROBES
    pixels = np.concatenate([p.pixels.pixels for p in parts[:half]])
    first, second = (np.concatenate([p.pixels.moments[:, 0] for p in group])
                     for group in (parts[:half], parts[half:]))
    return pixels, probe_squared_error(film.moments[pixels, 0].astype(np.float64),
                                       first, second)
