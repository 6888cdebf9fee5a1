"""What a hit sends on: the reflection and refraction rays of a bounce (the NumPy
reference of the spawn stage; core/kernels/spawn.py is the compiled one).

Mirrors reflect with their own reflectance; clear materials split by Fresnel between a
mirror ray and a refracted ray, with η taken from the media on either side of the surface
(core/media.py). A branch whose throughput falls below the cutoff is not traced.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import channel_max, rows
from .media import Media
from .optics import dot, reflect, refract, total_internal_reflection
from .rays import Branch, RayBatch, RayKind, child_branch
from .shading import MaterialTable, ShadingPoints


@dataclass
class Dielectric:
    """What a batch of transmissive hits sends on."""
    reflect_w: np.ndarray    # (K,3) weight of the mirror ray
    refract_w: np.ndarray    # (K,3) weight of the refracted ray
    eta: np.ndarray          # (K,) n beyond / n here
    beyond: Media            # the media on the far side


def spawn_rays(rays: RayBatch, sp: ShadingPoints, table: MaterialTable, geometry,
               max_depth: int, cutoff: float, refraction: bool, fresnel) -> RayBatch | None:
    """The reflection rays, then the refraction rays, that the hits of `rays` send on."""
    m = sp.material
    deeper = rays.depth < max_depth
    reflect_w = rows(table.reflect, m) * deeper[:, None]
    clear = np.flatnonzero(table.clear[m]) if refraction else np.zeros(0, np.int64)
    if len(clear):
        glass = dielectric(rays.take(clear), rows(sp.ns, clear), m[clear], deeper[clear],
                           table, fresnel)
        reflect_w[clear] += glass.reflect_w
    batches = []
    beta_r = rays.beta * reflect_w
    keep = np.flatnonzero(channel_max(beta_r) > cutoff)
    if len(keep):
        batches.append(_reflection_rays(rays, sp, keep, rows(beta_r, keep), geometry))
    if len(clear):
        beta_t = rows(rays.beta, clear) * glass.refract_w
        sub = np.flatnonzero(channel_max(beta_t) > cutoff)
        if len(sub):
            keep = clear[sub]
            batches.append(_refraction_rays(
                rays, sp, keep, rows(beta_t, sub), glass.eta[sub], geometry,
                glass.beyond.take(sub), rays.depth[keep] + (glass.eta[sub] != 1.0)))
    return RayBatch.concat(batches) if batches else None


def dielectric(rays: RayBatch, ns, m, deeper, table: MaterialTable, fresnel) -> Dielectric:
    """Fresnel split at transmissive hits: reflected and refracted weights, η, media."""
    kt = rows(table.transmit, m)
    n_here, n_beyond, beyond = rays.media.crossing(m, table.ior)
    eta = n_beyond / n_here
    cos_i = np.clip(dot(-rays.d, ns), 0.0, 1.0)
    F = fresnel(cos_i, eta)
    # Between media of one index nothing bends or reflects: such a crossing is no
    # bounce (an IOR-1 object is invisible at any depth).
    free = eta == 1.0
    reflect_w = kt * (F * deeper)[:, None]
    refract_w = kt * ((1.0 - F) * (deeper | free))[:, None]
    refract_w[total_internal_reflection(cos_i, eta)] = 0.0
    return Dielectric(reflect_w, refract_w, eta, beyond)


def _reflection_rays(rays, sp, keep, beta, geometry):
    d, ns, ng = rows(rays.d, keep), rows(sp.ns, keep), rows(sp.ng, keep)
    r = reflect(d, ns)
    below = dot(r, ng) <= 0     # a shading normal may tilt the mirror ray under the surface
    if below.any():
        r[below] = reflect(d[below], ng[below])
    o = geometry.spawn(rows(sp.p, keep), ng, sp.object_id[keep])
    n = len(keep)
    return RayBatch(o, r, np.full(n, np.inf), beta, rays.sample[keep], rays.key[keep],
                    rays.depth[keep] + 1, child_branch(rays.branch[keep], Branch.REFLECTION),
                    np.full(n, RayKind.REFLECTION, np.int8), rays.media.take(keep))


def _refraction_rays(rays, sp, keep, beta, eta, geometry, media, depth):
    d, ns, ng = rows(rays.d, keep), rows(sp.ns, keep), rows(sp.ng, keep)
    t = refract(d, ns, eta)
    above = dot(t, ng) >= 0     # must cross the geometric surface
    if above.any():
        t[above] = refract(d[above], ng[above], eta[above])
    o = geometry.spawn(rows(sp.p, keep), -ng, sp.object_id[keep])
    n = len(keep)
    return RayBatch(o, t, np.full(n, np.inf), beta, rays.sample[keep], rays.key[keep],
                    depth, child_branch(rays.branch[keep], Branch.REFRACTION),
                    np.full(n, RayKind.REFRACTION, np.int8), media)
