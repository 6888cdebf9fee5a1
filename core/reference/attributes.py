"""Mesh colour attributes at hits, for shader programs that read them (IN_ATTRIBUTE)."""
from __future__ import annotations

import numpy as np

from .accel import TRIANGLE


def vertex_colors(meshes) -> np.ndarray:
    """Every mesh's per-vertex colours, in the order Geometry stacks the vertices."""
    parts = [m.colors if m.colors is not None else np.zeros((len(m.vertices), 3))
             for m in meshes]
    return np.concatenate(parts) if parts else np.zeros((0, 3))


def hit_colors(stages, hits, kernel=None) -> np.ndarray | None:
    """The colour attribute at each hit, or None when no material reads one. `kernel` is the
    compiled back end's interpolation (core/kernels/nodes.py), in place of NumPy's."""
    table = stages.table
    if not table.reads_attribute:
        return None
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
