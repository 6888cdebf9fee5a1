"""Object Info at hits: one table of object rows (core/scene/object_info.py) per geometry,
and the row of each hit.

Both back ends build it the same way from what they trace: the meshes' rows (several
per mesh where objects were merged into it, a row per triangle then), the instances' rows
where the geometry keeps instances (core/kernels/instanced.py; the NumPy reference
flattens them into meshes of their own, each with its instance's row), then a row per
sphere and per plane. So a material reads each instance's own values without a material
of its own: the table grows by one row per instance, the materials not at all.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.object_info import default_rows, instance_rows, mesh_rows
from .accel import PLANE, SPHERE, TRIANGLE


@dataclass
class ObjectTable:
    values: np.ndarray      # (R, OBJECT_COLUMNS) rows
    triangle_row: np.ndarray  # (T,) int64 row of each stacked triangle
    instance0: int          # row of instance 0 (instances kept as instances)
    sphere0: int
    plane0: int


def objects_of(geometry) -> ObjectTable:
    """The table of what `geometry` (core/reference/accel.py) traces, built once."""
    if geometry._objects is None:
        geometry._objects = object_table(geometry.meshes, *geometry._object_sources)
    return geometry._objects


def object_table(meshes, instances, spheres, planes) -> ObjectTable:
    """The table of a geometry tracing `meshes` (in object-id order), the InstanceColumns
    `instances` kept as instances (None when flattened), and the scene's shapes."""
    parts, triangle_rows, at = [], [], 0
    for mesh in meshes:
        rows, of_triangle = mesh_rows(mesh)
        parts.append(rows)
        local = np.zeros(len(mesh.triangles), np.int64) if of_triangle is None else of_triangle
        triangle_rows.append(local.astype(np.int64) + at)
        at += len(rows)
    instance0 = at
    if instances is not None and len(instances):
        parts.append(instance_rows(instances))
        at += len(instances)
    sphere0 = at
    parts.append(default_rows([s.center for s in spheres]))
    plane0 = sphere0 + len(spheres)
    parts.append(default_rows([p.point for p in planes]))
    triangle_row = np.concatenate(triangle_rows) if triangle_rows else np.zeros(0, np.int64)
    return ObjectTable(np.ascontiguousarray(np.concatenate(parts)), triangle_row, instance0,
                       sphere0, plane0)


def hit_rows(table: ObjectTable, hits) -> np.ndarray:
    """(N,) the table row of each hit (misses get row 0; nothing shades them)."""
    row = np.zeros(len(hits.kind), np.int64)
    tri = hits.kind == TRIANGLE
    row[tri] = table.triangle_row[hits.index[tri]]
    if hits.instance is not None:
        on = tri & (hits.instance >= 0)
        row[on] = table.instance0 + hits.instance[on]
    sphere, plane = hits.kind == SPHERE, hits.kind == PLANE
    row[sphere] = table.sphere0 + hits.index[sphere]
    row[plane] = table.plane0 + hits.index[plane]
    return row


def hit_objects(table: ObjectTable, hits) -> np.ndarray:
    """(N, OBJECT_COLUMNS) the Object Info row of each hit."""
    return np.take(table.values, hit_rows(table, hits), axis=0)
