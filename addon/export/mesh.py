"""Evaluated geometry → triangle arrays, all through foreach_get (no per-vertex Python).

Each distinct evaluated mesh is read once into object-space arrays with one vertex per
face corner, so that flat, smooth and custom split normals and UV seams all survive.
A mesh drawn once is moved into world space and merged with the others into one core
mesh with a material per triangle; a mesh drawn more often (collection, particle and
geometry-nodes instances, linked duplicates) is exported once and drawn through core
instances (addon/export/instances.py), so memory grows with the unique meshes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core import SceneError
from ...core.scene.object_info import object_rows
from .report import CancelPoll

# Embree indexes vertices with 32-bit integers.
MAX_CORNERS = 2**31 - 1

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META"}
# A mesh drawn this often or more is exported once and drawn through core instances.
INSTANCE_MIN = 2


@dataclass
class LocalMesh:
    """One evaluated mesh in object space; `slots` indexes the object's material slots."""
    positions: np.ndarray    # (C, 3) float64, one row per face corner
    normals: np.ndarray      # (C, 3)
    uvs: np.ndarray | None   # (C, 2)
    triangles: np.ndarray    # (T, 3) int64 corner indices
    slots: np.ndarray        # (T,) int64 material slot per triangle
    colors: np.ndarray | None = None   # (C, 3) the colour attribute shaders read, per corner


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


ATTRIBUTE_FIELDS = {"FLOAT_COLOR": ("color", 4), "BYTE_COLOR": ("color", 4),
                    "FLOAT_VECTOR": ("vector", 3), "FLOAT2": ("vector", 2),
                    "FLOAT": ("value", 1), "INT": ("value", 1)}


def corner_attribute(mesh, name: str) -> np.ndarray | None:
    """A colour, vector or float attribute as linear RGB per face corner (Cycles' Attribute
    and Color Attribute nodes); "" is the render colour attribute. None if absent."""
    attr = _find_attribute(mesh, name)
    if attr is None or attr.data_type not in ATTRIBUTE_FIELDS or \
            attr.domain not in ("POINT", "CORNER", "FACE"):
        return None
    field, width = ATTRIBUTE_FIELDS[attr.data_type]
    values = _read(attr.data, field, len(attr.data), width, np.float32).reshape(-1, width)
    values = np.resize(values, (len(values), 3)) if width < 3 else values[:, :3]
    if width == 1:
        values = np.repeat(values[:, :1], 3, axis=1)
    if attr.domain == "POINT":
        return values[corner_vertices(mesh)].astype(np.float64)
    if attr.domain == "FACE":
        totals = _read(mesh.polygons, "loop_total", len(mesh.polygons), 1, np.int32)
        return np.repeat(values, totals, axis=0).astype(np.float64)
    return values.astype(np.float64)


def _find_attribute(mesh, name: str):
    if name:
        return mesh.attributes.get(name)
    colors = getattr(mesh, "color_attributes", None)
    if colors is None or len(colors) == 0:
        return None
    index = getattr(colors, "render_color_index", 0)
    return colors[index] if 0 <= index < len(colors) else colors[0]


def corner_vertices(mesh) -> np.ndarray:
    """The vertex of each face corner."""
    attr = mesh.attributes.get(".corner_vert")               # Blender 4.0+: a raw array
    if attr is not None:
        return _read(attr.data, "value", len(mesh.loops), 1, np.int32)
    return _read(mesh.loops, "vertex_index", len(mesh.loops), 1, np.uint32)


def vertex_positions(mesh) -> np.ndarray:
    attr = mesh.attributes.get("position")                   # Blender 3.5+
    if attr is not None:
        return _read(attr.data, "vector", len(mesh.vertices), 3, np.float32)
    return _read(mesh.vertices, "co", len(mesh.vertices), 3, np.float32)


def triangle_slots(mesh, tri_count: int) -> np.ndarray:
    """The material slot of each loop triangle."""
    attr = mesh.attributes.get("material_index")
    if hasattr(mesh, "loop_triangle_polygons"):             # Blender 3.6+
        if attr is None:                                     # absent: every face uses slot 0
            return np.zeros(tri_count, np.int32)
        face = _read(mesh.loop_triangle_polygons, "value", tri_count, 1, np.int32)
        return _read(attr.data, "value", len(mesh.polygons), 1, np.int32)[face]
    return _read(mesh.loop_triangles, "material_index", tri_count, 1, np.int32)


