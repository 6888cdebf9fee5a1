"""Instances made real: each instance becomes a mesh of its own in world space.

The NumPy reference back end traces flattened triangles (it is the oracle, run on small
scenes), and tests compare an instanced scene with its flattened copy.
"""
from __future__ import annotations

import numpy as np

from .instances import instance_triangle_materials, normal_matrix, prototypes
from .object_info import instance_rows
from .scene import Mesh, Scene


def instance_mesh(mesh: Mesh, matrix: np.ndarray, table, name: str = "",
                  pass_index: int = 0, object_row=None) -> Mesh:
    """One instance of `mesh` as a world-space Mesh (a mirroring matrix turns the winding
    back, so that the face normal is the normal matrix times the mesh's own); its Object
    Index is the instance's, as Blender's instances carry their own, and it is one object
    whose Object Info is `object_row` (core/scene/object_info.py)."""
    linear = matrix[:3, :3]
    tris = mesh.triangles[:, ::-1] if np.linalg.det(linear) < 0 else mesh.triangles
    normals = None if mesh.normals is None else mesh.normals @ normal_matrix(matrix).T
    return Mesh(mesh.vertices @ linear.T + matrix[:3, 3], np.ascontiguousarray(tris),
                instance_triangle_materials(mesh, table).astype(np.int32), normals, mesh.uvs,
                name or mesh.name, colors=mesh.colors,
                pass_index=np.full(len(tris), pass_index, np.int32) if pass_index else None,
                uv_mask=mesh.uv_mask,
                objects=None if object_row is None else np.asarray(object_row)[None])


def drawn_meshes(scene: Scene):
    """The meshes as drawn, in the order the reference geometry stacks them: meshes drawn
    by themselves, then one per instance."""
    hidden = prototypes(scene)
    for i, mesh in enumerate(scene.meshes):
        if i not in hidden:
            yield mesh
    if scene.instances:
        cols = scene.instances.columns
        rows = instance_rows(cols)
        for k in range(len(cols)):
            yield instance_mesh(scene.meshes[cols.mesh[k]], cols.matrix[k],
                                cols.materials_of(k), cols.names[k], int(cols.pass_index[k]),
                                rows[k])


def flattened(scene: Scene) -> Scene:
    """A copy of the scene without instances: every instance a mesh of its own."""
    out = Scene(materials=list(scene.materials), spheres=list(scene.spheres),
                planes=list(scene.planes), lights=list(scene.lights), camera=scene.camera,
                world=scene.world)
    out.meshes = list(drawn_meshes(scene))
    return out
