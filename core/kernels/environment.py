"""Escaped rays that see an environment texture (core/scene/environment.py compiled)."""
import math

import numpy as np

from . import allocating, helper, kernel


@helper
def equirectangular_lookup(pixels, vx, vy, vz, out, i):
    """core.scene.environment's uv map and bilinear lookup for one vector, into out[i]."""
    h, w = pixels.shape[0], pixels.shape[1]
    length = math.sqrt(vx * vx + vy * vy + vz * vz)
    u = w_ = 0.0
    if length > 0:
        u = (math.pi - math.atan2(vy, vx)) / (2 * math.pi)
        w_ = 1 - math.acos(min(max(vz / length, -1.0), 1.0)) / math.pi
    x = (u % 1.0) * w - 0.5
    y = min(max((1.0 - w_) * h - 0.5, 0.0), h - 1.0)
    fx0, fy0 = math.floor(x), math.floor(y)
    fx, fy = x - fx0, y - fy0
    x0, y0 = np.int64(fx0) % w, np.int64(fy0)
    x1, y1 = (x0 + 1) % w, min(y0 + 1, h - 1)
    for k in range(3):
        top = pixels[y0, x0, k] * (1 - fx) + pixels[y0, x1, k] * fx
        bottom = pixels[y1, x0, k] * (1 - fx) + pixels[y1, x1, k] * fx
        out[i, k] = top * (1 - fy) + bottom * fy


@helper
def mapped(matrix, offset, d, i, k):
    """Component k of the Mapping node's vector for direction d[i]."""
    return matrix[k, 0] * d[i, 0] + matrix[k, 1] * d[i, 1] + matrix[k, 2] * d[i, 2] + offset[k]


@allocating
def add_environment(L, n, sample, branch, beta, found, d, matrix, offset, strength, pixels):
    """Escaped rays add the environment's radiance from their direction times throughput."""
    _add_environment(L, n, sample, branch, beta, found, d, matrix, offset, strength, pixels,
                     np.empty((1, 3)))


@kernel
def _add_environment(L, n, sample, branch, beta, found, d, matrix, offset, strength, pixels,
                     seen):
    for i in range(len(sample)):
        if found[i]:
            continue
        equirectangular_lookup(pixels, mapped(matrix, offset, d, i, 0),
                               mapped(matrix, offset, d, i, 1),
                               mapped(matrix, offset, d, i, 2), seen, 0)
        row = branch[i] * n + sample[i]
        for k in range(3):
            L[row, k] += beta[i, k] * strength * seen[0, k]
