"""Emissive meshes as lights: every triangle whose material emits is part of one MeshLight.

Cycles' units: an Emission shader of colour C and strength S leaves radiance L = C·S from
both sides of the surface (measured with the bpy wheel's Cycles: a flipped emissive plane
lights a diffuse floor the same). A light sample picks a triangle with probability
proportional to area × radiance (a CDF over the triangles), or, by default, by its estimated
contribution at the shading point (a light tree, core/scene/light_tree.py), then a uniform
point on it, so E = L · cos_light / d² / pdf_area. The mesh light is derived from the scene's materials,
not stored: the scene file carries it as emissive materials on meshes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .instances import instance_triangle_materials, prototypes
from .light_tree import LightTree, build_light_tree, worth_a_walk
from .light_tree import pick as tree_pick
from .lights import _safe_normalize
from .world_light import WorldLight

# A shadow ray towards a point light ends just short of it, but an emissive triangle is
# geometry too: the ray must stop before it, by more than its origin's offset off the
# shading surface (which moves it towards the light) and a relative margin for float32.
MESH_SHADOW_MARGIN = 1.0 - 1e-3


def mesh_shadow_end(tmax: np.ndarray, origins: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Shadow-ray ends `tmax` pulled back off the emitter (see MESH_SHADOW_MARGIN)."""
    moved = np.sqrt(np.einsum("ij,ij->i", origins - points, origins - points))
    return np.maximum(tmax * MESH_SHADOW_MARGIN - moved, 0.0)


