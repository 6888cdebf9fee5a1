"""Local lighting at shading points (the seed's section 5, in Cycles' light units).

L = emission + ambient·world + Σ_lights (ρ/π + k_s·(n+8)/(8π)·(N·H)^n) · E · cosθ · visibility

The highlight is a normalised Blinn-Phong lobe, so that it neither adds nor loses energy as
the shininess changes. Visibility comes from one batched shadow query per light.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .accel import Geometry
from .arrays import channel_max, rows
from .optics import dot, normalize
from .plan import EffectPlan
from .sampling import light_dimension, stratified, uniform
from .stats import Counters

INV_PI = 1.0 / math.pi


class MaterialTable:
    """The scene's materials as arrays indexed by material id."""

    def __init__(self, materials):
        stack = lambda name: np.array([getattr(m, name) for m in materials]).reshape(-1, 3)
        self.diffuse = stack("diffuse")
        self.specular = stack("specular")
        self.reflect = stack("reflect")
        self.transmit = stack("transmit")
        self.emission = stack("emission")
        self.ambient = np.array([m.ambient_albedo for m in materials]).reshape(-1, 3)
        self.ambient_is_albedo = np.array([m.ambient is None for m in materials], dtype=bool)
        self.shininess = np.array([m.shininess for m in materials], dtype=np.float64)
        self.ior = np.array([m.ior for m in materials], dtype=np.float64)
        self.clear = self.transmit.max(axis=1) > 0          # refracts (or lets light by)
        self.shiny = self.specular.max(axis=1) > 0          # has a highlight
        # Clear materials of IOR 1 bend nothing: shadow rays pass through them, tinted.
        see_through = self.clear & (self.ior == 1.0)
        self.shadow_transmit = np.where(see_through[:, None], self.transmit, 0.0)
        self.textures = [(i, m.texture) for i, m in enumerate(materials) if m.texture is not None]

    def albedo(self, material: np.ndarray, uv: np.ndarray) -> np.ndarray:
        rho = rows(self.diffuse, material)
        for i, texture in self.textures:
            sel = material == i
            if sel.any():
                rho[sel] = texture.lookup(uv[sel])
        return rho


@dataclass
class ShadingPoints:
    p: np.ndarray        # (K,3) positions
    ng: np.ndarray       # geometric normals, on the side the ray came from
    ns: np.ndarray       # shading normals, same side
    wo: np.ndarray       # unit vectors towards the viewer
    material: np.ndarray
    albedo: np.ndarray
    keys: np.ndarray     # sample keys for random numbers


def local_light(sp: ShadingPoints, table: MaterialTable, lights, world_color, plan: EffectPlan,
                geometry: Geometry, area_samples: int, depth: int, seed: int,
                counters: Counters):
    """Radiance leaving each shading point towards the viewer, and the shadow rays each
    point traced for it."""
    m = sp.material
    if np.any(world_color > 0):
        ambient = np.where(table.ambient_is_albedo[m][:, None], sp.albedo,
                           rows(table.ambient, m))
        L = rows(table.emission, m) + ambient * world_color
    else:
        L = rows(table.emission, m)
    shadow_rays = np.zeros(len(m))
    for li in plan.lit_lights:
        contrib, rays = _one_light(sp, table, lights[li], li, li in plan.shadow_lights,
                                   plan.highlights, plan.transparent_shadows, geometry,
                                   area_samples, depth, seed, counters)
        L += contrib
        shadow_rays += rays
    return L, shadow_rays


def _one_light(sp, table, light, li, shadows, highlights, transparent_shadows, geometry,
               area_samples, depth, seed, counters):
    k = len(sp.p)
    count = area_samples if light.has_extent else 1
    tile = (lambda a: np.tile(a, (count,) + (1,) * (a.ndim - 1))) if count > 1 else (lambda a: a)
    p, ng, ns = tile(sp.p), tile(sp.ng), tile(sp.ns)
    keys = np.tile(sp.keys, count)
    which = np.repeat(np.arange(count), k)
    u1, u2 = stratified(which, count, uniform(keys, light_dimension(depth, li, 0), seed),
                        uniform(keys, light_dimension(depth, li, 1), seed))
    wi, dist, E = light.incident(p, u1, u2)
    cos = dot(ns, wi)
    # No shadow ray where the light is behind the surface, outside a spot's cone (E = 0),
    # or the surface would not reflect it anyway (black diffuse and no highlight).
    albedo = tile(sp.albedo)
    m = tile(sp.material)
    shiny = table.shiny[m] if highlights else np.zeros(len(m), bool)
    responds = (channel_max(albedo) > 0) | shiny
    lit = (cos > 0) & (dot(ng, wi) > 0) & (channel_max(E) > 0) & responds
    tint = None      # (K,3) shadow transmittance, only where clear objects can tint light
    if shadows:
        sel = np.flatnonzero(lit)
        with counters.timed("shadow"):
            wi_sel = rows(wi, sel)
            origin = geometry.spawn(rows(p, sel), rows(ng, sel))
            end = geometry.shadow_end(dist[sel])
            blocked = np.flatnonzero(geometry.occluded(origin, wi_sel, end))
            lit[sel[blocked]] = False
            if transparent_shadows and len(blocked):
                tint = lit[:, None].astype(np.float64).repeat(3, axis=1)
                tint[sel[blocked]] = geometry.transmittance(
                    rows(origin, blocked), rows(wi_sel, blocked), end[blocked],
                    table.shadow_transmit)
        counters.rays["shadow"] += len(sel)
        traced = np.bincount(sel % k, minlength=k)
    else:
        traced = np.zeros(k)
    brdf = albedo * INV_PI
    lobe = np.flatnonzero(lit & shiny)      # no highlight work where specular is black
    if len(lobe):
        brdf[lobe] += _blinn_phong(table, m[lobe], rows(ns, lobe), rows(wi, lobe),
                                   rows(tile(sp.wo), lobe))
    if tint is None:
        contrib = np.where(lit[:, None], brdf * E * cos[:, None], 0.0)
    else:
        contrib = brdf * E * cos[:, None] * tint
    if count > 1:
        contrib = contrib.reshape(count, k, 3).sum(axis=0) / count
    return contrib, traced


def _blinn_phong(table, m, ns, wi, wo):
    ks = rows(table.specular, m)
    n = table.shininess[m]
    h = normalize(wi + wo)
    cos_h = np.clip(dot(ns, h), 0.0, 1.0)
    with np.errstate(under="ignore"):
        lobe = (n + 8.0) / (8.0 * math.pi) * cos_h ** n
    return ks * lobe[:, None]
