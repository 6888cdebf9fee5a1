"""The seed notes' worked examples and the basic intersection math, with hand-computed answers."""
import math

import numpy as np
import pytest

import core
from core.optics import (fresnel_dielectric, fresnel_schlick, normalize, reflect, refract,
                         total_internal_reflection)
from core.reference.shapes import plane_t, sphere_t


def test_seed_ray_direction_example():
    # The notes print z = -1.082, an arithmetic slip: -11 / 11.091 = -0.9918.
    d = normalize(np.array([[1.0, 2.0, -3.0]]) - np.array([[2.0, 1.0, 8.0]]))[0]
    np.testing.assert_allclose(d, [-0.0902, 0.0902, -0.9918], atol=5e-5)
    assert math.isclose(np.linalg.norm(d), 1.0, rel_tol=1e-12)


def test_camera_centre_ray_goes_to_target():
    cam = core.Camera.look_at(eye=(2, 1, 8), target=(1, 2, -3), width=101, height=101)
    o, d, _ = cam.generate_rays(np.array([50.5]), np.array([50.5]))
    np.testing.assert_allclose(d[0], [-0.0902, 0.0902, -0.9918], atol=5e-5)
    np.testing.assert_allclose(o[0], [2, 1, 8])


def test_sphere_hit_from_outside():
    t = sphere_t(np.array([[0.0, 0, -5]]), np.array([[0.0, 0, 1]]), np.zeros(3), 1.0,
                 np.array([np.inf]))
    assert t[0] == pytest.approx(4.0, abs=1e-12)


def test_sphere_hit_from_inside_takes_far_root():
    t = sphere_t(np.array([[0.0, 0, 0.5]]), np.array([[0.0, 0, 1]]), np.zeros(3), 1.0,
                 np.array([np.inf]))
    assert t[0] == pytest.approx(0.5, abs=1e-12)


def test_sphere_miss_and_behind():
    o = np.array([[0.0, 2, -5], [0.0, 0, 5]])
    d = np.array([[0.0, 0, 1], [0.0, 0, 1]])
    assert np.all(np.isinf(sphere_t(o, d, np.zeros(3), 1.0, np.full(2, np.inf))))


def test_sphere_oblique_hit_hand_computed():
    # Ray from (0, 0.6, -5) along +z meets the unit sphere where z = -sqrt(1 - 0.36) = -0.8.
    t = sphere_t(np.array([[0.0, 0.6, -5]]), np.array([[0.0, 0, 1]]), np.zeros(3), 1.0,
                 np.array([np.inf]))
    assert t[0] == pytest.approx(4.2, abs=1e-12)


def test_small_far_sphere_stays_precise():
    # A quadratic in the naive form loses every digit here; the stable form does not.
    t = sphere_t(np.array([[0.0, 0, 0]]), np.array([[0.0, 0, 1]]), np.array([0, 0, 1e6]),
                 1e-3, np.array([np.inf]))
    assert t[0] == pytest.approx(1e6 - 1e-3, rel=1e-12)


def test_plane_hit_and_parallel_ray():
    o = np.array([[0.0, 0, 2], [0.0, 0, 2], [0.0, 0, 2]])
    d = normalize(np.array([[0.0, 0, -1], [1.0, 0, 0], [1.0, 0, -1]]))
    t = plane_t(o, d, np.zeros(3), np.array([0.0, 0, 1]), np.full(3, np.inf))
    assert t[0] == pytest.approx(2.0)
    assert np.isinf(t[1])                          # parallel: never meets
    assert t[2] == pytest.approx(2 * math.sqrt(2))


def test_triangle_hit_through_embree_and_reference():
    from brute_force import intersect_triangles
    verts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    tris = np.array([[0, 1, 2]])
    o = np.array([[0.25, 0.25, 3.0], [0.75, 0.75, 3.0]])
    d = np.array([[0.0, 0, -1], [0.0, 0, -1]])
    t, prim, u, v = intersect_triangles(o, d, verts, tris)
    assert t[0] == pytest.approx(3.0) and prim[0] == 0
    assert (u[0], v[0]) == pytest.approx((0.25, 0.25))
    assert prim[1] == -1                            # outside the hypotenuse
    scene = core.Scene()
    scene.add_mesh(verts, tris)
    from core.reference.accel import Geometry
    hits = Geometry(scene).intersect(o, d, np.full(2, np.inf))
    assert hits.t[0] == pytest.approx(3.0) and hits.found.tolist() == [True, False]


def test_reflection_formula():
    d = normalize(np.array([[1.0, 0, -1]]))
    r = reflect(d, np.array([[0.0, 0, 1]]))
    np.testing.assert_allclose(r, normalize(np.array([[1.0, 0, 1]])), atol=1e-15)


def test_snell_law_direction():
    d = normalize(np.array([[1.0, 0, -1]]))          # 45° incidence
    t = refract(d, np.array([[0.0, 0, 1]]), np.array([1.5]))
    sin_t = t[0, 0]
    assert sin_t == pytest.approx(math.sin(math.pi / 4) / 1.5, rel=1e-12)
    assert t[0, 2] < 0


def test_fresnel_normal_incidence():
    assert fresnel_dielectric(np.array([1.0]), np.array([1.5]))[0] == pytest.approx(0.04)


def test_fresnel_air_to_glass_45():
    f = fresnel_dielectric(np.array([math.cos(math.pi / 4)]), np.array([1.5]))[0]
    assert f == pytest.approx(0.5 * (0.09201 ** 2 + 0.30334 ** 2), rel=1e-4)


def test_fresnel_glass_to_air_45_is_total_internal_reflection():
    cos_i, eta = np.array([math.cos(math.pi / 4)]), np.array([1 / 1.5])
    assert total_internal_reflection(cos_i, eta)[0]
    assert fresnel_dielectric(cos_i, eta)[0] == 1.0
    assert fresnel_schlick(cos_i, eta)[0] == 1.0


def test_index_one_changes_nothing():
    cos = np.linspace(0.0, 1.0, 11)
    assert np.all(fresnel_dielectric(cos, np.ones(11)) < 1e-15)
    d = normalize(np.array([[0.3, -0.2, -1.0]]))
    np.testing.assert_allclose(refract(d, np.array([[0.0, 0, 1]]), np.array([1.0])), d,
                               atol=1e-15)
