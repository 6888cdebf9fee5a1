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
sample (its centre, core/reference/stages.py) has no spread to measure: on a sparse subset
of such pixels two more samples, kept out of the picture, measure how far the centre is
from the pixel's mean (core/integrator/error_probes.py, `probe_squared_error` here); the
pass holds 0 at the others (a value of its own pixel alone, so that tiles of a frame give
the frame's pass bit for bit), and estimated_rmse stands them for the probed ones.
docs/accuracy.md measures the estimate against references.
"""
from __future__ import annotations

import numpy as np

from ..sampling import grid_shape
from ..scene.image import linear_to_srgb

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


def squared_error(moments: np.ndarray, samples: np.ndarray,
                  probed: np.ndarray | None = None) -> np.ndarray:
    """(n,) squared standard error of each pixel in display units, averaged over channels;
    a one-sample pixel's from `probed` (NaN where it was not probed), NaN where a pixel
    has no samples or one unprobed."""
    se2 = np.full(len(samples), np.nan)
    # Only where there is a spread: an adaptive frame's pixels are mostly one-sample ones,
    # and the slope's power over a whole 1920x1080 film took 0.43 s of a CLI render.
    many = np.flatnonzero(samples >= 2)
    if len(many):
        spread = moments[many]
        slope = srgb_slope(spread[:, 0].astype(np.float64))
        se2[many] = (spread[:, 1] / samples[many, None].astype(np.float64)
                     * slope ** 2).mean(axis=1)
    if probed is not None and len(probed):
        one = samples == 1
        se2[one] = probed[one]
    return se2


def standard_error(moments: np.ndarray, samples: np.ndarray,
                   probed: np.ndarray | None = None) -> np.ndarray:
    """(n,) float32 standard error per pixel, display units; 0 where nothing measured it
    (and where a probe's unbiased estimate came out below 0)."""
    se = np.sqrt(np.maximum(squared_error(moments, samples, probed), 0.0))
    se[np.isnan(se)] = 0.0
    return se.astype(np.float32)


def estimated_rmse(moments: np.ndarray, samples: np.ndarray,
                   probed: np.ndarray | None = None) -> float | None:
    """The image's expected RMSE from its converged value, in display units; None if
    nothing measured a spread. The probed one-sample pixels stand for all one-sample
    pixels (they are a fixed share of them, picked without looking at the picture); a
    picture without probes is averaged over the pixels measured."""
    if len(moments) == 0:
        return None
    se2 = squared_error(moments, samples, probed)
    many = se2[samples >= 2]
    probes = se2[(samples == 1) & ~np.isnan(se2)]
    if not len(probes):
        return float(np.sqrt(many.mean())) if len(many) else None
    ones = int(np.count_nonzero(samples == 1))
    mse = (many.sum() + ones * probes.mean()) / (len(many) + ones)
    return float(np.sqrt(max(mse, 0.0)))


def probe_squared_error(centre: np.ndarray, first: np.ndarray,
                        second: np.ndarray) -> np.ndarray:
    """(k,) squared display error of one-sample pixels, averaged over channels, from
    their centre's radiance and two more samples of each, all (k, 3) clipped to [0, 1].

    The two are jittered independently over the whole pixel and independent of the
    centre c, so in display values (D, sRGB) E[(D(c) - D(a))(D(c) - D(b))] =
    (D(c) - E[D(a)])²: unbiased for the centre's squared error from the pixel's mean
    display value (negative at times), which is D of the pixel's mean but for the curve's
    bend over the pixel's spread. Taken in display values, not by the curve's slope at c:
    at an edge the centre may be black beside a bright mean, where the slope (12.92)
    would overstate the error tenfold."""
    c = linear_to_srgb(centre)
    return ((c - linear_to_srgb(first)) * (c - linear_to_srgb(second))).mean(axis=1)
