"""Instances kept as instances: a two-level Embree scene for the compiled back end.

Each mesh that instances draw (a prototype, core/scene/instances.py) is built once into a
committed Embree scene of its own; every instance is an Embree instance geometry of that
scene in the top-level scene, with its 3x4 transform. So memory grows with the unique
meshes: an instance costs its transform and a few values (budget.INSTANCE_BYTES),
never a copy of its triangles. The kernels read Embree's instID and move what they shade
into the world with the instance's matrix (core/kernels/geometry.py's _to_world).

Object ids: meshes 0..M-1 (a prototype's id is never seen), instances M..M+K-1, then the
spheres and planes, as Geometry numbers them.
"""
from __future__ import annotations

import numpy as np

from ..embree.bvh import add_to_embree, poll
from ..scene.instances import normal_matrix, prototypes, slot_of_triangle, world_bounds

# Instances handed to Embree between two polls of cancel.
INSTANCE_BATCH = 8192
_NONE = np.zeros(1, np.int64)


class InstancedBuild:
    """Geometry's construction hooks for a back end that keeps instances (mixed into
    CompiledGeometry before Geometry)."""

    def traced_meshes(self, scene) -> list:
        """Every mesh once; the prototypes among them go into scenes of their own."""
        self._prototypes, self._children, self._mesh_first = prototypes(scene), {}, {}
        return list(scene.meshes)

    def _add_to_bvh(self, i, mesh, first_triangle, tri_offsets) -> None:
        if i in self._prototypes:
            child = self.new_embree_scene()
            add_to_embree(child, mesh, first_triangle, [], self._cancel, self.embree_scale)
            poll(self._cancel)
            child.commit()
            self._children[i], self._mesh_first[i] = child, first_triangle
            return
        add_to_embree(self.embree, mesh, first_triangle, tri_offsets, self._cancel,
                      self.embree_scale)

    def _build_instances(self, scene) -> None:
        self.instance_count = len(scene.instances)
        self.inst_geom0 = len(self.tri_offset)      # instances attach after the mesh pieces
        if not scene.instances:
            self.inst_first = _NONE
            self.inst_arrays = _no_instances()
            self._instance_bounds = None
            return
        for mesh, matrices, *_ in scene.instances.groups():
            child = self._children[mesh]
            for start in range(0, len(matrices), INSTANCE_BATCH):
                poll(self._cancel)
                batch = matrices[start:start + INSTANCE_BATCH, :3].copy()
                # The child's vertices are scaled by embree_scale (core/embree/bvh.py), so
                # only the translation is: s·(A·x + b) = A·(s·x) + s·b.
                batch[:, :, 3] *= self.embree_scale
                self.embree.add_instances(child, batch)
        cols = scene.instances.columns
        first = np.array([self._mesh_first.get(j, 0) for j in range(len(scene.meshes))],
                         np.int64)
        self.inst_first = first[cols.mesh]
        overrides = cols.material_table if len(cols.material_table) else None
        tri_slot = (np.concatenate([slot_of_triangle(m) for m in scene.meshes])
                    if overrides is not None else np.zeros(1, np.int32))
        self.inst_arrays = (np.ascontiguousarray(cols.matrix[:, :3, :]),
                            np.ascontiguousarray(normal_matrix(cols.matrix)),
                            cols.material_start,
                            overrides if overrides is not None else np.zeros(1, np.int32),
                            tri_slot, np.int64(len(scene.meshes)))
        self._instance_bounds = world_bounds(scene)

    def extent(self, around=(0.0, 0.0, 0.0)) -> float:
        """Geometry.extent, the instances' boxes included (a box holds its instance, so
        this is at least the flattened scene's extent)."""
        own = super().extent(around)
        if getattr(self, "_instance_bounds", None) is None:
            return own
        q = np.asarray(around, dtype=np.float64)
        lo, hi = self._instance_bounds
        return float(max(own, np.abs(lo - q).max(initial=0.0), np.abs(hi - q).max(initial=0.0)))


def _no_instances() -> tuple:
    return (np.zeros((1, 3, 4)), np.zeros((1, 3, 3)), np.full(1, -1, np.int64),
            np.zeros(1, np.int32), np.zeros(1, np.int32), np.int64(0))
