"""The world as a light, compiled (core/scene/world_light.py): cosine-weighted samples of a
constant colour about the shading normal, or an environment texture sampled by its
luminance CDF (marginal rows, conditional columns), through a Mapping node's inverse."""
import math

from . import helper
from .cdf import pick_from_cdf
from .environment import equirectangular_lookup


@helper
def _cosine(ns, i, u1, u2):
    """A cosine-weighted direction about ns[i] (the same basis and disk as the reference)."""
    nx, ny, nz = ns[i, 0], ns[i, 1], ns[i, 2]
    sign = 1.0 if nz >= 0 else -1.0
    a = -1.0 / (sign + nz)
    b = nx * ny * a
    tx, ty, tz = 1 + sign * nx * nx * a, sign * b, -sign * nx
    sx, sy, sz = b, sign + ny * ny * a, -ny
    p, q = 2 * u1 - 1, 2 * u2 - 1
    if p == 0 and q == 0:
        dx = dy = 0.0
    elif abs(p) > abs(q):
        phi = (math.pi / 4) * (q / p)
        dx, dy = p * math.cos(phi), p * math.sin(phi)
    else:
        phi = math.pi / 2 - (math.pi / 4) * (p / q)
        dx, dy = q * math.cos(phi), q * math.sin(phi)
    dz = math.sqrt(max(1.0 - dx * dx - dy * dy, 0.0))
    return (dx * tx + dy * sx + dz * nx, dx * ty + dy * sy + dz * ny,
            dx * tz + dy * sz + dz * nz)


@helper
def _radiance(world, strength, wx, wy, wz, out):
    """The texture's radiance from direction w, into out[0]."""
    pixels, matrix, offset = world[0], world[5], world[6]
    vx = matrix[0, 0] * wx + matrix[0, 1] * wy + matrix[0, 2] * wz + offset[0]
    vy = matrix[1, 0] * wx + matrix[1, 1] * wy + matrix[1, 2] * wz + offset[1]
    vz = matrix[2, 0] * wx + matrix[2, 1] * wy + matrix[2, 2] * wz + offset[2]
    equirectangular_lookup(pixels, vx, vy, vz, out, 0)
    for k in range(3):
        out[0, k] *= strength


@helper
def world_sample(world, color, strength, has_texture, uniform_sphere, det, ns, i, u1, u2,
                 out):
    """(wi, E = L / pdf into out[0]) of one world sample at shading point i."""
    if not has_texture:
        wx, wy, wz = _cosine(ns, i, u1, u2)
        cos = max(wx * ns[i, 0] + wy * ns[i, 1] + wz * ns[i, 2], 1e-12)
        for k in range(3):
            out[0, k] = math.pi / cos * color[k]
        return wx, wy, wz
    if uniform_sphere:
        z = 1.0 - 2.0 * u1
        r = math.sqrt(max(1.0 - z * z, 0.0))
        phi = 2 * math.pi * u2
        wx, wy, wz = r * math.cos(phi), r * math.sin(phi), z
        scale = 4 * math.pi
    else:
        wx, wy, wz, pdf = _by_luminance(world, det, u1, u2)
        scale = 1.0 / pdf if pdf > 0 else 0.0
    # One texture lookup for both ways of sampling: each inlined copy of it made the
    # direct-light kernel's compile longer (Numba copies inlined IR block by block).
    _radiance(world, strength, wx, wy, wz, out)
    for k in range(3):
        out[0, k] *= scale
    return wx, wy, wz


@helper
def _by_luminance(world, det, u1, u2):
    """(wi, pdf) by the texture's luminance CDF: marginal rows, conditional columns."""
    row_cdf, col_cdf, pixel_p, inverse = world[1], world[2], world[3], world[4]
    h, w = col_cdf.shape[0], col_cdf.shape[1]
    row, fy = pick_from_cdf(row_cdf, u1)
    col, fx = pick_from_cdf(col_cdf[row], u2)
    theta = math.pi * (row + fy) / h
    phi = math.pi - 2 * math.pi * (col + fx) / w
    st = math.sin(theta)
    vx, vy, vz = st * math.cos(phi), st * math.sin(phi), math.cos(theta)
    dx = inverse[0, 0] * vx + inverse[0, 1] * vy + inverse[0, 2] * vz
    dy = inverse[1, 0] * vx + inverse[1, 1] * vy + inverse[1, 2] * vz
    dz = inverse[2, 0] * vx + inverse[2, 1] * vy + inverse[2, 2] * vz
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    pdf = (pixel_p[row, col] * w * h / (2 * math.pi ** 2 * st) if st > 0 else 0.0)
    return dx / length, dy / length, dz / length, pdf * det * length ** 3
