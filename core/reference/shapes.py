"""Analytic ray–sphere and ray–plane intersection on batches (the seed's section 4).

Each function takes origins o (N,3), unit directions d (N,3) and the far limit tmax (N,),
and returns the nearest t in (0, tmax) per ray, inf where there is none.
"""
from __future__ import annotations

import math

import numpy as np

from ..optics import dot


def sphere_t(o, d, center, radius: float, tmax) -> np.ndarray:
    """Nearest hit with a sphere, from the numerically stable quadratic.

    The discriminant is r² − |f|² with f the ray's closest approach to the centre (Ray
    Tracing Gems ch. 7), which keeps precision when the sphere is small or far away; the
    two roots are q and c/q so that neither is the difference of near-equal numbers.
    """
    oc = o - center
    b = dot(oc, d)
    f = oc - b[:, None] * d
    disc = radius * radius - dot(f, f)
    t = np.full(len(o), np.inf)
    idx = np.flatnonzero(disc >= 0)       # most rays pass by: solve only for the rest
    if not len(idx):
        return t
    b, disc, oc = b[idx], disc[idx], oc[idx]
    c = dot(oc, oc) - radius * radius
    q = -b - np.where(b >= 0, 1.0, -1.0) * np.sqrt(disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_a = np.where(q != 0, c / q, 0.0)
    t_near = np.minimum(t_a, q)
    t_far = np.maximum(t_a, q)
    hit_t = np.where(t_near > 0, t_near, t_far)
    ok = (hit_t > 0) & (hit_t < tmax[idx])
    t[idx[ok]] = hit_t[ok]
    return t


def plane_t(o, d, point, normal, tmax) -> np.ndarray:
    denom = d @ normal
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = ((point - o) @ normal) / denom      # inf or NaN where parallel: not kept
    ok = (denom != 0) & (t > 0) & (t < tmax)
    return np.where(ok, t, np.inf)


def sphere_uv(local: np.ndarray) -> np.ndarray:
    """Longitude/latitude texture coordinates of unit vectors from the centre."""
    u = 0.5 + np.arctan2(local[:, 1], local[:, 0]) / (2 * math.pi)
    v = 0.5 + np.arcsin(np.clip(local[:, 2], -1, 1)) / math.pi
    return np.stack([u, v], axis=1)


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tangent axes of a plane; for +Z they are +X and +Y, so uv = world xy on a floor."""
    # The helper must not be (nearly) parallel to the normal, or the axes come out NaN.
    helper = np.array([0.0, 1.0, 0.0]) if abs(normal[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
    tangent_v = helper - (helper @ normal) * normal
    tangent_v /= np.linalg.norm(tangent_v)
    tangent_u = np.cross(tangent_v, normal)
    return tangent_u, tangent_v
