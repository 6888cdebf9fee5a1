"""What a hit's object and material carry for Cycles' data passes: the Object Index
(`pass_index` of the triangle's mesh, or of the instance it lies on, or of the sphere or
plane), the Material Index, the material's alpha, and whether the surface has texture
coordinates (the UV pass's third channel, 1 where Cycles finds a UV map).

The tables are built from the scene and the geometry only when a render keeps one of
these passes (core/wavefront/data_passes.py), so a render without them costs nothing.
Both back ends share this code: their hits differ only in `instance`, which the NumPy
reference leaves None (it traces instances flattened, each with its own pass index,
core/scene/flatten.py) and the compiled back end fills for triangles of instances.
"""
from __future__ import annotations

import numpy as np

from .accel import PLANE, SPHERE, TRIANGLE, Hits


def alpha(material) -> float:
    """Cycles' surface alpha: 1 − its transparency, the share of light that crosses it
    unbent. In Whitted that is the transmission of a material of IOR 1 (a Transparent BSDF,
    a surface with only a volume: rays cross it at no depth); any other surface is opaque
    to the data passes (glass is their first hit, as in Cycles)."""
    if material.ior != 1.0:
        return 1.0
    return float(np.clip(1.0 - np.mean(material.transmit), 0.0, 1.0))


class HitData:
    def __init__(self, scene, geometry):
        meshes = geometry.meshes
        per_mesh = lambda value: np.concatenate(
            [value(m) for m in meshes]) if meshes else np.zeros(0)
        self.triangle_index = per_mesh(
            lambda m: m.pass_index if m.pass_index is not None
            else np.zeros(len(m.triangles), np.int32)).astype(np.float32)
        self.triangle_has_uv = per_mesh(
            lambda m: m.uv_mask if m.uv_mask is not None
            else np.full(len(m.triangles), m.uvs is not None)).astype(np.float32)
        self.instance_index = np.asarray(scene.instances.columns.pass_index, np.float32) \
            if scene.instances else np.zeros(0, np.float32)
        self.sphere_index = np.array([s.pass_index for s in scene.spheres], np.float32)
        self.plane_index = np.array([p.pass_index for p in scene.planes], np.float32)
        self.material_index = np.array([m.pass_index for m in scene.materials], np.float32)
        self.material_alpha = np.array([alpha(m) for m in scene.materials], np.float64)

    def object_index(self, hits: Hits) -> np.ndarray:
        """(N,) the Object Index of each found hit."""
        out = np.zeros(len(hits.kind), np.float32)
        for kind, table in ((TRIANGLE, self.triangle_index), (SPHERE, self.sphere_index),
                            (PLANE, self.plane_index)):
            sel = np.flatnonzero(hits.kind == kind)
            out[sel] = table[hits.index[sel]]
        if hits.instance is not None and len(self.instance_index):
            on = np.flatnonzero((hits.kind == TRIANGLE) & (hits.instance >= 0))
            out[on] = self.instance_index[hits.instance[on]]
        return out

    def has_uv(self, hits: Hits) -> np.ndarray:
        """(N,) 1 where the hit's surface has texture coordinates: a mesh with a UV map
        (an instance's is its mesh's), and the analytic spheres and planes."""
        out = np.ones(len(hits.kind), np.float32)
        tri = np.flatnonzero(hits.kind == TRIANGLE)
        out[tri] = self.triangle_has_uv[hits.index[tri]]
        return out
