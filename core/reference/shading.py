"""Local lighting at shading points (the seed's section 5, in Cycles' light units): the
NumPy reference of the direct-light stage (core/kernels/light.py is the compiled one).

L = emission + ambient·world + Σ_lights (ρ/π + f_ggx + k_s·(n+8)/(8π)·(N·H)^n) · E · cosθ · vis

f_ggx is the rough reflection's own GGX lobe (core/reference/microfacet.py), which glossy
rays sample but cannot aim at a light: a light is seen in a rough surface through it. The
last term is the seed's normalised Blinn-Phong highlight, for hand-written scenes that set
`specular`. Direct light does not trace: each lit light sample becomes a shadow ray
carrying the radiance it adds if nothing blocks it (core/wavefront/rays.py ShadowBatch).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arrays import channel_max, rows
from ..nodes import ShaderProgram
from ..optics import dot, normalize
from ..sampling import dimension_salt, light_dimension, sobol_light_samples, stratified, uniform
from ..scene.emitters import MeshLight, mesh_shadow_end
from ..scene.world_light import WorldLight
from ..wavefront.media import PASS_THROUGH, Media
from ..wavefront.rays import ShadowBatch
from .microfacet import highlight

INV_PI = 1.0 / math.pi


class MaterialTable:
    """The scene's materials as arrays indexed by material id."""

    def __init__(self, materials):
        stack = lambda name: np.array([getattr(m, name) for m in materials]).reshape(-1, 3)
        self.diffuse = stack("diffuse")
        self.specular = stack("specular")
        self.reflect = stack("reflect")
        self.transmit = stack("transmit")
        self.fresnel_reflect = stack("fresnel_reflect")
        self.alpha = np.array([m.roughness ** 2 for m in materials], dtype=np.float64)
        self.emission = stack("emission")
        self.ambient = np.array([m.ambient_albedo for m in materials]).reshape(-1, 3)
        self.ambient_is_albedo = np.array([m.ambient is None for m in materials], dtype=bool)
        self.shininess = np.array([m.shininess for m in materials], dtype=np.float64)
        # PASS_THROUGH for a boundary without a surface: it takes the index of the medium
        # around it (core/wavefront/media.py), so nothing bends or reflects there.
        self.ior = np.array([m.ior if m.surface else PASS_THROUGH for m in materials],
                            dtype=np.float64)
        self.clear = self.transmit.max(axis=1) > 0          # refracts (or lets light by)
        self.shiny = self.specular.max(axis=1) > 0          # has a Phong highlight
        self.rough = np.array([m.has_rough_highlight for m in materials], dtype=bool)
        # Multiscatter GGX's mean Fresnel F_ss per material, -1 for single scatter.
        self.fss = np.array([(-1.0,) * 3 if m.multiscatter is None else m.multiscatter
                             for m in materials], dtype=np.float64).reshape(-1, 3)
        self.textures = [(i, m.texture) for i, m in enumerate(materials) if m.texture is not None]
        self.perturbations = [(i, m.normal) for i, m in enumerate(materials)
                              if m.normal is not None]
        programs = [t for _, t in self.textures + self._normal_programs()
                    if isinstance(t, ShaderProgram)]
        self.reads_attribute = any(t.reads_attribute for t in programs)
        self.reads_object = any(t.reads_object for t in programs)
        self.vertex_colors = None       # filled by core/reference/attributes.py when read

    def _normal_programs(self):
        """(material, program) of every Normal Map colour and Bump height program."""
        found = []
        for i, perturbation in self.perturbations:
            program = getattr(perturbation, "color", getattr(perturbation, "height", None))
            if isinstance(program, ShaderProgram):
                found.append((i, program))
        return found

    def albedo(self, material: np.ndarray, uv: np.ndarray, p=None, n=None,
               attribute=None) -> np.ndarray:
        """The diffuse albedo at hits: the material's, or its texture's or shader
        program's (which may read the hit's position p, shading normal n and mesh colour
        attribute too)."""
        rho = rows(self.diffuse, material)
        for i, texture in self.textures:
            sel = material == i
            if not sel.any():
                continue
            if isinstance(texture, ShaderProgram):
                attr = None if attribute is None else attribute[sel]
                rho[sel] = np.maximum(texture.lookup_hits(uv[sel], p[sel], n[sel], attr), 0.0)
            else:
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
    object_id: np.ndarray   # which shape (mesh, sphere, plane) the point lies on
    uv: np.ndarray | None = None   # (K,2) texture coordinates (0 unless the geometry needs_uv)


