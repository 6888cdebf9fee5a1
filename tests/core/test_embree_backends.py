"""Both Embree backends give the reference's hits; the right one is picked for the process."""
import ctypes.util

import numpy as np
import pytest

from core.embree import library as embree
from brute_force import intersect_triangles

BACKENDS = ["embreex"] + (["embree3"] if ctypes.util.find_library("embree3") else [])


def random_soup(rng, n_tris=300, n_rays=4000):
    verts = rng.uniform(-1, 1, (n_tris * 3, 3)).astype(np.float32)
    tris = np.arange(n_tris * 3, dtype=np.int32).reshape(-1, 3)
    o = rng.uniform(-2, 2, (n_rays, 3)).astype(np.float32)
    d = rng.normal(size=(n_rays, 3))
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    return verts, tris, o, d


@pytest.mark.parametrize("backend", BACKENDS)
def test_backend_matches_the_brute_force_reference(backend, monkeypatch):
    monkeypatch.setenv("WHITTED_EMBREE", backend)
    rng = np.random.default_rng(7)
    verts, tris, o, d = random_soup(rng)
    scene = embree.new_scene()
    scene.add_triangles(verts, tris)
    scene.commit()
    far = np.full(len(o), 1e30, np.float32)
    hits = scene.intersect(o, d, far.copy())
    t_ref, prim_ref, _, _ = intersect_triangles(o, d, verts, tris)
    found = hits["geomID"] >= 0
    assert np.array_equal(found, np.isfinite(t_ref))
    assert found.sum() > 500
    assert np.array_equal(hits["primID"][found], prim_ref[found])
    assert np.allclose(hits["tfar"][found], t_ref[found], rtol=1e-5, atol=1e-6)
    # Occlusion up to just short of the closest hit: free; just beyond it: blocked.
    t_hit = np.where(found, hits["tfar"], 1.0).astype(np.float32)
    assert not scene.occluded(o[found], d[found], t_hit[found] * 0.999).any()
    assert scene.occluded(o[found], d[found], t_hit[found] * 1.001).all()
    assert not scene.occluded(o[~found], d[~found], far[~found]).any()


def test_embree3_is_chosen_when_the_process_already_links_it(monkeypatch):
    monkeypatch.delenv("WHITTED_EMBREE", raising=False)
    monkeypatch.setattr(embree, "loaded_embree3", lambda: "/usr/lib/libembree3.so.3")
    assert embree.backend_name() == "embree3"
    monkeypatch.setattr(embree, "loaded_embree3", lambda: None)
    assert embree.backend_name() == "embreex"


def test_forced_backend_must_be_known(monkeypatch):
    monkeypatch.setenv("WHITTED_EMBREE", "optix")
    with pytest.raises(RuntimeError, match="WHITTED_EMBREE must be one of"):
        embree.backend_name()
