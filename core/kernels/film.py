"""Per-sample radiance and ray counts, and the adaptive disagreement test (core/samples.py
compiled)."""
import numpy as np

from . import kernel


@kernel
def add_radiance(L, n, sample, branch, value):
    """L[(branch·n + sample)] += value, row by row: samples repeat within a batch."""
    for i in range(len(sample)):
        row = branch[i] * n + sample[i]
        for k in range(3):
            L[row, k] += value[i, k]


@kernel
def add_world(L, n, sample, branch, beta, found, world):
    """Escaped rays add the world colour times their throughput."""
    for i in range(len(sample)):
        if not found[i]:
            row = branch[i] * n + sample[i]
            for k in range(3):
                L[row, k] += beta[i, k] * world[k]


@kernel
def count_rays(rays, sample):
    for i in range(len(sample)):
        rays[sample[i]] += 1.0


@kernel
def disagreement(L, identity, n, spp, threshold):
    """Pixels whose samples differ by more than threshold in a channel (clipped to [0, 1])
    or saw different objects."""
    pixels = n // spp
    out = np.zeros(pixels, np.bool_)
    for px in range(pixels):
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        first = identity[px * spp]
        for j in range(spp):
            s = px * spp + j
            if identity[s] != first:
                out[px] = True
            for k in range(3):
                v = L[s, k] + L[n + s, k] + L[2 * n + s, k]
                v = min(max(v, 0.0), 1.0)
                lo[k] = min(lo[k], v)
                hi[k] = max(hi[k], v)
        for k in range(3):
            if hi[k] - lo[k] > threshold:
                out[px] = True
    return out
