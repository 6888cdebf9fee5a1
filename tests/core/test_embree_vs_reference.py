"""Embree (through core.reference.accel) agrees with the brute-force NumPy intersector."""
import numpy as np

import core
from core.reference.accel import Geometry
from brute_force import intersect_triangles


# Embree sees float32 data; the reference gets the same float32-rounded numbers, so any
# difference is the intersection arithmetic alone.
def as_float32(a):
    return a.astype(np.float32).astype(np.float64)


def random_mesh(rng, count=300):
    centres = rng.uniform(-2, 2, (count, 1, 3))
    verts = (centres + rng.normal(0, 0.4, (count, 3, 3))).reshape(-1, 3)
    return as_float32(verts), np.arange(3 * count).reshape(count, 3)


def random_rays(rng, n=3000):
    o = rng.uniform(-4, 4, (n, 3))
    target = rng.uniform(-1.5, 1.5, (n, 3))
    d = target - o
    return as_float32(o), as_float32(d / np.linalg.norm(d, axis=1, keepdims=True))


def test_embree_matches_reference_on_random_meshes():
    rng = np.random.default_rng(42)
    for trial in range(3):
        verts, tris = random_mesh(rng)
        o, d = random_rays(rng)
        scene = core.Scene()
        scene.add_mesh(verts, tris)
        hits = Geometry(scene).intersect(o, d, np.full(len(o), np.inf))
        t_ref, prim_ref, _, _ = intersect_triangles(o, d, verts, tris)
        got = hits.found
        assert got.sum() > 1000                       # the test must exercise real hits
        np.testing.assert_array_equal(got, prim_ref >= 0)
        np.testing.assert_array_equal(hits.index[got], prim_ref[got])
        np.testing.assert_allclose(hits.t[got], t_ref[got], rtol=1e-4)


def test_several_meshes_keep_their_own_triangle_numbers():
    rng = np.random.default_rng(7)
    parts = [random_mesh(rng, 50) for _ in range(3)]
    scene = core.Scene()
    for verts, tris in parts:
        scene.add_mesh(verts, tris)
    all_verts = np.concatenate([p[0] for p in parts])
    all_tris = np.concatenate([p[1] + 150 * i for i, p in enumerate(parts)])
    o, d = random_rays(rng, 2000)
    hits = Geometry(scene).intersect(o, d, np.full(len(o), np.inf))
    t_ref, prim_ref, _, _ = intersect_triangles(o, d, all_verts, all_tris)
    np.testing.assert_array_equal(np.where(hits.found, hits.index, -1), prim_ref)
