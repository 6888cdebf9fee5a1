"""Where secondary rays start and where shadow rays stop.

Origins are offset off the surface by the method of Wächter & Binder (Ray Tracing Gems,
ch. 6): a move of a fixed number of float32 ULPs along the geometric normal, which scales
with the magnitude of the coordinates, and a small absolute step near the origin where
ULPs become tiny.

The move is made in the frame of the object the point lies on (its offset frame: an
origin and a scale). Triangles are intersected by Embree in float32 world coordinates, so
their frame is the world's. Spheres and planes are intersected analytically in float64,
relative to their centre or point: their frame is that centre or point, scaled to the
sphere's radius or to the scene around the plane. Without it, a glass sphere of radius
1e-4 at x = 1e3 got an offset of 32 ULPs of 1e3, about 2e-3, so its refraction rays
started beyond its far side. The moved point is then put back in world coordinates in
float64 (not rounded to float32): the analytic shapes see it exactly, Embree rounds it.
"""
from __future__ import annotations

import numpy as np

ORIGIN = 1.0 / 32.0
FLOAT_SCALE = 1.0 / 65536.0
INT_SCALE = 32.0
# A shadow ray stops this fraction short of the light: the same number of float32 ULPs.
SHADOW_END = 1.0 - INT_SCALE * 2.0 ** -23


def offset_origin(p: np.ndarray, n: np.ndarray, scale=1.0, origin=None) -> np.ndarray:
    """Move points p off their surface along unit normals n (already on the leaving side).

    `scale` (one number, or one per point) shrinks the near-origin region and its fixed
    step for objects smaller than a unit (see scene_scale): W&B's constants assume
    coordinates of order 1, and in a scene a thousandth of that size their fixed step
    would be a visible gap. `origin` (one per point) is the offset frame's origin: the
    move is made on p - origin. Without one, the result is float32-exact world points.
    """
    local = p if origin is None else p - origin
    scale = np.asarray(scale, dtype=np.float64)
    scale = scale[:, None] if scale.ndim == 1 else scale
    # In units of the scale (a power of two, so exactly): the same moves as scaling the
    # constants, without float32 underflow where coordinates are below its range.
    p32 = np.ascontiguousarray(local / scale, dtype=np.float32)
    n32 = n.astype(np.float32)
    of_i = (INT_SCALE * n32).astype(np.int32)
    p_bits = p32.view(np.int32)
    moved = np.where(p32 < 0, p_bits - of_i, p_bits + of_i).view(np.float32)
    near_origin = np.abs(p32) < np.float32(ORIGIN)
    moved = np.where(near_origin, p32 + np.float32(FLOAT_SCALE) * n32, moved)
    moved = moved.astype(np.float64) * scale
    return moved if origin is None else origin + moved


def object_frames(geometry) -> np.ndarray:
    """Each object's offset frame as a row (origin x, y, z, scale), by object id (core/
    accel.py's Geometry): meshes in the world frame; a sphere about its centre at its
    radius; a plane about its point, at the size of the scene seen from there."""
    g = geometry
    frames = np.zeros((g.plane_id0 + len(g.plane_point), 4))
    frames[:g.sphere_id0, 3] = g.offset_scale
    spheres = slice(g.sphere_id0, g.plane_id0)
    frames[spheres, :3] = g.sphere_center
    frames[spheres, 3] = [scene_scale(r) for r in g.sphere_radius]
    for i, q in enumerate(g.plane_point):
        frames[g.plane_id0 + i] = (*q, scene_scale(g.extent(around=q)))
    return frames


def scene_scale(extent: float) -> float:
    """The power of two at or above the scene's largest coordinate, but at most 1."""
    if not np.isfinite(extent) or extent <= 0:
        return 1.0
    return float(min(1.0, 2.0 ** np.ceil(np.log2(extent))))


def leaving_side(ng: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The geometric normal flipped onto the side that `direction` leaves towards."""
    s = np.sign(np.einsum("ij,ij->i", ng, direction))
    return ng * np.where(s == 0, 1.0, s)[:, None]
