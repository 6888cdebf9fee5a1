"""What shader programs read of a hit besides its geometry, as one per-hit values array
(core/nodes/codes.py HIT_COLUMNS): the mesh colour attribute (IN_ATTRIBUTE) and the Object
Info of the object the hit lies on (core/reference/object_table.py)."""
from __future__ import annotations

import numpy as np

from ..nodes import codes as c
from .accel import TRIANGLE
from .object_table import hit_objects, objects_of


def vertex_colors(meshes) -> np.ndarray:
    """Every mesh's per-vertex colours, in the order Geometry stacks the vertices."""
    parts = [m.colors if m.colors is not None else np.zeros((len(m.vertices), 3))
             for m in meshes]
    return np.concatenate(parts) if parts else np.zeros((0, 3))


def hit_values(stages, hits, kernel=None) -> np.ndarray | None:
    """(N, HIT_WIDTH) values at each hit, or None when no material reads any. `kernel` is
    the compiled back end's colour interpolation (core/kernels/nodes.py), in place of
    NumPy's."""
    table = stages.table
    if not (table.reads_attribute or table.reads_object):
        return None
    out = np.zeros((len(hits.kind), c.HIT_WIDTH))
    if table.reads_attribute:
        out[:, :3] = _hit_colors(stages, hits, kernel)
    if table.reads_object:
        out[:, c.OBJECT_COLUMN0:] = hit_objects(objects_of(stages.geometry), hits)
    return out


def _hit_colors(stages, hits, kernel) -> np.ndarray:
    table = stages.table
    if table.vertex_colors is None:
        table.vertex_colors = vertex_colors(stages.geometry.meshes)
    colors, triangles = table.vertex_colors, stages.geometry.triangles
    out = np.zeros((len(hits.kind), 3))
    if kernel is not None:
        kernel(hits.kind, hits.index, hits.u, hits.v, triangles, colors, TRIANGLE, out)
        return out
    tri = np.flatnonzero(hits.kind == TRIANGLE)
    corners = triangles[hits.index[tri]]
    b1, b2 = hits.u[tri][:, None], hits.v[tri][:, None]
    out[tri] = ((1.0 - b1 - b2) * colors[corners[:, 0]] + b1 * colors[corners[:, 1]]
                + b2 * colors[corners[:, 2]])
    return out
