"""The film keeps only the passes asked for (issue 13, item 7) and a render can be
cancelled while its geometry is built (item 6)."""
import numpy as np
import pytest

import core
from core.wavefront.film import OPTIONAL_PASSES, Film
from core_helpers import three_spheres

BACKENDS = ("numpy", "numba")


def render_on(backend, monkeypatch, scene, settings, **kwargs):
    monkeypatch.setenv("WHITTED_BACKEND", backend)
    return core.render(scene, settings, **kwargs)


@pytest.mark.parametrize("backend", BACKENDS)
def test_colour_only_film_gives_the_same_image_as_the_full_film(backend, monkeypatch):
    scene = three_spheres(24, 18)
    settings = core.RenderSettings(samples=2, max_depth=4, threads=1,
                                   adaptive_threshold=0.05, max_samples=8)
    full = render_on(backend, monkeypatch, scene, settings)
    bare = render_on(backend, monkeypatch, scene, settings, passes=())
    assert np.array_equal(bare.image, full.image)
    assert set(bare.passes) == {"samples"}
    assert np.array_equal(bare.passes["samples"], full.passes["samples"])
    assert bare.stats["refined_pixels"] == full.stats["refined_pixels"] > 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_each_pass_asked_for_equals_the_full_films(backend, monkeypatch):
    scene = three_spheres(16, 12)
    settings = core.RenderSettings(samples=1, max_depth=4, threads=1)
    full = render_on(backend, monkeypatch, scene, settings)
    for name in OPTIONAL_PASSES:
        one = render_on(backend, monkeypatch, scene, settings, passes=[name])
        keys = set(one.passes) - {"samples"}
        assert keys == ({"direct", "reflection", "refraction"} if name == "effects"
                        else {name})
        for key in keys:
            assert np.array_equal(one.passes[key], full.passes[key]), key


def test_a_colour_only_film_holds_20_bytes_a_pixel():
    film = Film((0, 0, 100, 50), passes=())
    held = sum(a.nbytes for a in (film.rgba, film.samples, film.depth, film.normal,
                                  film.branches, film.rays))
    assert held == 20 * 100 * 50


@pytest.mark.parametrize("passes", [["alpha"], "depht", [3], 7])
def test_unknown_passes_are_a_clear_error(passes):
    with pytest.raises(core.SettingsError, match="pass"):
        core.render(three_spheres(8, 6), core.RenderSettings(samples=1), passes=passes)


def test_cancel_while_building_the_geometry_traces_nothing():
    scene = three_spheres(16, 12)
    scene.add_mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2]]))
    polls = []

    def cancel():
        polls.append(1)
        return True

    result = core.render(scene, core.RenderSettings(samples=1, threads=1), cancel=cancel)
    assert result.stats["cancelled"]
    assert result.stats["rays"].get("camera", 0) == 0
    assert len(polls) == 1          # the first poll, before the first mesh, stopped it
    assert not result.image.any()


def test_a_mesh_in_embree_pieces_gives_the_same_hits_and_polls_between_them(monkeypatch):
    from core.reference import accel
    from core.embree import bvh
    from core.scene.generators import uv_sphere
    scene = core.Scene()
    v, t, n, uv = uv_sphere((0, 0, 0), 1.0, 32, 16, True)
    scene.add_mesh(v, t, normals=n, uvs=uv)
    rng = np.random.default_rng(3)
    o = rng.normal(size=(2000, 3)) * 3
    d = -o / np.linalg.norm(o, axis=1, keepdims=True) + rng.normal(size=(2000, 3)) * 0.2
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    whole = accel.Geometry(scene).intersect(o, d, np.full(len(o), np.inf))
    monkeypatch.setattr(bvh, "BVH_PIECE", 100)
    polls = []
    pieces = accel.Geometry(scene, cancel=lambda: polls.append(1) and False)
    split = pieces.intersect(o, d, np.full(len(o), np.inf))
    assert len(t) > 900 and whole.found.sum() > 1000
    assert np.array_equal(split.index, whole.index)
    assert np.array_equal(split.t, whole.t)
    pieces = -(-len(t) // 100)
    assert len(polls) == 2 * pieces + 2     # Embree pieces, normals pieces, two more steps