@dataclass
class MeshLight:
    """Triangles (T,3,3) with their radiance (T,3); two-sided Lambert emitters."""
    corners: np.ndarray
    radiance: np.ndarray
    name: str = "emissive meshes"
    cast_shadow: bool = True
    area: np.ndarray = field(init=False)
    normal: np.ndarray = field(init=False)
    cdf: np.ndarray = field(init=False)
    total: float = field(init=False)

    has_extent = True

    def __post_init__(self):
        self.corners = np.ascontiguousarray(self.corners, np.float64).reshape(-1, 3, 3)
        self.radiance = np.ascontiguousarray(self.radiance, np.float64).reshape(-1, 3)
        a, b, c = self.corners[:, 0], self.corners[:, 1], self.corners[:, 2]
        cross = np.cross(b - a, c - a)
        self.normal, twice_area = _safe_normalize(cross)
        self.area = 0.5 * twice_area
        weight = self.area * self.radiance.max(axis=1)
        self.total = float(weight.sum())
        # The CDF's last entry is exactly 1, so every u in [0, 1) finds a triangle.
        self.cdf = np.cumsum(weight) / self.total if self.total > 0 else np.ones(len(weight))
        self.cdf[-1] = 1.0
        self.weight = weight

    def __len__(self) -> int:
        return len(self.radiance)

    @property
    def is_black(self) -> bool:
        return not self.total > 0

    def pick(self, u1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The triangle that u1 falls on in the CDF, and u1 stretched back to [0, 1)."""
        t = np.minimum(np.searchsorted(self.cdf, u1, side="right"), len(self.cdf) - 1)
        low = np.where(t > 0, self.cdf[np.maximum(t - 1, 0)], 0.0)
        width = self.cdf[t] - low
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(width > 0, (u1 - low) / width, 0.0)
        return t, np.clip(u, 0.0, np.nextafter(1.0, 0.0))

    @cached_property
    def tree(self) -> LightTree:
        """The light tree over the triangles (built on first use)."""
        return build_light_tree(self.corners, self.weight, self.normal)

    def incident(self, p, u1, u2, ns=None, tree=False, count=1):
        """Light samples at points p; `tree` picks the triangles by their contribution at
        p of normal ns (each point taking `count` samples, which size the tree's cut),
        else by power."""
        t, u = self.pick(u1)
        with np.errstate(divide="ignore", invalid="ignore"):
            # pdf_area = weight_t / total / area_t
            inv_pdf = np.where(self.weight[t] > 0,
                               self.area[t] * self.total / self.weight[t], 0.0)
        near = np.flatnonzero(worth_a_walk(self.tree, p)) if tree else []
        if len(near):
            t_near, u_near, prob = tree_pick(self.tree, p[near], ns[near], u1[near], count)
            t[near], u[near] = t_near, u_near
            with np.errstate(divide="ignore"):
                inv_pdf[near] = np.where(prob > 0, self.area[t_near] / prob, 0.0)
        root = np.sqrt(u)
        b1, b2 = 1.0 - root, u2 * root      # uniform on the triangle (Shirley)
        c = self.corners[t]
        q = c[:, 0] + b1[:, None] * (c[:, 1] - c[:, 0]) + b2[:, None] * (c[:, 2] - c[:, 0])
        wi, dist = _safe_normalize(q - p)
        cos_light = np.abs(np.einsum("ij,ij->i", wi, self.normal[t]))
        with np.errstate(divide="ignore", invalid="ignore"):
            # the radiance of triangle t over its pdf_area, to the solid angle at p
            scale = np.where(dist > 0, cos_light * inv_pdf / (dist * dist), 0.0)
        E = self.radiance[t] * scale[:, None]
        return wi, dist, E


def emissive_triangles(scene) -> MeshLight | None:
    """The scene's emissive mesh triangles as one MeshLight, None if no mesh emits."""
    emission = np.array([m.emission for m in scene.materials]).reshape(-1, 3)
    emits = emission.max(axis=1) > 0
    # Asked for several times a render (plan, budget, stages): a per-triangle scan of a
    # big mesh took 47 ms each time, so none at all when no material emits.
    if not emits.any():
        return None
    corners, radiance = [], []
    hidden = prototypes(scene)
    for i, mesh in enumerate(scene.meshes):
        lit = np.flatnonzero(emits[mesh.materials])
        if len(lit) and i not in hidden:
            corners.append(mesh.vertices[mesh.triangles[lit]])
            radiance.append(emission[mesh.materials[lit]])
    _instance_emitters(scene, emission, corners, radiance)
    if not corners:
        return None
    light = MeshLight(np.concatenate(corners), np.concatenate(radiance))
    return None if light.is_black else light


def _instance_emitters(scene, emission, corners, radiance) -> None:
    """Each instance's emissive triangles in world space (appended to corners, radiance):
    a light samples them one by one, so these, and only these, are stored per instance."""
    if not scene.instances:
        return
    for j, matrices, table, *_ in scene.instances.groups():
        mesh = scene.meshes[j]
        glow = emission[instance_triangle_materials(mesh, table)]
        lit = np.flatnonzero(glow.max(axis=1) > 0)
        if not len(lit):
            continue
        local = mesh.vertices[mesh.triangles[lit]]                     # (T, 3, 3)
        for m in matrices:
            world = local @ m[:3, :3].T + m[:3, 3]
            corners.append(world[:, ::-1] if np.linalg.det(m[:3, :3]) < 0 else world)
            radiance.append(glow[lit])


def emitting_analytic_shapes(scene) -> int:
    """Spheres and planes whose material emits: seen, but not sampled as lights."""
    glows = [bool(np.max(m.emission) > 0) for m in scene.materials]
    return sum(glows[s.material] for s in scene.spheres) + \
        sum(glows[p.material] for p in scene.planes)


def scene_lights(scene) -> list:
    """The lights that direct lighting loops over: the scene's, then its emissive meshes,
    then the world where it is a light that diffuse surfaces see."""
    mesh_light = emissive_triangles(scene)
    lights = list(scene.lights) + ([mesh_light] if mesh_light is not None else [])
    world = scene.world
    if world.lighting == "light" and world.visible_diffuse:
        lights.append(WorldLight(world.color, world.texture))
    return lights
