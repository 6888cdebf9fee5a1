"""How far a pixel may be from its converged value, as a viewer sees it: the "error" pass.

The film keeps, per pixel and channel, the mean of the samples' radiance clipped to [0, 1]
(what a display shows) and their *local* variance: the mean square of contrasts between
samples in neighbouring strata of the pixel's jittered grid (core/sampling.py's
`stratified`), the difference estimators of systematic sampling. Where the samples are
independent each gives the plain variance; where the picture is smooth across a pixel,
neighbouring strata agree and it shrinks, as the stratified mean's error does. First
differences of two strata still see the mean's change from one stratum to the next: on
terrain, whose every pixel holds sub-pixel relief, they overstated the error 1.4 times at
4 to 64 samples (the plain variance 1.5 to 2.9 times), so wherever the grid has three
strata in a row or a 2 x 2 block the contrasts are second differences, which cancel a mean
that changes linearly across the pixel: 1.06 to 1.14 times there, and three_spheres and
glass_stack within 0.94 to 1.06 (240x135 against 256 samples, docs/accuracy.md).
Divided by N it is the squared standard error of the pixel's mean; the sRGB curve's slope
at the mean carries it into display units (the delta method), because the error that
matters, bench/common/metrics.py's RMSE, compares sRGB values. A pixel with one
sample has no spread to measure: the pass holds 0 there (a value of its own pixel alone,
so that tiles of a frame give the frame's pass bit for bit), and estimated_rmse leaves
it out. docs/accuracy.md measures the estimate against references.
"""
from __future__ import annotations

import numpy as np

from ..sampling import grid_shape

# sRGB's encoding: linear below this, a 1/2.4 power above (IEC 61966-2-1)
SRGB_KNEE = 0.0031308


def srgb_slope(x: np.ndarray) -> np.ndarray:
    """d sRGB(x) / dx: 12.92 on the linear segment, the power's slope above it."""
    power = 1.055 / 2.4 * np.maximum(x, SRGB_KNEE) ** (1.0 / 2.4 - 1.0)
    return np.where(x <= SRGB_KNEE, 12.92, power)


def neighbour_pairs(spp: int) -> tuple[np.ndarray, np.ndarray]:
    """Sample indices (a, b) of horizontally and vertically neighbouring strata."""
    cols, _ = grid_shape(spp)
    j = np.arange(spp)
    right = j[(j + 1) % cols != 0]
    below = j[j + cols < spp]
    return np.concatenate([right, below]), np.concatenate([right + 1, below + cols])


def stratum_contrasts(spp: int) -> tuple[np.ndarray, np.ndarray]:
    """(m, 4) sample indices and (m, 4) weights of the contrasts whose mean square
    estimates the variance of a pixel's samples within their strata (module docstring).

    Each contrast's weights sum to 0 and their squares to 1, so that noise independent
    between strata gives E[c²] = σ². Where the grid allows, second order: along a row or
    column (1, -2, 1)/√6, and over a 2 x 2 block of strata (1, -1, -1, 1)/2, which cancel
    a mean that changes linearly across the pixel; else (2 strata) the first differences
    (1, -1)/√2 of neighbour_pairs. Unused slots have index 0 and weight 0."""
    cols, rows = grid_shape(spp)
    at = lambda r, c: r * cols + c
    terms = []
    for r in range(rows):
        for c in range(cols):
            if c + 2 < cols:
                terms.append(((at(r, c), at(r, c + 1), at(r, c + 2)), (1, -2, 1)))
            if r + 2 < rows:
                terms.append(((at(r, c), at(r + 1, c), at(r + 2, c)), (1, -2, 1)))
            if c + 1 < cols and r + 1 < rows:
                terms.append(((at(r, c), at(r, c + 1), at(r + 1, c), at(r + 1, c + 1)),
                              (1, -1, -1, 1)))
    if not terms:
        terms = [((a, b), (1, -1)) for a, b in zip(*neighbour_pairs(spp))]
    index = np.zeros((len(terms), 4), dtype=np.int64)
    weight = np.zeros((len(terms), 4))
    for q, (i, w) in enumerate(terms):
        index[q, :len(i)] = i
        weight[q, :len(w)] = np.asarray(w) / np.sqrt(np.sum(np.square(w)))
    return index, weight


def squared_error(moments: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(n,) squared standard error of each pixel in display units, averaged over channels;
    NaN where a pixel has fewer than two samples."""
    n = samples.astype(np.float64)
    mean = moments[:, 0].astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        se2 = moments[:, 1] / n[:, None] * srgb_slope(mean) ** 2
    se2 = se2.mean(axis=1)
    se2[n < 2] = np.nan
    return se2


def standard_error(moments: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(n,) float32 standard error per pixel, display units; 0 for one-sample pixels."""
    se = np.sqrt(squared_error(moments, samples))
    se[np.isnan(se)] = 0.0
    return se.astype(np.float32)


def estimated_rmse(moments: np.ndarray, samples: np.ndarray) -> float | None:
    """The image's expected RMSE from its converged value, in display units; None if no
    pixel has two samples to measure a spread from."""
    if len(moments) == 0:
        return None
    se2 = squared_error(moments, samples)
    measured = se2[~np.isnan(se2)]
    return float(np.sqrt(measured.mean())) if len(measured) else None
