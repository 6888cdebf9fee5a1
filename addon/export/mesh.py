"""Evaluated geometry → triangle arrays, all through foreach_get (no per-vertex Python).

Each distinct evaluated mesh is read once into object-space arrays with one vertex per
face corner, so that flat, smooth and custom split normals and UV seams all survive.
Every instance then only costs a matrix product. All instances are merged into one
core mesh with a material per triangle.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core import SceneError
from .report import CancelPoll

# Embree indexes vertices with 32-bit integers.
MAX_CORNERS = 2**31 - 1

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META"}


@dataclass
class LocalMesh:
    """One evaluated mesh in object space; `slots` indexes the object's material slots."""
    positions: np.ndarray    # (C, 3) float64, one row per face corner
    normals: np.ndarray      # (C, 3)
    uvs: np.ndarray | None   # (C, 2)
    triangles: np.ndarray    # (T, 3) int64 corner indices
    slots: np.ndarray        # (T,) int64 material slot per triangle


def _read(collection, attr: str, count: int, width: int, dtype) -> np.ndarray:
    out = np.empty(count * width, dtype=dtype)
    collection.foreach_get(attr, out)
    return out.reshape(count, width) if width > 1 else out


def corner_normals(mesh) -> np.ndarray:
    """Per-corner normals: flat, smooth and custom split normals alike."""
    count = len(mesh.loops)
    if hasattr(mesh, "corner_normals"):            # Blender 4.1+
        return _read(mesh.corner_normals, "vector", count, 3, np.float32)
    if hasattr(mesh, "calc_normals_split"):        # before 4.1
        mesh.calc_normals_split()
    return _read(mesh.loops, "normal", count, 3, np.float32)


def render_uvs(mesh) -> np.ndarray | None:
    layer = next((l for l in mesh.uv_layers if l.active_render), None)
    if layer is None:
        return None
    count = len(mesh.loops)
    if hasattr(layer, "uv"):                       # Blender 3.5+
        return _read(layer.uv, "vector", count, 2, np.float32)
    return _read(layer.data, "uv", count, 2, np.float32)


def read_mesh(mesh) -> LocalMesh | None:
    """Arrays of an evaluated mesh, or None when it has no faces."""
    if hasattr(mesh, "calc_loop_triangles"):
        mesh.calc_loop_triangles()
    tri_count = len(mesh.loop_triangles)
    if tri_count == 0:
        return None
    corners = _read(mesh.loops, "vertex_index", len(mesh.loops), 1, np.int32)
    points = _read(mesh.vertices, "co", len(mesh.vertices), 3, np.float32)
    triangles = _read(mesh.loop_triangles, "loops", tri_count, 3, np.int32)
    slots = _read(mesh.loop_triangles, "material_index", tri_count, 1, np.int32)
    return LocalMesh(positions=points[corners].astype(np.float64),
                     normals=corner_normals(mesh).astype(np.float64), uvs=render_uvs(mesh),
                     triangles=triangles.astype(np.int64), slots=slots.astype(np.int64))


class MeshCollector:
    """Gathers every instance, transformed to world space, into one set of arrays."""

    def __init__(self, poll: CancelPoll):
        self.poll = poll
        self._cache: dict = {}
        self._parts: list = []
        self._corner_count = 0

    def local_mesh(self, obj, depsgraph) -> LocalMesh | None:
        """The object's evaluated mesh, read once however many instances use it."""
        key = (obj.data.as_pointer() if obj.type == "MESH" and obj.data else
               obj.original.as_pointer())
        if key not in self._cache:
            local = _read_object(obj, depsgraph)
            if local is not None:
                _check_finite(local, obj.name)
            self._cache[key] = local
        return self._cache[key]

    def add_instance(self, local: LocalMesh, matrix, slot_materials: np.ndarray) -> None:
        self.poll.tick()
        m = np.array(matrix, dtype=np.float64)
        positions = local.positions @ m[:3, :3].T + m[:3, 3]
        normal_matrix = np.linalg.inv(m[:3, :3]).T if np.linalg.det(m[:3, :3]) else m[:3, :3]
        normals = local.normals @ normal_matrix.T
        triangles = local.triangles + self._corner_count
        if np.linalg.det(m[:3, :3]) < 0:
            # A mirroring transform turns the winding inside out; turn it back, so that
            # "outside" (and with it entering or leaving glass) stays what it was.
            triangles = triangles[:, ::-1]
        slots = np.clip(local.slots, 0, max(len(slot_materials) - 1, 0))
        materials = slot_materials[slots] if len(slot_materials) else np.zeros(len(slots), int)
        self._parts.append((positions, normals, local.uvs, triangles, materials))
        self._corner_count += len(positions)
        if self._corner_count > MAX_CORNERS:
            raise SceneError(f"the scene has more than {MAX_CORNERS:,} face corners (at object "
                             f"instance {len(self._parts)}), beyond Embree's 32-bit indices")

    def merged(self):
        """(vertices, normals, uvs or None, triangles, materials), or None if empty."""
        if not self._parts:
            return None
        positions, normals, uvs, triangles, materials = zip(*self._parts)
        any_uv = any(u is not None for u in uvs)
        merged_uv = (np.concatenate([u if u is not None else np.zeros((len(p), 2), np.float32)
                                     for p, u in zip(positions, uvs)]) if any_uv else None)
        return (np.concatenate(positions), np.concatenate(normals), merged_uv,
                np.concatenate(triangles), np.concatenate(materials).astype(np.int32))


def _check_finite(local: LocalMesh, name: str) -> None:
    bad = ~np.isfinite(local.positions).all(axis=1)
    if bad.any():
        raise SceneError(f"object {name!r}: a vertex has non-finite coordinates "
                         f"{local.positions[int(np.flatnonzero(bad)[0])].tolist()}; fix or "
                         f"remove it (a driver or modifier may have produced it)")
    bad = ~np.isfinite(local.normals).all(axis=1)
    if bad.any():
        local.normals[bad] = 0.0    # core falls back to the face normal for these


def _read_object(obj, depsgraph) -> LocalMesh | None:
    if obj.type == "MESH":
        return read_mesh(obj.data)
    mesh = obj.to_mesh()        # curves, text, surfaces and metaballs, modifiers applied
    try:
        return read_mesh(mesh) if mesh is not None else None
    finally:
        obj.to_mesh_clear()
