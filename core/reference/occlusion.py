"""Cycles' Ambient Occlusion pass: one ray per camera sample from its first hit, in a
cosine-distributed direction about the shading normal, that counts 1 when nothing lies
within the world's AO distance (World → Ambient Occlusion → Distance; Cycles'
ao_bounces_distance) and 0 when something does; the pixel's pass is the mean over its
samples, the same in R, G and B, 0 on the sky.

Both back ends share this code and its random numbers (from the sample keys), and trace
the rays with their own geometry's occlusion test: any surface blocks them (Cycles lets
Transparent BSDF surfaces through, weighted by their transparency; Whitted does not).
A direction below the geometric surface, possible where the shading normal bends away
from it, counts as occluded.
"""
from __future__ import annotations

import numpy as np

from ..sampling import uniform

DIM_AO = 1 << 29        # above the volume steps' dimensions (core/wavefront/inscatter.py)


def cosine_directions(n: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """(K,3) directions about unit normals n with density cos θ / π (Malley's method)."""
    r, phi = np.sqrt(u1), 2.0 * np.pi * u2
    x, y, z = r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(1.0 - u1, 0.0))
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t = np.cross(helper, n)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    b = np.cross(n, t)
    return x[:, None] * t + y[:, None] * b + z[:, None] * n


def unoccluded(geometry, p, ng, ns, object_id, keys, distance: float, seed: int) -> np.ndarray:
    """(K,) 1.0 where the AO ray of each point reaches `distance` unblocked, else 0.0."""
    if not len(p) or distance <= 0:
        return np.zeros(len(p))
    d = cosine_directions(ns, uniform(keys, DIM_AO, seed), uniform(keys, DIM_AO + 1, seed))
    above = np.einsum("ij,ij->i", d, ng) > 0
    origins = geometry.spawn(p, ng, object_id)
    blocked = geometry.occluded(np.ascontiguousarray(origins), np.ascontiguousarray(d),
                                np.full(len(p), float(distance)))
    return (above & ~blocked).astype(np.float64)