def read_mesh(mesh, name: str = "", attribute: str | None = None) -> LocalMesh | None:
    """Arrays of an evaluated mesh, or None when it has no faces.

    The dtypes match Blender's own storage (the triangles' corner indices are unsigned),
    which lets foreach_get copy raw memory instead of converting item by item: 60 times
    faster on a 1M-triangle mesh.
    """
    if hasattr(mesh, "calc_loop_triangles"):
        mesh.calc_loop_triangles()
    tri_count = len(mesh.loop_triangles)
    if tri_count == 0:
        return None
    points = vertex_positions(mesh)
    _check_finite(points, name or mesh.name)
    normals = corner_normals(mesh)
    if not np.isfinite(normals).all():
        normals[~np.isfinite(normals)] = 0.0     # core falls back to the face normal here
    corners = corner_vertices(mesh)
    triangles = _read(mesh.loop_triangles, "loops", tri_count, 3, np.uint32)
    return LocalMesh(positions=points[corners].astype(np.float64),
                     normals=normals.astype(np.float64), uvs=render_uvs(mesh),
                     triangles=triangles.astype(np.int64),
                     slots=triangle_slots(mesh, tri_count).astype(np.int64),
                     colors=None if attribute is None else corner_attribute(mesh, attribute))


class MeshCollector:
    """Gathers every instance, transformed to world space, into one set of arrays.

    Instances are only recorded while the depsgraph is walked; merged() then transforms
    all instances of one mesh in a few batched NumPy operations.
    """

    def __init__(self, poll: CancelPoll):
        self.poll = poll
        self._cache: dict = {}          # mesh key → LocalMesh (or None: no faces)
        self._instances: dict = {}      # mesh key → [(matrix, slot materials)]
        # Uses that move over the shutter: (mesh key, matrix, slot materials, values,
        # (S, 4, 4) matrices at the shutter's instants or None, (positions, normals) at
        # them or None), each a core mesh and instance of its own.
        self.moving: list = []
        self._corners = 0
        self.attribute_names: list = []   # colour attributes the materials read (first used)

    def add(self, obj, depsgraph, matrix, slot_materials: np.ndarray,
            values: tuple = (0.0, (1.0, 1.0, 1.0, 1.0), 0), motion=None,
            deform=None) -> bool:
        """Record one instance of obj's evaluated mesh, with its (Object Info Random,
        object colour, pass index) and, if it moves, its matrices over the shutter
        and corners' positions and normals (addon/export/motion.py); False if it has no
        faces."""
        self.poll.tick()
        key = (obj.data.as_pointer() if obj.type == "MESH" and obj.data else
               obj.original.as_pointer())
        if key not in self._cache:
            self.poll.now()       # each new mesh is read in one go, however big
            attribute = self.attribute_names[0] if self.attribute_names else None
            self._cache[key] = _read_object(obj, depsgraph, attribute)
        local = self._cache[key]
        if local is None:
            return False
        if motion is not None or deform is not None:
            self._corners += len(local.positions)
            self.moving.append((key, np.array(matrix, dtype=np.float64), slot_materials,
                                values, motion, deform))
            return True
        uses = self._instances.setdefault(key, [])
        # Merged copies count every time; an instanced mesh's corners are counted once
        # (a slight over-count while it is still drawn fewer than INSTANCE_MIN times).
        if len(uses) < INSTANCE_MIN:
            self._corners += len(local.positions)
        if self._corners > MAX_CORNERS:     # before any of it is transformed and copied
            raise SceneError(f"object {obj.name!r}: the scene passes {MAX_CORNERS:,} face "
                             f"corners here, more than Embree's 32-bit indices allow; "
                             f"simplify the meshes")
        uses.append((np.array(matrix, dtype=np.float64), slot_materials, values))
        return True

    def merged(self):
        """(vertices, normals, uvs or None, triangles, materials, colours or None, pass
        index per triangle, which triangles have a UV map or None for all), or None if
        empty."""
        parts = []
        for key, instances in self._instances.items():
            if len(instances) >= INSTANCE_MIN:
                continue          # drawn through core instances (instances.py)
            self.poll.now()       # between the meshes' batched transforms
            parts.append(self._transformed(self._cache[key], instances))
        if not parts:
            return None
        offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
        positions, normals, uvs, triangles, materials, colors, indices = zip(*parts)
        any_uv = any(u is not None for u in uvs)
        merged_uv = (np.concatenate([u if u is not None else np.zeros((len(p), 2), np.float32)
                                     for p, u in zip(positions, uvs)]) if any_uv else None)
        # Objects without a UV map beside some with one: the UV pass tells them apart.
        uv_mask = (np.concatenate([np.full(len(t), u is not None) for t, u in
                                   zip(triangles, uvs)])
                   if any_uv and not all(u is not None for u in uvs) else None)
        return (np.concatenate(positions), np.concatenate(normals), merged_uv,
                np.concatenate([t + o for t, o in zip(triangles, offsets)]),
                np.concatenate(materials).astype(np.int32), _merged_colors(positions, colors),
                np.concatenate(indices).astype(np.int32), uv_mask)

    def merged_objects(self):
        """The Object Info of the objects merged() joins: (J, 9) rows (core/scene/
        object_info.py) and the row of each of its triangles, in merged()'s order."""
        rows, of_triangle = [], []
        for key, uses in self._instances.items():
            if len(uses) >= INSTANCE_MIN:
                continue
            count = len(self._cache[key].triangles)
            for matrix, _, (random, color, pass_index) in uses:
                of_triangle.append(np.full(count, len(rows), np.int32))
                rows.append(object_rows([random], [color], [pass_index], [matrix[:3, 3]])[0])
        return np.array(rows), np.concatenate(of_triangle)

    @staticmethod
    def _transformed(local: LocalMesh, instances: list):
        """All instances of one mesh at once: (K, corners, 3) products, then flattened."""
        k, n = len(instances), len(local.positions)
        m = np.array([use[0] for use in instances], dtype=np.float64).reshape(k, 4, 4)
        linear, shift = m[:, :3, :3], m[:, :3, 3]
        det = np.linalg.det(linear)
        safe = np.where(np.abs(det)[:, None, None] > 0, linear, np.eye(3))
        normal_matrix = np.linalg.inv(safe).transpose(0, 2, 1)
        positions = np.einsum("kij,nj->kni", linear, local.positions) + shift[:, None, :]
        normals = np.einsum("kij,nj->kni", normal_matrix, local.normals)
        # A mirroring transform turns the winding inside out; turn it back, so that
        # "outside" (and with it entering or leaving glass) stays what it was.
        tris = np.where((det < 0)[:, None, None], local.triangles[None, :, ::-1],
                        local.triangles[None]) + (np.arange(k) * n)[:, None, None]
        slot_tables = [use[1] for use in instances]
        materials = np.concatenate([_slot_materials(local.slots, t) for t in slot_tables])
        uvs = None if local.uvs is None else np.tile(local.uvs, (k, 1))
        colors = None if local.colors is None else np.tile(local.colors, (k, 1))
        # each instance's Object Index (its pass index) on all of its triangles
        indices = np.repeat(np.array([use[2][2] for use in instances], np.int64),
                            len(local.triangles))
        return (positions.reshape(-1, 3), normals.reshape(-1, 3), uvs, tris.reshape(-1, 3),
                materials, colors, indices)


def _merged_colors(positions, colors):
    if all(c is None for c in colors):
        return None
    return np.concatenate([c if c is not None else np.zeros((len(p), 3))
                           for p, c in zip(positions, colors)])


def _slot_materials(slots: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Scene material index per triangle; slots past the object's last one use that one."""
    if len(table) == 0:
        return np.zeros(len(slots), np.int64)
    return table[np.clip(slots, 0, len(table) - 1)]


def _check_finite(points: np.ndarray, name: str) -> None:
    if np.isfinite(points).all():
        return
    bad = int(np.flatnonzero(~np.isfinite(points).all(axis=1))[0])
    raise SceneError(f"object {name!r}: vertex {bad} has non-finite coordinates "
                     f"{points[bad].tolist()}; fix or remove it (a driver or modifier may "
                     f"have produced it)")


def _read_object(obj, depsgraph, attribute=None) -> LocalMesh | None:
    if obj.type == "MESH":
        return read_mesh(obj.data, obj.name, attribute)
    mesh = obj.to_mesh()        # curves, text, surfaces and metaballs, modifiers applied
    try:
        return read_mesh(mesh, obj.name, attribute) if mesh is not None else None
    finally:
        obj.to_mesh_clear()