def emitted(sp: ShadingPoints, table: MaterialTable, world_color: np.ndarray) -> np.ndarray:
    """What leaves each point without a light: emission, plus ambient times the world."""
    m = sp.material
    L = rows(table.emission, m)
    if np.any(world_color > 0):
        ambient = np.where(table.ambient_is_albedo[m][:, None], sp.albedo,
                           rows(table.ambient, m))
        L = L + ambient * world_color
    return L


def sample_counts(beta: np.ndarray, generation: int, area_samples: int,
                  has_extent: bool) -> np.ndarray:
    """Light samples per shading point: all for what the camera sees directly, fewer where
    a deeper ray's throughput is small (at least one); one for a point or sun light."""
    n = len(beta)
    if not has_extent:
        return np.ones(n, np.int64)
    if generation == 0:
        return np.full(n, area_samples, np.int64)
    scaled = np.ceil(area_samples * channel_max(beta)).astype(np.int64)
    return np.clip(scaled, 1, area_samples)


@dataclass
class RoughLobes:
    """What the GGX highlights of a batch need besides the material table: η across the
    surface at each point (as the glossy rays get it), the layer weight per material (a
    clear material's own Fresnel reflection joins it where refraction is on) and the
    Fresnel model."""
    eta: np.ndarray
    layer: np.ndarray
    fresnel: object


def rough_lobes(media: Media, material: np.ndarray, table: MaterialTable, refraction: bool,
                fresnel) -> RoughLobes:
    """η as core/reference/scatter.py spawn_rays computes it for the reflection lobe, at
    the points whose material has a rough lobe (1 elsewhere, where nothing reads it)."""
    eta = np.ones(len(material))
    rough = np.flatnonzero(table.rough[material])
    if len(rough):
        m, here = material[rough], media.take(rough)
        eta[rough] = table.ior[m] / here.top_ior(table.ior)
        if refraction:
            clear = np.flatnonzero(table.clear[m])
            if len(clear):
                n_here, n_beyond, _ = here.take(clear).crossing(m[clear], table.ior)
                eta[rough[clear]] = n_beyond / n_here
    layer = table.fresnel_reflect + table.transmit if refraction else table.fresnel_reflect
    return RoughLobes(eta, layer, fresnel)


def direct_light(sp: ShadingPoints, beta, sample, branch, key, table: MaterialTable, light,
                 li: int, highlights: bool, generation: int, area_samples: int, seed: int,
                 geometry, sampler: str = "sobol", lobes: RoughLobes | None = None,
                 picking: str = "tree", shares: bool = False) -> ShadowBatch:
    """The shadow rays of every lit sample of one light, with what each adds. `highlights`
    switches on the Phong highlight; `lobes`, the rough surfaces' GGX lobes; `picking`,
    how a mesh light chooses its triangles (RenderSettings.mesh_light_picking); `shares`
    asks for the highlights' share of each ray's light (ShadowBatch.glossy)."""
    counts = sample_counts(beta, generation, area_samples, light.has_extent)
    parts = []
    for count in np.unique(counts):
        sel = np.flatnonzero(counts == count)
        parts.append(_light_samples(sp, beta, sample, branch, key, table, light, li,
                                    (highlights, lobes), generation, (seed, sampler),
                                    geometry, sel, int(count), picking, shares))
    if not parts:
        return ShadowBatch(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)),
                           np.zeros(0, np.int64), np.zeros(0, np.int8),
                           glossy=np.zeros((0, 3)) if shares else None)
    return ShadowBatch.concat(parts)


def light_sample_points(keys, which, count, generation, li, seed, sampler):
    """Where in the unit square each light sample lies: Owen-scrambled Sobol points shared
    across the pixel's samples, or (the old way) a jittered grid per shading point."""
    dims = (light_dimension(generation, li, 0), light_dimension(generation, li, 1))
    if sampler == "sobol":
        return sobol_light_samples(keys, which, count, *(dimension_salt(d, seed) for d in dims))
    return stratified(which, count, uniform(keys, dims[0], seed), uniform(keys, dims[1], seed))


