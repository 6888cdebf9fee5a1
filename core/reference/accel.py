"""Closest-hit and occlusion queries over every shape in a scene.

Triangle meshes go to Embree (robust mode, one geometry per mesh); spheres and planes are
intersected analytically in NumPy; the nearest of all wins. `surface()` then turns the
hits into shading points: position, geometric and shading normals, uv, material.

Building polls `cancel` as it goes (core/embree/bvh.py): Embree's own build (the commit) is
the one step that cannot be interrupted.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from ..arrays import channel_max, rows
from ..embree.bvh import add_to_embree, embree_scale, face_normals, poll
from ..embree.library import new_scene
from ..optics import dot, normalize
from ..scene.flatten import drawn_meshes
from ..scene.scene import Scene
from ..wavefront.spawn import SHADOW_END, leaving_side, object_frames, offset_origin, scene_scale
from .shapes import plane_basis, plane_t, sphere_t, sphere_uv

MISS, TRIANGLE, SPHERE, PLANE = 0, 1, 2, 3
FAR = np.float32(3.0e38)


@dataclass
class Hits:
    t: np.ndarray        # (N,) inf on a miss
    kind: np.ndarray     # (N,) MISS / TRIANGLE / SPHERE / PLANE
    index: np.ndarray    # (N,) global triangle, sphere or plane index
    u: np.ndarray        # (N,) barycentrics of triangle hits
    v: np.ndarray
    # (N,) the instance a triangle hit lies on, -1 for none; None where no geometry keeps
    # instances (the NumPy reference flattens them; core/kernels/instances.py keeps them)
    instance: np.ndarray | None = None

    @property
    def found(self) -> np.ndarray:
        return self.kind != MISS

    def take(self, idx) -> "Hits":
        inst = None if self.instance is None else rows(self.instance, idx)
        return Hits(*(rows(a, idx) for a in (self.t, self.kind, self.index, self.u, self.v)),
                    inst)


@dataclass
class Surface:
    """Shading points for a batch of hits; normals not yet flipped towards the ray."""
    p: np.ndarray
    ng: np.ndarray
    ns: np.ndarray
    uv: np.ndarray
    material: np.ndarray
    object_id: np.ndarray   # one id per shape (mesh, sphere, plane): what a pixel sees


class Geometry:
    """Everything a ray can hit, built once per render."""

    def __init__(self, scene: Scene, offset_epsilon: float = 0.0, cancel=None):
        self.offset_epsilon = float(offset_epsilon)
        self._cancel = cancel
        self.meshes = self.traced_meshes(scene)
        self._build_meshes(self.meshes)
        self._build_instances(scene)
        if self.embree is not None:
            self._poll_cancel()
            self.embree.commit()     # before threads share the scene
        self.sphere_center = np.array([s.center for s in scene.spheres]).reshape(-1, 3)
        self.sphere_radius = np.array([s.radius for s in scene.spheres], dtype=np.float64)
        self.sphere_material = np.array([s.material for s in scene.spheres], dtype=np.int32)
        self.plane_point = np.array([p.point for p in scene.planes]).reshape(-1, 3)
        self.plane_normal = np.array([p.normal for p in scene.planes]).reshape(-1, 3)
        self.plane_material = np.array([p.material for p in scene.planes], dtype=np.int32)
        self.plane_axes = [plane_basis(n) for n in self.plane_normal]
        self.sphere_id0 = len(self.meshes) + self.instance_count
        self.plane_id0 = self.sphere_id0 + len(scene.spheres)
        # What Object Info at hits is read from: core/reference/object_table.py builds the
        # table from it the first time a program asks.
        self._object_sources = (scene.instances.columns if self.instance_count else None,
                                list(scene.spheres), list(scene.planes))
        self._objects = None
        self.offset_scale = scene_scale(self.extent())
        self.frame_table = object_frames(self)
        # Texture coordinates matter only to textured materials (a texture, a normal map
        # or a bump) and to the UV pass (the render sets needs_uv then); else uv stays 0.
        self.textured = any(m.texture is not None or m.normal is not None
                            for m in scene.materials)
        self.needs_uv = self.textured
        self._cancel = None       # built: a reused geometry keeps no render's cancel alive

    def extent(self, around=(0.0, 0.0, 0.0)) -> float:
        """The largest coordinate magnitude of anything a ray can hit, seen from `around`."""
        q = np.asarray(around, dtype=np.float64)
        parts = [np.abs(self.vertices - q).max(initial=0.0),
                 (np.abs(self.sphere_center - q).max(axis=1, initial=0.0)
                  + self.sphere_radius).max(initial=0.0),
                 np.abs(self.plane_point - q).max(initial=0.0)]
        return float(max(parts))

    def offset_frames(self, object_id: np.ndarray | None, count: int) -> np.ndarray:
        """(count, 4) offset frames of the points on objects `object_id` (None: the
        world's frame for all, as for points not on an object of the scene)."""
        if object_id is None:
            frames = np.zeros((count, 4))
            frames[:, 3] = self.offset_scale
            return frames
        return np.take(self.frame_table, object_id, axis=0)

    def spawn(self, p: np.ndarray, n: np.ndarray, object_id=None) -> np.ndarray:
        """Ray origins just off the surface at p, on the side of n (core/wavefront/spawn.py), in
        the offset frames of the objects the points lie on."""
        if self.offset_epsilon > 0:
            return p + self.offset_epsilon * n
        frames = self.offset_frames(object_id, len(p))
        return offset_origin(p, n, frames[:, 3], frames[:, :3])

    def shadow_end(self, distance: np.ndarray) -> np.ndarray:
        """Where a shadow ray towards a light `distance` away stops, short of the light."""
        if self.offset_epsilon > 0:
            return np.maximum(distance - self.offset_epsilon, 0.0)
        return distance * SHADOW_END

    # -- construction ------------------------------------------------------------------------
    @staticmethod
    def new_embree_scene():
        """The Embree scene the queries below run on (core/embree/library.py)."""
        return new_scene()

    def _poll_cancel(self) -> None:
        poll(self._cancel)

    # The reference traces instances as meshes of their own, in world space: it is the
    # oracle, run on small scenes (core/scene/flatten.py).
    instance_count = 0

    @staticmethod
    def traced_meshes(scene) -> list:
        """The meshes whose triangles the geometry stacks, in object-id order."""
        return list(drawn_meshes(scene)) if scene.instances else list(scene.meshes)

    def _build_instances(self, scene) -> None:
        pass

    def _add_to_bvh(self, i: int, mesh, first_triangle: int, tri_offsets: list) -> None:
        add_to_embree(self.embree, mesh, first_triangle, tri_offsets, self._cancel,
                      self.embree_scale)

    def _build_meshes(self, meshes) -> None:
        self.embree = self.new_embree_scene() if meshes else None
        self.embree_scale = embree_scale(meshes)
        vert_offset = 0
        tri_offsets, verts, tris, mats, normals, uvs, has_normals, mesh_of_tri = \
            [], [], [], [], [], [], [], []
        for i, mesh in enumerate(meshes):
            self._add_to_bvh(i, mesh, sum(len(t) for t in tris), tri_offsets)
            verts.append(mesh.vertices)
            tris.append(mesh.triangles.astype(np.int64) + vert_offset)
            mats.append(mesh.materials)
            normals.append(mesh.normals if mesh.normals is not None
                           else np.zeros_like(mesh.vertices))
            uvs.append(mesh.uvs if mesh.uvs is not None else np.zeros((len(mesh.vertices), 2)))
            has_normals.append(np.full(len(mesh.triangles), mesh.normals is not None))
            mesh_of_tri.append(np.full(len(mesh.triangles), i, dtype=np.int32))
            vert_offset += len(mesh.vertices)
        self.tri_offset = np.array(tri_offsets, dtype=np.int64)
        self._poll_cancel()
        cat = (lambda parts, shape, dtype: np.concatenate(parts) if parts
               else np.zeros(shape, dtype))
        self.vertices = cat(verts, (0, 3), np.float64)
        self.triangles = cat(tris, (0, 3), np.int64)
        self.tri_material = cat(mats, (0,), np.int32)
        self.vertex_normals = cat(normals, (0, 3), np.float64)
        self.vertex_uvs = cat(uvs, (0, 2), np.float64)
        self.tri_smooth = cat(has_normals, (0,), bool)
        self.tri_mesh = cat(mesh_of_tri, (0,), np.int32)
        self.tri_normal = face_normals(self.vertices, self.triangles, self._cancel)

    # -- queries -----------------------------------------------------------------------------
    def intersect(self, o: np.ndarray, d: np.ndarray, tmax: np.ndarray) -> Hits:
        """Nearest hit per ray before tmax: Embree's triangles, then the analytic shapes."""
        n = len(o)
        t = np.array(tmax, dtype=np.float64, copy=True)
        kind = np.zeros(n, dtype=np.int8)
        index = np.full(n, -1, dtype=np.int64)
        u = np.zeros(n)
        v = np.zeros(n)
        if self.embree is not None and n:
            k = self.embree_scale           # Embree's copy is scaled by k (exactly)
            res = self.embree.intersect((o * k).astype(np.float32), d.astype(np.float32),
                                        np.minimum(t * k, FAR).astype(np.float32))
            geom = res["geomID"]
            got = geom >= 0
            t[got] = res["tfar"][got] / k
            kind[got] = TRIANGLE
            index[got] = self.tri_offset[geom[got]] + res["primID"][got]
            u[got] = res["u"][got]
            v[got] = res["v"][got]
        self._closest_shapes(o, d, t, kind, index)
        return Hits(t, kind, index, u, v)

    def _closest_shapes(self, o, d, t, kind, index) -> None:
        """Lower t (in place) to the nearest sphere or plane hit, noting which shape."""
        for i in range(len(self.sphere_radius)):
            ts = sphere_t(o, d, self.sphere_center[i], self.sphere_radius[i], t)
            closer = ts < t
            t[closer], kind[closer], index[closer] = ts[closer], SPHERE, i
        for i in range(len(self.plane_point)):
            tp = plane_t(o, d, self.plane_point[i], self.plane_normal[i], t)
            closer = tp < t
            t[closer], kind[closer], index[closer] = tp[closer], PLANE, i
        t[kind == MISS] = np.inf

    def occluded(self, o: np.ndarray, d: np.ndarray, tmax: np.ndarray) -> np.ndarray:
        """True where something lies strictly between o and o + tmax·d."""
        blocked = np.zeros(len(o), dtype=bool)
        if self.embree is not None and len(o):
            k = self.embree_scale
            blocked |= self.embree.occluded((o * k).astype(np.float32), d.astype(np.float32),
                                            np.minimum(tmax * k, FAR).astype(np.float32))
        self._occluded_shapes(o, d, tmax, blocked)
        return blocked

    def _occluded_shapes(self, o, d, tmax, blocked) -> None:
        """Mark (in place) the rays a sphere or plane blocks; each analytic shape is tested
        only on the rays nothing has blocked yet."""
        shapes = ([partial(sphere_t, center=c, radius=r)
                   for c, r in zip(self.sphere_center, self.sphere_radius)]
                  + [partial(plane_t, point=q, normal=n)
                     for q, n in zip(self.plane_point, self.plane_normal)])
        open_ = np.flatnonzero(~blocked) if blocked.any() else None
        for shape_t in shapes:
            if open_ is None:
                hit = np.isfinite(shape_t(o, d, tmax=tmax))
                open_ = np.flatnonzero(~hit)
            else:
                hit = np.isfinite(shape_t(rows(o, open_), rows(d, open_), tmax=tmax[open_]))
                open_ = open_[~hit]
            if not len(open_):
                break
        if open_ is not None:
            blocked[:] = True
            blocked[open_] = False

    def transmittance(self, o: np.ndarray, d: np.ndarray, tmax: np.ndarray,
                      shadow_transmit, max_layers: int = 64, volume=None) -> np.ndarray:
        """(N,3) share of light that crosses o → o + tmax·d, through clear surfaces: each
        multiplies by its `shadow_transmit` colour (an (M,3) table), or by what a
        media.ShadowFilter says; a black one blocks. With `volume` (a
        wavefront.shadow_media.ShadowMedia), each stretch between surfaces also
        multiplies by its medium's Beer–Lambert transmittance."""
        T = np.ones((len(o), 3))
        o, remaining = o.copy(), tmax.copy()
        alive = np.arange(len(o))
        for _ in range(max_layers):
            if not len(alive):
                break
            hits = self.intersect(o[alive], d[alive], remaining[alive])
            found = hits.found
            alive_hit = alive[found]
            if volume is not None:      # the last stretch, to the light
                last = alive[~found]
                volume.segment(T, last, o[last], d[last], remaining[last])
            if not len(alive_hit):
                break
            surf = self.surface(hits.take(np.flatnonzero(found)), o[alive_hit], d[alive_hit])
            if volume is not None:      # the medium up to this surface, then cross it
                volume.segment(T, alive_hit, o[alive_hit], d[alive_hit], hits.t[found])
            if isinstance(shadow_transmit, np.ndarray):
                T[alive_hit] *= shadow_transmit[surf.material]
                if volume is not None:
                    volume.cross(alive_hit, surf.material)
            else:
                T[alive_hit] *= shadow_transmit.through(alive_hit, surf.material,
                                                        dot(surf.ng, d[alive_hit]))
            o[alive_hit] = self.spawn(surf.p, leaving_side(surf.ng, d[alive_hit]),
                                      surf.object_id)
            remaining[alive_hit] -= hits.t[found]
            alive = alive_hit[(channel_max(T[alive_hit]) > 0) & (remaining[alive_hit] > 0)]
        else:
            T[alive] = 0.0      # still crossing layers after max_layers: call it blocked
        return T

    # -- shading points ----------------------------------------------------------------------
    def surface(self, hits: Hits, o: np.ndarray, d: np.ndarray) -> Surface:
        """Shading data for rays that hit (callers pass only those)."""
        n = len(o)
        p = o + hits.t[:, None] * d
        ng = np.zeros((n, 3))
        ns = np.zeros((n, 3))
        uv = np.zeros((n, 2))
        material = np.zeros(n, dtype=np.int32)
        object_id = np.zeros(n, dtype=np.int32)

        tri = np.flatnonzero(hits.kind == TRIANGLE)
        if len(tri):
            self._triangle_surface(hits, tri, p, ng, ns, uv, material, object_id)
        sph = np.flatnonzero(hits.kind == SPHERE)
        if len(sph):
            idx = hits.index[sph]
            c, r = rows(self.sphere_center, idx), self.sphere_radius[idx]
            local = normalize(rows(p, sph) - c)
            p[sph] = c + r[:, None] * local   # re-project: o + t·d drifts off the surface
            ng[sph] = ns[sph] = local
            if self.needs_uv:
                uv[sph] = sphere_uv(local)
            material[sph] = self.sphere_material[idx]
            object_id[sph] = self.sphere_id0 + idx
        pl = hits.kind == PLANE
        if pl.any():
            for i in np.unique(hits.index[pl]):
                sel = np.flatnonzero(pl & (hits.index == i))
                tu, tv = self.plane_axes[i]
                rel = rows(p, sel) - self.plane_point[i]
                p[sel] -= (rel @ self.plane_normal[i])[:, None] * self.plane_normal[i]
                ng[sel] = ns[sel] = self.plane_normal[i]
                if self.needs_uv:
                    uv[sel] = np.stack([rel @ tu, rel @ tv], axis=1)
                material[sel] = self.plane_material[i]
                object_id[sel] = self.plane_id0 + i
        return Surface(p, ng, ns, uv, material, object_id)

    def _triangle_surface(self, hits, sel, p, ng, ns, uv, material, object_id):
        prim = hits.index[sel]
        b1, b2 = hits.u[sel][:, None], hits.v[sel][:, None]
        b0 = 1.0 - b1 - b2
        corners = rows(self.triangles, prim)
        v0, v1, v2 = (rows(self.vertices, corners[:, k]) for k in range(3))
        # Barycentric interpolation is more accurate than o + t·d far from the origin.
        p[sel] = b0 * v0 + b1 * v1 + b2 * v2
        face = rows(self.tri_normal, prim)
        ng[sel] = face
        shading = face.copy()
        smooth = self.tri_smooth[prim]
        if smooth.any():
            vn = self.vertex_normals
            c = corners[smooth]
            interp = (b0[smooth] * rows(vn, c[:, 0]) + b1[smooth] * rows(vn, c[:, 1])
                      + b2[smooth] * rows(vn, c[:, 2]))
            length = np.sqrt(dot(interp, interp))
            usable = length > 1e-12
            interp[usable] /= length[usable, None]
            interp[~usable] = face[smooth][~usable]
            shading[smooth] = interp
        ns[sel] = shading
        if self.needs_uv:
            vt = self.vertex_uvs
            uv[sel] = (b0 * rows(vt, corners[:, 0]) + b1 * rows(vt, corners[:, 1])
                       + b2 * rows(vt, corners[:, 2]))
        material[sel] = self.tri_material[prim]
        object_id[sel] = self.tri_mesh[prim]
