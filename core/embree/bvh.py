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


# Embree works in float32 and flushes denormals to zero: its barycentrics of a triangle
# 1e-10 across came out 0 (products of three coordinates underflow), and at 1e-20 it hit
# nothing. Meshes whose coordinates are all below this are handed to it scaled up.
SMALL_SCENE = 2.0 ** -4


def embree_scale(meshes) -> float:
    """The power of two that Embree's copy of the meshes and every ray's origin and length
    are multiplied by, so that the largest coordinate is in [1, 2): 1 for scenes of
    ordinary size. A power of two, so the scaling is exact in float32 and float64 and
    changes no result but those the underflow spoilt."""
    largest = max((float(np.abs(m.vertices).max(initial=0.0)) for m in meshes), default=0.0)
    if largest >= SMALL_SCENE or largest == 0.0:
        return 1.0
    return float(2.0 ** -np.floor(np.log2(largest)))


def add_to_embree(embree, mesh, first_triangle: int, tri_offsets: list, cancel,
                  scale: float = 1.0) -> None:
    """Hand a mesh to Embree in pieces of at most BVH_PIECE triangles, polling cancel
    before each, and note in tri_offsets where each piece (an Embree geometry) starts.
    Its vertices are multiplied by `scale` (embree_scale) in float64, then rounded."""
    vertices = (mesh.vertices * scale).astype(np.float32)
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
        cross = np.cross(v1 - v0, v2 - v0)
        # Scaled by each row's largest part first: the squared length of a triangle's
        # normal 1e-80 across underflows float64 (its normal came out 0: black).
        largest = np.abs(cross).max(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            normals[start:start + len(tris)] = np.nan_to_num(normalize(cross / largest))
    return normals
