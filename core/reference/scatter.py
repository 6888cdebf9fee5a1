"""What a hit sends on: the reflection and refraction rays of a bounce (the NumPy
reference of the spawn stage; core/kernels/spawn.py is the compiled one).

Mirrors reflect with their own reflectance, opaque dielectric layers (a Principled BSDF's
specular) with Fresnel at their IOR; clear materials split by Fresnel between a mirror ray
and a refracted ray, with η taken from the media on either side of the surface
(core/wavefront/media.py). A smooth lobe sends one ray, a rough one several through its GGX lobe
(core/reference/glossy.py). A branch whose throughput falls below the cutoff is not traced.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arrays import channel_max, rows
from ..optics import dot, reflect, refract, total_internal_reflection
from ..wavefront.media import Media
from ..wavefront.rays import Branch, RayBatch, RayKind, child_branch
from .glossy import (
    child_keys,
    lobe_counts,
    lobe_uniforms,
    sample_visible_normal,
    shadowing_over_masking,
)
from .microfacet import SMALLEST_COS, multiscatter_scale
from .shading import MaterialTable, ShadingPoints


@dataclass
class Dielectric:
    """What a batch of transmissive hits sends on."""
    reflect_w: np.ndarray    # (K,3) weight of the mirror ray
    refract_w: np.ndarray    # (K,3) weight of the refracted ray
    eta: np.ndarray          # (K,) n beyond / n here
    beyond: Media            # the media on the far side


@dataclass
class Lobe:
    """Per hit, what a reflection weighs at a microfacet normal m:
    constant + fresnel_w · F(wo·m, η); and the transmitted colour of clear materials."""
    constant: np.ndarray     # (K,3) mirror reflectance (metals)
    fresnel_w: np.ndarray    # (K,3) weight of reflections that follow Fresnel
    transmit: np.ndarray     # (K,3) transmission colour (0 where not refracting)
    eta: np.ndarray          # (K,) η across the surface
    alpha: np.ndarray        # (K,) GGX alpha; 0: smooth
    fss: np.ndarray          # (K,3) Multiscatter GGX's mean Fresnel; -1: single scatter


@dataclass
class Spawn:
    """The spawn stage's knobs."""
    max_depth: int
    cutoff: float
    refraction: bool
    fresnel: object          # optics.FRESNEL_MODELS entry
    glossy_samples: int = 16
    seed: int = 0


def spawn_rays(rays: RayBatch, sp: ShadingPoints, table: MaterialTable, geometry,
               knobs: Spawn) -> RayBatch | None:
    """The reflection rays, then the refraction rays, that the hits of `rays` send on."""
    m = sp.material
    deeper = rays.depth < knobs.max_depth
    lobe = Lobe(rows(table.reflect, m), rows(table.fresnel_reflect, m), np.zeros((len(m), 3)),
                table.ior[m] / rays.media.top_ior(table.ior), rows(table.alpha, m),
                rows(table.fss, m))
    cos_i = np.clip(dot(-rays.d, sp.ns), 0.0, 1.0)
    reflect_w = (lobe.constant + _layer_share(lobe, cos_i, knobs.fresnel)) * deeper[:, None]
    clear = np.flatnonzero(table.clear[m]) if knobs.refraction else np.zeros(0, np.int64)
    if len(clear):
        glass = dielectric(rays.take(clear), rows(sp.ns, clear), rows(sp.ng, clear), m[clear],
                           deeper[clear], table, knobs.fresnel)
        reflect_w[clear] += glass.reflect_w
        lobe.eta[clear] = glass.eta
        lobe.transmit[clear] = rows(table.transmit, m[clear])
        lobe.fresnel_w[clear] += lobe.transmit[clear]
    batches = []
    beta_r = rays.beta * reflect_w
    keep = np.flatnonzero(channel_max(beta_r) > knobs.cutoff)
    if len(keep):
        batches.append(_reflection_rays(rays, sp, keep, rows(beta_r, keep), geometry, lobe,
                                        knobs))
    if len(clear):
        beta_t = rows(rays.beta, clear) * glass.refract_w
        sub = np.flatnonzero(channel_max(beta_t) > knobs.cutoff)
        if len(sub):
            keep = clear[sub]
            batches.append(_refraction_rays(
                rays, sp, keep, rows(beta_t, sub), geometry, lobe, knobs,
                glass.beyond.take(sub), rays.depth[keep] + (glass.eta[sub] != 1.0)))
    batches = [b for b in batches if len(b)]
    return RayBatch.concat(batches) if batches else None


