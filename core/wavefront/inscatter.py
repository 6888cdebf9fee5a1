"""Single scattering of lamps along ray segments in a scattering medium, as POV-Ray's
media do: `volume_steps` stratified distances on each segment, and at each a shadow ray
per light, weighted by the Henyey–Greenstein phase and the medium's transmittance.

    L_s ≈ 1/N · Σ_k exp(−σt (s_k − a)) · σs · p(ω_light · ω_ray) · E_k · V_k / pdf(s_k)

E_k is what the light sample delivers at s_k (core/scene/lights.py `incident`); the
visibility V_k, with the media the shadow ray crosses, is the shadow stage's. The s_k
are stratified in the equiangular distribution towards a light's position (_distances),
uniform for the sun and mesh lights. Extended
lights (area, soft point, mesh) take the steps as the strata of their samples: one sample
per step, stratified over the light's surface across the N steps.
"""
from __future__ import annotations

import numpy as np

from ..arrays import channel_max, rows
from ..sampling import grid_shape, uniform
from ..scene.emitters import MeshLight, mesh_shadow_end
from .rays import ShadowBatch
from .volume import henyey_greenstein

_DIM_BASE = 1 << 28     # above every light_dimension a scene can reach


def volume_dimension(generation: int, light: int, step: int, axis: int) -> int:
    """A random-number dimension of its own for each (bounce, light, step, axis)."""
    return _DIM_BASE + ((generation * 64 + light % 64) * 1024 + step % 1024) * 3 + axis


def inscatter_shadows(rays, idx, a, b, medium, media, light, li, generation, steps, seed,
                      geometry) -> ShadowBatch:
    """The shadow rays of light `li` from `steps` distances on the segments [a, b] of
    rays `idx`, each carrying what it adds if it gets through, and its media stack."""
    n = len(idx)
    step = np.repeat(np.arange(steps), n)
    src = np.tile(idx, steps)
    key = rows(rays.key, src)
    aa, bb = np.tile(a, steps), np.tile(b, steps)
    jitter = (step + _uniforms(key, generation, li, step, 0, seed)) / steps
    o, d = rows(rays.o, src), rows(rays.d, src)
    s, length = _distances(o, d, aa, bb, jitter, light)
    p = o + s[:, None] * d
    cols, lines = grid_shape(steps)
    u1 = (step % cols + _uniforms(key, generation, li, step, 1, seed)) / cols
    u2 = (step // cols + _uniforms(key, generation, li, step, 2, seed)) / lines
    wi, dist, E = light.incident(p, u1, u2)
    m = np.tile(medium, steps)
    phase = henyey_greenstein(np.einsum("ij,ij->i", wi, d), media.g[m])
    weight = length / steps * phase
    attenuation = np.exp(-media.sigma_t[m] * (s - aa)[:, None])
    L = rows(rays.beta, src) * attenuation * media.sigma_s[m] * E * weight[:, None]
    lit = np.flatnonzero(channel_max(L) > 0)
    origins = np.ascontiguousarray(rows(p, lit))
    tmax = geometry.shadow_end(dist[lit])
    if isinstance(light, MeshLight):
        tmax = mesh_shadow_end(tmax, origins, origins)
    at = src[lit]
    return ShadowBatch(origins, np.ascontiguousarray(rows(wi, lit)), tmax, rows(L, lit),
                       rays.sample[at], rays.branch[at], rays.media.stack[at])


def _distances(o, d, a, b, u, light) -> tuple[np.ndarray, np.ndarray]:
    """Distances on [a, b] for the stratified numbers u, and 1/pdf of each. Towards a
    light with a position, equiangular (Kulla & Fajardo 2012): uniform in the angle seen
    from the light, which follows its 1/r² peak, and so the beam of a spot near its lamp
    is not a scatter of fireflies; uniform in distance for the sun and mesh lights."""
    position = getattr(light, "position", None)
    if position is None or isinstance(light, MeshLight):
        return a + u * (b - a), b - a
    delta = np.einsum("ij,ij->i", position - o, d)         # closest approach along the ray
    D = np.linalg.norm(position - o - delta[:, None] * d, axis=1)
    near = D <= 1e-9 * np.maximum(b - a, 1e-300)          # the ray meets the lamp: uniform
    D = np.where(near, 1.0, D)
    lo, hi = np.arctan2(a - delta, D), np.arctan2(b - delta, D)
    s = delta + D * np.tan(lo + u * (hi - lo))
    s = np.clip(s, a, b)
    inv_pdf = (hi - lo) * (D * D + (s - delta) ** 2) / D
    return np.where(near, a + u * (b - a), s), np.where(near, b - a, inv_pdf)


def _uniforms(key, generation, li, step, axis, seed) -> np.ndarray:
    """One uniform per shadow ray, in the dimension of its step."""
    out = np.empty(len(key))
    for k in np.unique(step):
        sel = step == k
        out[sel] = uniform(key[sel], volume_dimension(generation, li, int(k), axis), seed)
    return out
