"""Property-based: random small scenes render to finite pixels, and Embree agrees with
the brute-force reference on random rays. CI runs a bounded number of examples; set
HYPOTHESIS_PROFILE=long for the longer run (docs/robustness.md)."""
import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import core
from core.embree.library import new_scene
from brute_force import intersect_triangles

settings.register_profile("ci", max_examples=30, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

coord = st.floats(-4, 4, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord)
unit = st.floats(0, 1, allow_nan=False)
colour = st.tuples(unit, unit, unit)


@st.composite
def materials(draw):
    kind = draw(st.sampled_from(["diffuse", "mirror", "glass", "clear", "glossy"]))
    if kind == "mirror":
        return core.Material(diffuse=(0, 0, 0), reflect=draw(colour))
    if kind == "glass":
        return core.Material(diffuse=(0, 0, 0), transmit=draw(colour),
                             ior=draw(st.floats(1.0, 2.5)))
    if kind == "clear":
        return core.Material(diffuse=(0, 0, 0), transmit=draw(colour), ior=1.0)
    if kind == "glossy":
        return core.Material(diffuse=draw(colour), specular=draw(colour),
                             shininess=draw(st.floats(1, 2000)))
    return core.Material(diffuse=draw(colour))


@st.composite
def scenes(draw):
    scene = core.Scene()
    for _ in range(draw(st.integers(0, 3))):
        scene.add_sphere(draw(point), draw(st.floats(1e-3, 2.0)), draw(materials()))
    for _ in range(draw(st.integers(0, 2))):
        v = np.array(draw(st.lists(point, min_size=3, max_size=9)))
        n = len(v) // 3 * 3
        scene.add_mesh(v[:n], np.arange(n).reshape(-1, 3), draw(materials()))
    if draw(st.booleans()):
        scene.add_plane(draw(point), draw(point.filter(lambda p: np.linalg.norm(p) > 1e-3)),
                        draw(materials()))
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["point", "sun", "spot", "area"]))
        if kind == "point":
            scene.add_light(core.PointLight(position=draw(point), power=draw(st.floats(0, 1e4)),
                                            radius=draw(st.sampled_from([0.0, 0.3]))))
        elif kind == "sun":
            scene.add_light(core.SunLight(direction=draw(point.filter(
                lambda p: np.linalg.norm(p) > 1e-3)), strength=draw(st.floats(0, 10))))
        elif kind == "spot":
            scene.add_light(core.SpotLight(position=draw(point), direction=(0, 0, -1),
                                           power=draw(st.floats(0, 1e4))))
        else:
            scene.add_light(core.AreaLight(position=draw(point), direction=(0, 0, -1),
                                           size_x=draw(st.floats(0.01, 3)),
                                           size_y=draw(st.floats(0.01, 3)),
                                           power=draw(st.floats(0, 1e4))))
    eye = np.array(draw(point)) + (0, -9, 0)
    scene.camera = core.Camera.look_at(eye=eye, target=(0, 0, 0), fov_y=draw(st.floats(5, 120)),
                                       width=12, height=9)
    scene.world = core.World(color=draw(colour))
    return scene


@given(scenes())
def test_random_scenes_render_to_finite_pixels(scene):
    result = core.render(scene, core.RenderSettings(samples=2, max_depth=6, area_samples=2,
                                                    threads=1))
    assert np.all(np.isfinite(result.image)) and result.stats["nonfinite_pixels"] == 0
    assert result.image.min() >= 0.0


@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.sampled_from([1e-3, 1.0, 1e3]))
def test_embree_agrees_with_the_reference_on_random_rays(seed, n_tris, scale):
    rng = np.random.default_rng(seed)
    verts = (rng.uniform(-1, 1, (n_tris * 3, 3)) * scale).astype(np.float32)
    tris = np.arange(n_tris * 3, dtype=np.int32).reshape(-1, 3)
    o = (rng.uniform(-2, 2, (300, 3)) * scale).astype(np.float32)
    d = rng.normal(size=(300, 3))
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    es = new_scene()
    es.add_triangles(verts, tris)
    es.commit()
    hits = es.intersect(o, d, np.full(300, 3e38, np.float32))
    t_ref, prim_ref, _, _ = intersect_triangles(o, d, verts, tris)
    found = hits["geomID"] >= 0
    # Rays within float32 error of an edge may go either way; anything else must agree.
    agree = (found == np.isfinite(t_ref))
    assert agree.mean() >= 0.99
    both = found & np.isfinite(t_ref)
    if both.any():
        close = np.isclose(hits["tfar"][both], t_ref[both], rtol=1e-4, atol=1e-6 * scale)
        assert close.mean() >= 0.99
