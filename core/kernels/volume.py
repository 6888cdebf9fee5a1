"""Media along shadow rays inside the transmittance kernel (core/kernels/trace.py): the
compiled spelling of core/wavefront/volume.py's medium_of, box_interval and transmittance,
one ray at a time."""
import numpy as np

from ..wavefront.media import EMPTY
from . import helper


@helper
def medium_of(stack, i, world):
    """Ray i's medium: its innermost material, or the World's (row `world`)."""
    depth = 0
    for k in range(stack.shape[1]):
        depth += stack[i, k] != EMPTY
    return np.int64(stack[i, depth - 1]) if depth > 0 else np.int64(world)


@helper
def box_length(o, d, j, t_end, box):
    """Length of the part of o[j] + [0, t_end]·d[j] inside the box (2, 3)."""
    a, b = 0.0, t_end
    for k in range(3):
        if d[j, k] != 0.0:
            t0 = (box[0, k] - o[j, k]) / d[j, k]
            t1 = (box[1, k] - o[j, k]) / d[j, k]
            a = max(a, min(t0, t1))
            b = min(b, max(t0, t1))
        elif o[j, k] < box[0, k] or o[j, k] > box[1, k]:
            return 0.0
    return max(b - a, 0.0)


@helper
def attenuate(T, i, sigma_t, m, length):
    """T[i] times exp(−σt·length) of medium m."""
    for c in range(3):
        T[i, c] *= np.exp(-sigma_t[m, c] * length)
