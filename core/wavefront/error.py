"""How far a pixel may be from its converged value, as a viewer sees it: the "error" pass.

The film keeps, per pixel and channel, the mean of the samples' radiance clipped to [0, 1]
(what a display shows) and their *local* variance: half the mean squared difference of
samples in neighbouring strata of the pixel's jittered grid (core/sampling.py's
`stratified`), the successive-difference estimator of systematic sampling. Where the
samples are independent it is the plain variance; where the picture is smooth across a
pixel, neighbouring strata agree and it shrinks, as the stratified mean's error does; the
plain variance would overstate the error there about 1.5 times at 64 samples (measured on
three_spheres). Divided by N it is the squared standard error of the pixel's mean; the sRGB
curve's slope at the mean carries it into display units (the delta method), because the
error that matters, bench/common/metrics.py's RMSE, compares sRGB values. A pixel with one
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
