"""Inverting a tabulated CDF, the one step that every tabulated light sample takes: an
environment map's rows and columns (world_light.py) and a mesh light's triangles by area ×
radiance (light.py); the NumPy forms are in core/scene (world_light.py, emitters.py)."""
import numpy as np

from . import helper


@helper
def pick_from_cdf(cdf, u):
    """The first entry of the CDF that exceeds u (np.searchsorted side="right"), and u
    stretched back to [0, 1) within it."""
    lo, hi = 0, len(cdf) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if cdf[mid] > u:
            hi = mid
        else:
            lo = mid + 1
    low = cdf[lo - 1] if lo > 0 else 0.0
    width = cdf[lo] - low
    v = (u - low) / width if width > 0 else 0.0
    return lo, min(max(v, 0.0), np.nextafter(1.0, 0.0))
