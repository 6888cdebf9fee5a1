"""Lights seen by rays (core/wavefront/seen_lights.py compiled): the radiance each camera,
reflection or refraction ray picks up from area lights and point or spot spheres nearer than its hit."""
import math

import numpy as np

from ..wavefront.rays import RayKind
from . import helper, kernel
from .light import (
    AREA,
    AXIS_U,
    AXIS_V,
    BLEND,
    COS_HALF,
    DIR,
    DISK,
    POS,
    RADIUS,
    SIZE_X,
    SIZE_Y,
    SPOT,
    TYPE,
)

CAMERA = int(RayKind.CAMERA)


@helper
def _area_t(L, ox, oy, oz, dx, dy, dz):
    facing = dx * L[DIR] + dy * L[DIR + 1] + dz * L[DIR + 2]
    if not facing < 0:
        return np.inf
    t = ((L[POS] - ox) * L[DIR] + (L[POS + 1] - oy) * L[DIR + 1]
         + (L[POS + 2] - oz) * L[DIR + 2]) / facing
    if not t > 0:
        return np.inf
    qx, qy, qz = ox + t * dx - L[POS], oy + t * dy - L[POS + 1], oz + t * dz - L[POS + 2]
    x = 2.0 * (qx * L[AXIS_U] + qy * L[AXIS_U + 1] + qz * L[AXIS_U + 2]) / L[SIZE_X]
    y = 2.0 * (qx * L[AXIS_V] + qy * L[AXIS_V + 1] + qz * L[AXIS_V + 2]) / L[SIZE_Y]
    inside = x * x + y * y <= 1.0 if L[DISK] else (abs(x) <= 1.0 and abs(y) <= 1.0)
    return t if inside else np.inf


@helper
def _sphere_t(L, ox, oy, oz, dx, dy, dz):
    cx, cy, cz = ox - L[POS], oy - L[POS + 1], oz - L[POS + 2]
    b = cx * dx + cy * dy + cz * dz
    disc = b * b - (cx * cx + cy * cy + cz * cz - L[RADIUS] * L[RADIUS])
    if not disc >= 0:
        return np.inf
    root = math.sqrt(disc)
    t = -b - root if -b - root > 0 else -b + root
    return t if t > 0 else np.inf


@helper
def _cone(L, dx, dy, dz):
    """A spot's mask towards the viewer, -d (SpotLight.attenuation)."""
    if L[TYPE] != SPOT:
        return 1.0
    cos_a = -(dx * L[DIR] + dy * L[DIR + 1] + dz * L[DIR + 2])
    cos_half = L[COS_HALF]
    if L[BLEND] == 0:
        return 1.0 if cos_a > cos_half else 0.0
    x = min(max((cos_a - cos_half) / (L[BLEND] * (1 - cos_half)), 0.0), 1.0)
    return x * x * (3 - 2 * x)


@kernel
def seen_radiance(params, switches, radiance, o, d, tmax, kind, depth, hit_t, out):
    """Add (in place) to out[i] the radiance of every light ray i sees before hit_t[i];
    switches[l, kind] says whether light l is visible to rays of that kind (a ray at
    depth 0 counts as a camera ray: seen_lights.visibility_kind)."""
    for i in range(len(o)):
        ox, oy, oz, dx, dy, dz = o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2]
        obeys = CAMERA if depth[i] == 0 else kind[i]
        if obeys >= switches.shape[1]:
            continue     # a kind no switch names (a rough lobe's ray) sees no light
        for li in range(len(params)):
            if not switches[li, obeys]:
                continue
            L = params[li]
            if L[TYPE] == AREA:
                t, scale = _area_t(L, ox, oy, oz, dx, dy, dz), 1.0
            else:
                t, scale = _sphere_t(L, ox, oy, oz, dx, dy, dz), _cone(L, dx, dy, dz)
            if t < hit_t[i] and t < tmax[i]:
                for k in range(3):
                    out[i, k] += scale * radiance[li, k]
