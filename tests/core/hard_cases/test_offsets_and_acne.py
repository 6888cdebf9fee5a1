"""Spawn points and shadow rays: no acne, no self-hits, no leaks, at any distance."""
import numpy as np
import pytest

import core
from core.embree.library import new_scene
from core.wavefront.spawn import ORIGIN, SHADOW_END, offset_origin
from scenes import quad, render, top_down

SUN = 3.0


def lit_plane(offset):
    scene = core.Scene()
    c = (offset, offset, offset)
    v, t = quad(c, half=1.0)
    scene.add_mesh(v, t, core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_light(core.SunLight(direction=(-0.3, -0.2, -1.0), strength=SUN))
    scene.camera = top_down(c, size=1.8)
    return scene


@pytest.mark.parametrize("offset", [0.0, 1e3, 1e4])
def test_lit_plane_has_no_acne_far_from_the_origin(offset):
    """Shadow rays that hit their own surface darken random pixels ("acne"), more so as
    float32 spacing grows with the distance from the origin."""
    image = render(lit_plane(offset)).image[..., 0]
    cos = 1.0 / np.linalg.norm([-0.3, -0.2, -1.0])
    assert np.allclose(image, 0.5 / np.pi * SUN * cos, rtol=1e-5)


def test_a_fixed_epsilon_shows_the_acne_this_suite_looks_for():
    """The acne test can fail: with the textbook fixed epsilon (1e-5 scene units) the
    same plane 1e4 from the origin has self-shadowed pixels."""
    scene = lit_plane(1e4)
    image = core.render(scene, core.RenderSettings(samples=1, threads=1,
                                                   offset_epsilon=1e-5)).image[..., 0]
    cos = 1.0 / np.linalg.norm([-0.3, -0.2, -1.0])
    assert np.mean(~np.isclose(image, 0.5 / np.pi * SUN * cos, rtol=1e-5)) > 0.05


@pytest.mark.parametrize("scale_exp", [-6, -3, 0, 3, 6])
def test_spawned_rays_never_hit_their_own_triangle(scale_exp):
    """pbrt-v4's re-intersection test: rays leaving a triangle from points on it must not
    find that triangle again, whatever the magnitude of its coordinates."""
    rng = np.random.default_rng(scale_exp + 10)
    scale = 10.0 ** scale_exp
    for _ in range(10):
        tri = (rng.uniform(-1, 1, (3, 3)) * scale + rng.uniform(-1, 1, 3) * scale * 4)
        es = new_scene()
        es.add_triangles(tri.astype(np.float32), np.array([[0, 1, 2]], np.int32))
        es.commit()
        b = rng.dirichlet((1, 1, 1), 1000)
        p = b @ tri.astype(np.float32).astype(np.float64)
        ng = np.cross(tri[1] - tri[0], tri[2] - tri[0])
        ng /= np.linalg.norm(ng)
        d = rng.normal(size=(1000, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        side = np.sign(d @ ng)[:, None]
        o = offset_origin(p, ng * side)
        hits = es.intersect(o.astype(np.float32), d.astype(np.float32),
                            np.full(1000, 3e38, np.float32))
        assert (hits["geomID"] >= 0).sum() == 0


@pytest.mark.parametrize("where", [ORIGIN * 0.5, ORIGIN * 2.0])
def test_offset_on_both_sides_of_the_near_origin_switch(where):
    """Near the origin float32 ULPs are tiny, so W&B switch to a fixed step there; both
    regimes must leave the surface, by a distance that stays small."""
    p = np.array([[where, where, 0.0]])
    n = np.array([[0.0, 0.0, 1.0]])
    o = offset_origin(p, n)
    assert o[0, 2] > 0 and o[0, 2] < 1e-4
    assert np.allclose(o[0, :2], p[0, :2], rtol=1e-5)
    v, t = quad(half=1.0)
    es = new_scene()
    es.add_triangles(v.astype(np.float32), t)
    es.commit()
    d = np.array([[0.7, 0.0, 0.7141428]], np.float32)   # leaving at 45 degrees
    assert es.intersect(o.astype(np.float32), d, np.full(1, 3e38, np.float32))["geomID"][0] < 0


def test_grazing_camera_rays_on_a_plane():
    """Rays that meet a plane at 1e-4 radians still shade like every other point on it."""
    scene = core.Scene()
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=core.Material(diffuse=(1, 1, 1)))
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=1.0))
    scene.camera = core.Camera(position=(0, -10, 1e-3), forward=(0, 1, -1e-4), up=(0, 0, 1),
                               fov_y=1e-2, width=16, height=16)
    image = render(scene).image
    hit = image[..., 3] > 0
    assert hit.sum() > 0 and np.all(np.isfinite(image))
    assert np.allclose(image[hit][:, 0], 1 / np.pi, rtol=1e-6)


def test_thin_gap_between_occluder_and_receiver_leaks_no_light():
    """An occluder 1e-4 above a receiver must shadow it completely: offsets bigger than
    the gap would let shadow rays start above the occluder."""
    scene = core.Scene()
    v, t = quad(half=2.0)
    scene.add_mesh(v, t, core.Material(diffuse=(1, 1, 1)))
    v, t = quad(half=0.5, z=1e-4)
    scene.add_mesh(v, t, core.Material(diffuse=(0, 0, 0)))
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=1.0))
    # The camera sits in the gap, looking down at the receiver under the occluder.
    scene.camera = core.Camera(position=(0, 0, 5e-5), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=0.9, width=16, height=16)
    image = render(scene).image
    assert np.all(image[..., :3] == 0.0)


@pytest.mark.parametrize("beyond, lit", [(1e-3, True), (-1e-3, False)])
def test_shadow_rays_end_at_the_light(beyond, lit):
    """An occluder just beyond a point light casts nothing; one just before it, a full
    shadow. A fixed epsilon at the light end gets one of the two wrong at some scale."""
    scene = core.Scene()
    v, t = quad(half=2.0)
    scene.add_mesh(v, t, core.Material(diffuse=(1, 1, 1)))
    height = 2.0
    v, t = quad(half=0.5, z=height + beyond)
    scene.add_mesh(v, t, core.Material(diffuse=(0, 0, 0)))
    scene.add_light(core.PointLight(position=(0, 0, height), power=100.0))
    scene.camera = top_down(size=0.4, height=1.0, pixels=8)
    image = render(scene).image[..., 0]
    if lit:
        assert np.all(image > 0)
    else:
        assert np.all(image == 0)
    assert SHADOW_END < 1.0
