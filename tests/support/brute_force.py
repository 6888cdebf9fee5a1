"""A brute-force NumPy ray–triangle intersector: the reference Embree is tested against.

Möller–Trumbore in float64 over every (ray, triangle) pair, in blocks so memory stays small.
Slow by design; never used for rendering.
"""
from __future__ import annotations

import numpy as np


def _edges(vertices, triangles):
    v0, v1, v2 = (np.asarray(vertices, np.float64)[np.asarray(triangles)[:, k]] for k in range(3))
    return v0, v1 - v0, v2 - v0


def _distances(o, d, v0, e1, e2):
    """(t, u, v), each (rays, triangles): t is inf where a ray misses a triangle."""
    dd = d[:, None, :]
    pvec = np.cross(dd, e2[None])
    det = np.einsum("rtk,tk->rt", pvec, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        tvec = o[:, None, :] - v0[None]
        u = np.einsum("rtk,rtk->rt", tvec, pvec) * inv
        qvec = np.cross(tvec, e1[None])
        v = np.einsum("rk,rtk->rt", d, qvec) * inv
        t = np.einsum("rtk,tk->rt", qvec, e2) * inv
    ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.where(ok, t, np.inf), u, v


def intersect_triangles(o, d, vertices, triangles, tmax=None, block: int = 256):
    """Return (t, prim, u, v) of the nearest hit per ray; prim = -1 and t = inf on a miss."""
    o = np.asarray(o, np.float64)
    d = np.asarray(d, np.float64)
    v0, e1, e2 = _edges(vertices, triangles)
    n = len(o)
    best_t = np.full(n, np.inf) if tmax is None else np.asarray(tmax, np.float64).copy()
    best_prim = np.full(n, -1, dtype=np.int64)
    best_u = np.zeros(n)
    best_v = np.zeros(n)
    for start in range(0, n, block):
        rows = slice(start, start + block)
        t, u, v = _distances(o[rows], d[rows], v0, e1, e2)
        j = np.argmin(t, axis=1)
        tj = t[np.arange(len(j)), j]
        closer = tj < best_t[rows]
        idx = np.arange(start, start + len(j))[closer]
        best_t[idx] = tj[closer]
        best_prim[idx] = j[closer]
        best_u[idx] = u[closer, j[closer]]
        best_v[idx] = v[closer, j[closer]]
    best_t[best_prim < 0] = np.inf
    return best_t, best_prim, best_u, best_v


def crossed_triangles(o, d, vertices, triangles, tmax) -> np.ndarray:
    """(rays, triangles) bool: every triangle each ray crosses before its tmax."""
    v0, e1, e2 = _edges(vertices, triangles)
    t, _, _ = _distances(np.asarray(o, np.float64), np.asarray(d, np.float64), v0, e1, e2)
    return t < np.asarray(tmax, np.float64)[:, None]