def _layer_share(lobe: Lobe, cos_m: np.ndarray, fresnel) -> np.ndarray:
    """fresnel_w · F(cos, η), computed only where a layer exists."""
    out = np.zeros_like(lobe.fresnel_w)
    layered = np.flatnonzero(channel_max(lobe.fresnel_w) > 0)
    if len(layered):
        out[layered] = rows(lobe.fresnel_w, layered) * fresnel(
            cos_m[layered], lobe.eta[layered])[:, None]
    return out


def dielectric(rays: RayBatch, ns, ng, m, deeper, table: MaterialTable,
               fresnel) -> Dielectric:
    """Fresnel split at transmissive hits: reflected and refracted weights, η, media."""
    kt = rows(table.transmit, m)
    n_here, n_beyond, beyond = rays.media.crossing(m, table.ior)
    eta = n_beyond / n_here
    cos_i = np.clip(dot(-rays.d, ns), 0.0, 1.0)
    F = np.where(trapped_by_the_flat_surface(rays.d, ns, ng, eta), 1.0, fresnel(cos_i, eta))
    # Between media of one index nothing bends or reflects: such a crossing is no
    # bounce (an IOR-1 object is invisible at any depth).
    free = eta == 1.0
    reflect_w = kt * (F * deeper)[:, None]
    refract_w = kt * ((1.0 - F) * (deeper | free))[:, None]
    refract_w[total_internal_reflection(cos_i, eta)] = 0.0
    return Dielectric(reflect_w, refract_w, eta, beyond)


def trapped_by_the_flat_surface(d, ns, ng, eta) -> np.ndarray:
    """Where refracting about the shading normal would leave on the wrong side of the
    geometric surface, and the geometric surface itself reflects totally.

    Near the inner silhouette of smooth-shaded glass the two normals differ most; the
    refracted ray then fell back to the geometric normal, and under total internal
    reflection that gives a ray along the surface, which carried the refracted weight
    into a neighbouring triangle or out to the sky: the dark and white specks on glass
    edges (issue 14). All of it is reflected instead.
    """
    wrong_side = dot(refract(d, ns, eta), ng) >= 0
    return wrong_side & total_internal_reflection(np.clip(-dot(d, ng), 0.0, 1.0), eta)


def _fan_out(keep: np.ndarray, counts: np.ndarray):
    """Each kept hit repeated `counts` times, with the sample number j of each copy."""
    at = np.repeat(np.arange(len(keep)), counts)
    starts = np.cumsum(counts) - counts
    return at, np.arange(len(at)) - starts[at]


def _lobe_samples(rays, sp, hit, j, counts, lobe, knobs):
    """Microfacet normals m of the rough copies, their child keys and wo·m."""
    key = child_keys(rays.key[hit], j)
    u1, u2 = lobe_uniforms(key, j, counts, rays.depth[hit], knobs.seed)
    wo, ns = -rows(rays.d, hit), rows(sp.ns, hit)
    m = sample_visible_normal(wo, ns, lobe.alpha[hit], u1, u2)
    return m, key, np.clip(dot(wo, m), 0.0, 1.0)


