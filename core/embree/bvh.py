"""Handing triangle meshes to Embree so that Esc is seen while it happens.

embreex copies a mesh into Embree in one call that cannot be interrupted, at about 4 µs
of CPU a triangle here (about 4 s for the 1M-triangle terrain), and Embree's BVH build is
another such call. So a mesh goes over in pieces of BVH_PIECE triangles, each its own
Embree geometry, with cancel polled before each; the face normals are computed piece by
piece between polls too. Only the BVH build (Geometry's commit) is left whole.
"""
from __future__ import annotations

import numpy as np

from ..optics import normalize

# Triangles per Embree geometry: cancel is polled every quarter second or so.
BVH_PIECE = 1 << 16


class BuildCancelled(Exception):
    """cancel() turned True while the geometry was being built."""


def poll(cancel) -> None:
    if cancel is not None and cancel():
        raise BuildCancelled()


def add_to_embree(embree, mesh, first_triangle: int, tri_offsets: list, cancel) -> None:
    """Hand a mesh to Embree in pieces of at most BVH_PIECE triangles, polling cancel
    before each, and note in tri_offsets where each piece (an Embree geometry) starts."""
    vertices = mesh.vertices.astype(np.float32)
    triangles = mesh.triangles
    if len(triangles) <= BVH_PIECE:
        poll(cancel)
        embree.add_triangles(vertices, triangles)
        tri_offsets.append(first_triangle)
        return
    for start in range(0, len(triangles), BVH_PIECE):
        poll(cancel)
        # Each piece gets only the vertices it uses, with the same float32 values, so
        # edges shared across pieces stay watertight.
        used, local = np.unique(triangles[start:start + BVH_PIECE], return_inverse=True)
        embree.add_triangles(vertices[used], local.reshape(-1, 3))
        tri_offsets.append(first_triangle + start)


def face_normals(vertices: np.ndarray, triangles: np.ndarray, cancel) -> np.ndarray:
    """Unit face normals (0 for degenerate triangles), BVH_PIECE at a time between polls:
    for a million triangles this is seconds of NumPy."""
    normals = np.empty((len(triangles), 3))
    for start in range(0, len(triangles), BVH_PIECE):
        poll(cancel)
        tris = triangles[start:start + BVH_PIECE]
        v0, v1, v2 = (vertices[tris[:, k]] for k in range(3))
        with np.errstate(invalid="ignore", divide="ignore"):
            normals[start:start + len(tris)] = np.nan_to_num(
                normalize(np.cross(v1 - v0, v2 - v0)))
    return normals
