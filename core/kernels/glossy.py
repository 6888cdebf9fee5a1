"""The GGX lobe of rough reflection and refraction (core/reference/glossy.py compiled): visible-
normal sampling and Smith's height-correlated shadowing, on scalars."""
import math

import numpy as np

from ..reference.glossy import KEY_SHIFT
from . import kernel
from .random import grid_shape, uniform
from .vectors import _unit

_SHIFT = np.uint64(KEY_SHIFT)


@kernel
def child_key(key, j):
    return key ^ ((np.uint64(j) + np.uint64(1)) << _SHIFT)


@kernel
def lobe_uniforms(key, j, count, salt_x, salt_y):
    """Stratified sample j of `count`, jittered by the child's key (glossy.lobe_uniforms)."""
    cols, rows = grid_shape(count)
    return ((j % cols + uniform(key, salt_x)) / cols,
            (j // cols + uniform(key, salt_y)) / rows)


@kernel
def visible_normal(wx, wy, wz, nx, ny, nz, alpha, u1, u2):
    """A GGX microfacet normal visible from w, about the unit normal n (world space)."""
    sign = 1.0 if nz >= 0 else -1.0
    a = -1.0 / (sign + nz)
    b = nx * ny * a
    tx, ty, tz = 1.0 + sign * nx * nx * a, sign * b, -sign * nx
    sx, sy, sz = b, sign + ny * ny * a, -ny
    lx, ly = wx * tx + wy * ty + wz * tz, wx * sx + wy * sy + wz * sz
    lz = max(wx * nx + wy * ny + wz * nz, 1e-9)
    vx, vy, vz = _unit(alpha * lx, alpha * ly, lz)
    lensq = vx * vx + vy * vy
    if lensq > 0:
        inv = 1.0 / math.sqrt(lensq)
        t1x, t1y, t1z = -vy * inv, vx * inv, 0.0
    else:
        t1x, t1y, t1z = 1.0, 0.0, 0.0
    t2x, t2y, t2z = vy * t1z - vz * t1y, vz * t1x - vx * t1z, vx * t1y - vy * t1x
    r, phi = math.sqrt(u1), 2.0 * math.pi * u2
    p1, p2 = r * math.cos(phi), r * math.sin(phi)
    h = 0.5 * (1.0 + vz)
    p2 = (1.0 - h) * math.sqrt(max(1.0 - p1 * p1, 0.0)) + h * p2
    p3 = math.sqrt(max(1.0 - p1 * p1 - p2 * p2, 0.0))
    hx = p1 * t1x + p2 * t2x + p3 * vx
    hy = p1 * t1y + p2 * t2y + p3 * vy
    hz = p1 * t1z + p2 * t2z + p3 * vz
    mx, my, mz = _unit(alpha * hx, alpha * hy, max(hz, 1e-9))
    return (mx * tx + my * sx + mz * nx, mx * ty + my * sy + mz * ny,
            mx * tz + my * sz + mz * nz)


@kernel
def _lambda(cos, alpha):
    c2 = max(cos * cos, 1e-24)
    return 0.5 * (math.sqrt(1.0 + alpha * alpha * (1.0 - c2) / c2) - 1.0)


@kernel
def shadowing_over_masking(cos_o, cos_i, alpha):
    """G2(wo, wi) / G1(wo), height-correlated (glossy.shadowing_over_masking)."""
    lo = _lambda(cos_o, alpha)
    return (1.0 + lo) / (1.0 + lo + _lambda(abs(cos_i), alpha))
