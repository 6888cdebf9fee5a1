"""Perturbed shading normals, compiled (core/reference/bump.py is the NumPy reference, whose
docstrings say what each step means): hit by hit, the same float64 arithmetic."""
import math

from . import helper, kernel


@helper
def _normalize_into(out, i, x, y, z, fx, fy, fz):
    """out[i] = (x, y, z) normalised, or the fallback where it has no length."""
    length = math.sqrt(x * x + y * y + z * z)
    if length > 1e-12 and math.isfinite(length):
        out[i, 0], out[i, 1], out[i, 2] = x / length, y / length, z / length
    else:
        out[i, 0], out[i, 1], out[i, 2] = fx, fy, fz


@helper
def _keep_facing(out, i, ns, wo, min_facing):
    nx, ny, nz = out[i, 0], out[i, 1], out[i, 2]
    cos = nx * wo[i, 0] + ny * wo[i, 1] + nz * wo[i, 2]
    if cos < min_facing:
        lift = min_facing - cos
        _normalize_into(out, i, nx + lift * wo[i, 0], ny + lift * wo[i, 1],
                        nz + lift * wo[i, 2], ns[i, 0], ns[i, 1], ns[i, 2])
        nx, ny, nz = out[i, 0], out[i, 1], out[i, 2]
    _normalize_into(out, i, nx, ny, nz, ns[i, 0], ns[i, 1], ns[i, 2])


@kernel
def normal_map(color, strength, ns, wo, dpdu, dpdv, facing, min_facing, out):
    for i in range(len(ns)):
        n0, n1, n2 = ns[i, 0], ns[i, 1], ns[i, 2]
        along = dpdu[i, 0] * n0 + dpdu[i, 1] * n1 + dpdu[i, 2] * n2
        tx, ty, tz = dpdu[i, 0] - along * n0, dpdu[i, 1] - along * n1, dpdu[i, 2] - along * n2
        tl = math.sqrt(tx * tx + ty * ty + tz * tz)
        if not (tl > 1e-12 and math.isfinite(tl)):
            out[i, 0], out[i, 1], out[i, 2] = n0, n1, n2
            _keep_facing(out, i, ns, wo, min_facing)
            continue
        tx, ty, tz = tx / tl, ty / tl, tz / tl
        bx, by, bz = n1 * tz - n2 * ty, n2 * tx - n0 * tz, n0 * ty - n1 * tx
        if bx * dpdv[i, 0] + by * dpdv[i, 1] + bz * dpdv[i, 2] < 0:
            bx, by, bz = -bx, -by, -bz
        cx, cy, cz = 2.0 * color[i, 0] - 1.0, 2.0 * color[i, 1] - 1.0, 2.0 * color[i, 2] - 1.0
        f = facing[i]
        _normalize_into(out, i, f * (cx * tx + cy * bx) + cz * n0,
                        f * (cx * ty + cy * by) + cz * n1, f * (cx * tz + cy * bz) + cz * n2,
                        n0, n1, n2)
        if strength != 1.0:
            _normalize_into(out, i, n0 + (out[i, 0] - n0) * strength,
                            n1 + (out[i, 1] - n1) * strength,
                            n2 + (out[i, 2] - n2) * strength, n0, n1, n2)
        _keep_facing(out, i, ns, wo, min_facing)


@kernel
def bump(heights, step, distance, strength, ns, wo, dpdu, dpdv, min_facing, out):
    for i in range(len(ns)):
        n0, n1, n2 = ns[i, 0], ns[i, 1], ns[i, 2]
        dx = (dpdu[i, 0] * step, dpdu[i, 1] * step, dpdu[i, 2] * step)
        dy = (dpdv[i, 0] * step, dpdv[i, 1] * step, dpdv[i, 2] * step)
        rx = (dy[1] * n2 - dy[2] * n1, dy[2] * n0 - dy[0] * n2, dy[0] * n1 - dy[1] * n0)
        ry = (n1 * dx[2] - n2 * dx[1], n2 * dx[0] - n0 * dx[2], n0 * dx[1] - n1 * dx[0])
        det = dx[0] * rx[0] + dx[1] * rx[1] + dx[2] * rx[2]
        if not abs(det) > 0:
            out[i, 0], out[i, 1], out[i, 2] = n0, n1, n2
            _keep_facing(out, i, ns, wo, min_facing)
            continue
        hx, hy = heights[i, 1] - heights[i, 0], heights[i, 2] - heights[i, 0]
        s = distance * (1.0 if det > 0 else -1.0)
        g = (hx * rx[0] + hy * ry[0], hx * rx[1] + hy * ry[1], hx * rx[2] + hy * ry[2])
        a = abs(det)
        _normalize_into(out, i, a * n0 - s * g[0], a * n1 - s * g[1], a * n2 - s * g[2],
                        n0, n1, n2)
        _normalize_into(out, i, strength * out[i, 0] + (1.0 - strength) * n0,
                        strength * out[i, 1] + (1.0 - strength) * n1,
                        strength * out[i, 2] + (1.0 - strength) * n2, n0, n1, n2)
        _keep_facing(out, i, ns, wo, min_facing)