def _light_samples(sp, beta, sample, branch, key, table, light, li, lobes, generation,
                   seeding, geometry, sel, count, picking="tree", shares=False):
    """`count` stratified samples of the light at each of the points `sel`."""
    highlights, rough_lobes = lobes
    idx = np.tile(sel, count)
    which = np.repeat(np.arange(count), len(sel))
    p, ng, ns = rows(sp.p, idx), rows(sp.ng, idx), rows(sp.ns, idx)
    u1, u2 = light_sample_points(key[idx], which, count, generation, li, *seeding)
    if getattr(light, "needs_normal", False):     # the world: cosine-weighted about ns
        wi, dist, E = light.incident(p, u1, u2, ns)
    elif isinstance(light, MeshLight):            # by contribution towards ns, or power
        wi, dist, E = light.incident(p, u1, u2, ns, tree=picking == "tree", count=count)
    else:
        wi, dist, E = light.incident(p, u1, u2)
    cos = dot(ns, wi)
    albedo = rows(sp.albedo, idx)
    m = sp.material[idx]
    shiny = table.shiny[m] if highlights else np.zeros(len(m), bool)
    # Emissive triangles and the world are what the glossy rays meet, and add the emission
    # of: the mesh and world lights add no GGX highlight, which would count them twice.
    rough = (table.rough[m] if rough_lobes is not None
             and not isinstance(light, (MeshLight, WorldLight)) else np.zeros(len(m), bool))
    # No shadow ray where the light is behind the surface, outside a spot's cone (E = 0),
    # or the surface would not reflect it anyway (black diffuse and no highlight).
    responds = (channel_max(albedo) > 0) | shiny | rough
    lit = np.flatnonzero((cos > 0) & (dot(ng, wi) > 0) & (channel_max(E) > 0) & responds)
    brdf = rows(albedo, lit) * INV_PI
    lobe = np.flatnonzero(shiny[lit])      # no highlight work where specular is black
    if len(lobe):
        at = lit[lobe]
        brdf[lobe] += _blinn_phong(table, m[at], rows(ns, at), rows(wi, at),
                                   rows(sp.wo, idx[at]))
    glossy = np.flatnonzero(rough[lit])
    if len(glossy):
        at = lit[glossy]
        brdf[glossy] += _ggx(table, rough_lobes, m[at], idx[at], rows(ns, at), rows(wi, at),
                             rows(sp.wo, idx[at]))
    src = idx[lit]
    glossy = highlight_share(brdf, rows(albedo, lit) * INV_PI) if shares else None
    L = rows(beta, src) * (brdf * rows(E, lit) * cos[lit, None] / count)
    wi_lit = np.ascontiguousarray(rows(wi, lit))
    origins = geometry.spawn(rows(p, lit), rows(ng, lit), sp.object_id[src])
    tmax = geometry.shadow_end(dist[lit])
    if isinstance(light, MeshLight):
        tmax = mesh_shadow_end(tmax, origins, rows(p, lit))
    return ShadowBatch(origins, wi_lit, tmax, L, sample[src], branch[src], glossy=glossy)


def highlight_share(brdf: np.ndarray, diffuse: np.ndarray) -> np.ndarray:
    """Per channel, the share of the BRDF that is not the diffuse lobe (0 where it is 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(brdf > 0, (brdf - diffuse) / np.where(brdf > 0, brdf, 1.0), 0.0)


def _ggx(table, lobes: RoughLobes, m, point, ns, wi, wo):
    return highlight(ns, wi, wo, table.alpha[m], rows(table.reflect, m), rows(lobes.layer, m),
                     lobes.eta[point], rows(table.fss, m), lobes.fresnel)


def _blinn_phong(table, m, ns, wi, wo):
    ks = rows(table.specular, m)
    n = table.shininess[m]
    h = normalize(wi + wo)
    cos_h = np.clip(dot(ns, h), 0.0, 1.0)
    with np.errstate(under="ignore"):
        lobe = (n + 8.0) / (8.0 * math.pi) * cos_h ** n
    return ks * lobe[:, None]
