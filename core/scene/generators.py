"""Procedural meshes that scene files can ask for by name, so no large mesh lives in git.

Each generator is deterministic: the same parameters give the same arrays on every machine.
"""
from __future__ import annotations

import math

import numpy as np

from ..checks import flag, is_whole, number, positive_int, vec3, whole
from ..errors import SceneError
from ..limits import (
    MAX_COORDINATE,
    MAX_GENERATED_TRIANGLES,
    MAX_SEED,
    MAX_SPHERE_RINGS,
    MAX_SPHERE_SEGMENTS,
    MAX_TERRAIN_OCTAVES,
    MAX_TERRAIN_RESOLUTION,
)


def terrain(size=20.0, resolution=709, height=1.5, octaves=6, seed=1, center=(0, 0, 0)):
    """A rolling height field: a (resolution × resolution) vertex grid over size × size.

    The height is a sum of `octaves` sine waves with directions and phases from `seed`,
    each twice the frequency and half the amplitude of the previous one; normals are the
    analytic gradient, so shading is smooth. 2·(resolution − 1)² triangles: 709 gives
    1,002,528.
    """
    size = number(size, "terrain: size", low=0, low_open=True, high=MAX_COORDINATE)
    res = whole(resolution, "terrain: resolution", low=2, high=MAX_TERRAIN_RESOLUTION)
    height = number(height, "terrain: height")
    octaves = positive_int(octaves, "terrain: octaves", high=MAX_TERRAIN_OCTAVES)
    c = vec3(center, "terrain: center")
    rng = np.random.default_rng(whole(seed, "terrain: seed", low=0, high=MAX_SEED))
    angles = rng.uniform(0, 2 * math.pi, octaves)
    phases = rng.uniform(0, 2 * math.pi, octaves)
    axis = np.linspace(-size / 2, size / 2, res)
    x, y = np.meshgrid(axis, axis, indexing="xy")
    z = np.zeros_like(x)
    dzdx = np.zeros_like(x)
    dzdy = np.zeros_like(x)
    for k in range(octaves):
        freq = 2 * math.pi / size * 1.7 * 2 ** k
        amp = height / 2 ** k
        kx, ky = freq * math.cos(angles[k]), freq * math.sin(angles[k])
        arg = kx * x + ky * y + phases[k]
        z += amp * np.sin(arg)
        dzdx += amp * kx * np.cos(arg)
        dzdy += amp * ky * np.cos(arg)
    vertices = np.stack([x, y, z], axis=-1).reshape(-1, 3) + c
    normals = np.stack([-dzdx, -dzdy, np.ones_like(z)], axis=-1).reshape(-1, 3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    uvs = np.stack([(x + size / 2) / size, (y + size / 2) / size], axis=-1).reshape(-1, 2)
    return vertices, _grid_triangles(res, res), normals, uvs


def _grid_triangles(cols: int, rows: int) -> np.ndarray:
    """Two counter-clockwise triangles (seen from +z) per grid cell."""
    i = np.arange(rows - 1)[:, None] * cols + np.arange(cols - 1)[None, :]
    i = i.reshape(-1)
    a, b, c, d = i, i + 1, i + cols, i + cols + 1
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int32)


def uv_sphere(center=(0, 0, 0), radius=1.0, segments=64, rings=32, smooth=True):
    """A latitude/longitude sphere: 2·segments·(rings − 1) triangles, outward winding."""
    c = vec3(center, "uv_sphere: center")
    r = number(radius, "uv_sphere: radius", low=0, low_open=True, high=MAX_COORDINATE)
    seg = whole(segments, "uv_sphere: segments", low=3, high=MAX_SPHERE_SEGMENTS)
    rings = whole(rings, "uv_sphere: rings", low=2, high=MAX_SPHERE_RINGS)
    smooth = flag(smooth, "uv_sphere: smooth")
    theta = np.linspace(0, math.pi, rings + 1)            # from the north pole down
    phi = np.linspace(0, 2 * math.pi, seg + 1)
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
    # Make the seam and the poles exact: sin(π) and sin(2π) are 1e-16, not 0, which
    # would leave cracks and a pinhole that rays aimed at those vertices slip through.
    n[:, -1] = n[:, 0]
    n[0] = (0.0, 0.0, 1.0)
    n[-1] = (0.0, 0.0, -1.0)
    normals = n.reshape(-1, 3)
    uvs = np.stack([ph / (2 * math.pi), 1 - th / math.pi], -1).reshape(-1, 2)
    cols = seg + 1
    tris = []
    for ring in range(rings):
        top = ring * cols + np.arange(seg)
        bottom = top + cols
        if ring > 0:                                      # the top row is a fan at the pole
            tris.append(np.stack([top, bottom, top + 1], 1))
        if ring < rings - 1:
            tris.append(np.stack([top + 1, bottom, bottom + 1], 1))
    triangles = np.concatenate(tris).astype(np.int32)
    return c + r * normals, triangles, (normals if smooth else None), uvs


def box(center=(0, 0, 0), size=(1, 1, 1)):
    """An axis-aligned box, 12 outward-facing triangles, flat normals (4 vertices per face)."""
    c = vec3(center, "box: center")
    s = np.abs(vec3(size, "box: size")) / 2
    if np.any(s == 0):
        raise SceneError(f"box: size must be non-zero on every axis, got {(2 * s).tolist()}")
    verts, tris = [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            corners = []
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[v] = sign, du, dv
                corners.append(p)
            base = len(verts)
            verts.extend(corners)
            quad = [[0, 1, 2], [0, 2, 3]] if sign > 0 else [[0, 2, 1], [0, 3, 2]]
            tris.extend([[base + a, base + b, base + q] for a, b, q in quad])
    return c + np.array(verts) * s, np.array(tris, dtype=np.int32), None, None


GENERATORS = {"terrain": terrain, "uv_sphere": uv_sphere, "box": box}


def _whole_or(value, default: int) -> int:
    return value if is_whole(value) and value > 0 else default


def triangle_count(generator: str, params: dict) -> int:
    """The triangles `generator` would make from `params`, counted without making them
    (a parameter out of range counts as its default: the generator itself refuses it)."""
    if generator == "terrain":
        res = min(_whole_or(params.get("resolution"), 709), MAX_TERRAIN_RESOLUTION)
        return 2 * (res - 1) ** 2
    if generator == "uv_sphere":
        seg = min(_whole_or(params.get("segments"), 64), MAX_SPHERE_SEGMENTS)
        rings = min(_whole_or(params.get("rings"), 32), MAX_SPHERE_RINGS)
        return 2 * seg * (rings - 1)
    return 12 if generator == "box" else 0


def check_generated_total(objects: list) -> None:
    """The triangles of every generated object together, before any is made: each
    generator's own limits bound one object, and six terrains at theirs (50 M triangles,
    about 7 GB) in a 1 KB file ran past a minute."""
    counts = [(i, o["generator"], triangle_count(o["generator"], o.get("params", {})))
              for i, o in enumerate(objects) if o.get("type") == "generated"]
    total = sum(n for _, _, n in counts)
    if total > MAX_GENERATED_TRIANGLES:
        largest = max(counts, key=lambda c: c[2])
        raise SceneError(f"the generated objects make {total:,} triangles together, more "
                         f"than the {MAX_GENERATED_TRIANGLES:,} a scene may generate "
                         f"({len(counts)} objects; the largest, objects[{largest[0]}] "
                         f"({largest[1]}), makes {largest[2]:,}); lower their resolution, "
                         f"segments or rings, or generate fewer")
