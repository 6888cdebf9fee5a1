"""Escaped rays that see a Nishita sun disc (core/scene/sun_disc.py compiled)."""
import math

from . import kernel

GLOSSY = 4          # core.wavefront.rays.RayKind.GLOSSY: a rough lobe's rays do not see it
LIMB_DARKENING = 0.6


@kernel
def add_sun_disc(L, n, sample, branch, beta, found, kind, d, direction, size, elevation,
                 bottom, top):
    """Escaped rays (found False) other than a rough lobe's add the disc's radiance from
    their direction times throughput."""
    half = size / 2
    if elevation + half <= 0:
        return
    cut = elevation - half <= 0          # the horizon cuts the disc
    for i in range(len(sample)):
        if found[i] or kind[i] == GLOSSY or d[i, 2] < 0:
            continue
        c = d[i, 0] * direction[0] + d[i, 1] * direction[1] + d[i, 2] * direction[2]
        angle = math.acos(min(max(c, -1.0), 1.0))
        if not angle < half:
            continue
        up = math.pi / 2 - math.acos(min(max(d[i, 2], -1.0), 1.0))
        y = up / (elevation + half) if cut else (up - elevation) / size + 0.5
        ratio = min(angle / half, 1.0)
        limb = 1 - LIMB_DARKENING * (1 - math.sqrt(1 - ratio * ratio))
        row = branch[i] * n + sample[i]
        for k in range(3):
            rgb = max(bottom[k] + y * (top[k] - bottom[k]), 0.0)
            L[row, k] += beta[i, k] * rgb * limb