def _reflection_rays(rays, sp, keep, beta, geometry, lobe, knobs):
    counts = lobe_counts(beta, lobe.alpha[keep] > 0, knobs.glossy_samples)
    at, j = _fan_out(keep, counts)
    hit = keep[at]
    d, ns, ng = rows(rays.d, hit), rows(sp.ns, hit), rows(sp.ng, hit)
    r = reflect(d, ns)
    below = dot(r, ng) <= 0     # a shading normal may tilt the mirror ray under the surface
    if below.any():
        r[below] = reflect(d[below], ng[below])
    w, key = rows(beta, at), rays.key[hit].copy()
    kind = np.full(len(hit), RayKind.REFLECTION, np.int8)
    valid = np.ones(len(hit), bool)
    rough = np.flatnonzero(lobe.alpha[hit] > 0)
    if len(rough):
        h = hit[rough]
        m, key[rough], cos_m = _lobe_samples(rays, sp, h, j[rough], counts[at[rough]],
                                             lobe, knobs)
        r[rough] = reflect(d[rough], m)
        cos_o = dot(-d[rough], ns[rough])
        g = shadowing_over_masking(cos_o, dot(r[rough], ns[rough]), lobe.alpha[h])
        share = lobe.constant[h] + _layer_share(_rows(lobe, h), cos_m, knobs.fresnel)
        share *= multiscatter_scale(np.maximum(cos_o, SMALLEST_COS), lobe.alpha[h],
                                    lobe.fss[h])
        w[rough] = rows(rays.beta, h) * share * (g / counts[at[rough]])[:, None]
        kind[rough] = RayKind.GLOSSY
        valid[rough] = (dot(r[rough], ng[rough]) > 0) & (dot(r[rough], ns[rough]) > 0)
    ok = np.flatnonzero(valid)
    o = geometry.spawn(rows(sp.p, hit[ok]), rows(ng, ok), sp.object_id[hit[ok]])
    return RayBatch(o, rows(r, ok), np.full(len(ok), np.inf), rows(w, ok), rays.sample[hit[ok]],
                    key[ok], rays.depth[hit[ok]] + 1,
                    child_branch(rays.branch[hit[ok]], Branch.REFLECTION), kind[ok],
                    rays.media.take(hit[ok]))


def _refraction_rays(rays, sp, keep, beta, geometry, lobe, knobs, media, depth):
    eta_k = lobe.eta[keep]
    counts = lobe_counts(beta, (lobe.alpha[keep] > 0) & (eta_k != 1.0), knobs.glossy_samples)
    at, j = _fan_out(keep, counts)
    hit, eta = keep[at], eta_k[at]
    d, ns, ng = rows(rays.d, hit), rows(sp.ns, hit), rows(sp.ng, hit)
    t = refract(d, ns, eta)
    above = dot(t, ng) >= 0     # must cross the geometric surface
    if above.any():
        t[above] = refract(d[above], ng[above], eta[above])
    w, key = rows(beta, at), rays.key[hit].copy()
    kind = np.full(len(hit), RayKind.REFRACTION, np.int8)
    valid = np.ones(len(hit), bool)
    rough = np.flatnonzero((lobe.alpha[hit] > 0) & (eta != 1.0))
    if len(rough):
        h = hit[rough]
        m, key[rough], cos_m = _lobe_samples(rays, sp, h, j[rough], counts[at[rough]],
                                             lobe, knobs)
        e = eta[rough]
        t[rough] = refract(d[rough], m, e)
        F = knobs.fresnel(cos_m, e)
        g = shadowing_over_masking(dot(-d[rough], ns[rough]), dot(t[rough], ns[rough]),
                                   lobe.alpha[h])
        w[rough] = rows(rays.beta, h) * lobe.transmit[h] * ((1.0 - F) * g
                                                            / counts[at[rough]])[:, None]
        kind[rough] = RayKind.GLOSSY
        valid[rough] = ((dot(t[rough], ng[rough]) < 0) & (dot(t[rough], ns[rough]) < 0)
                        & ~total_internal_reflection(cos_m, e))
    ok = np.flatnonzero(valid)
    o = geometry.spawn(rows(sp.p, hit[ok]), -rows(ng, ok), sp.object_id[hit[ok]])
    return RayBatch(o, rows(t, ok), np.full(len(ok), np.inf), rows(w, ok), rays.sample[hit[ok]],
                    key[ok], depth[at[ok]], child_branch(rays.branch[hit[ok]], Branch.REFRACTION),
                    kind[ok], media.take(at[ok]))


def _rows(lobe: Lobe, idx) -> Lobe:
    return Lobe(rows(lobe.constant, idx), rows(lobe.fresnel_w, idx), rows(lobe.transmit, idx),
                lobe.eta[idx], lobe.alpha[idx], rows(lobe.fss, idx))
