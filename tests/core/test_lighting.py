"""Known answers for light transport, in the units Cycles uses (DESIGN.md)."""
import math

import numpy as np
import pytest

import core
from core_helpers import pixel_centres_on_floor, top_down_camera

ALBEDO = 0.8


def lambert_floor_scene(light, camera):
    scene = core.Scene()
    floor = scene.add_material(core.Material(diffuse=(ALBEDO,) * 3))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_light(light)
    scene.camera = camera
    return scene


def render_rgb(scene, **settings):
    return core.render(scene, core.RenderSettings(samples=1, threads=1, **settings)).image


def test_lambert_plane_under_point_light_matches_formula():
    cam = top_down_camera(size=6.0, pixels=33)
    light_pos = np.array([0.3, -0.2, 1.0])
    image = render_rgb(lambert_floor_scene(core.PointLight(position=light_pos, power=1000.0),
                                           cam))
    xy = pixel_centres_on_floor(cam)
    to_light = light_pos - np.concatenate([xy, np.zeros(xy.shape[:2] + (1,))], axis=-1)
    d2 = (to_light ** 2).sum(-1)
    cos = to_light[..., 2] / np.sqrt(d2)
    expected = ALBEDO / math.pi * 1000.0 / (4 * math.pi * d2) * cos
    np.testing.assert_allclose(image[..., 0], expected, rtol=1e-4)
    # Straight under the light at 1 m: DESIGN.md's 20.264 (Cycles measured 20.248).
    assert ALBEDO / math.pi * 1000 / (4 * math.pi) == pytest.approx(20.264, abs=1e-3)


def test_lambert_plane_under_sun_matches_formula():
    direction = np.array([-1.0, 0.5, -2.0])
    image = render_rgb(lambert_floor_scene(core.SunLight(direction=direction, strength=3.0),
                                           top_down_camera()))
    cos = 2.0 / np.linalg.norm(direction)
    np.testing.assert_allclose(image[..., :3], ALBEDO / math.pi * 3.0 * cos, rtol=1e-4)


def test_spot_light_is_a_point_light_inside_its_cone_and_dark_outside():
    cam = top_down_camera(size=8.0, pixels=41)
    spot = core.SpotLight(position=(0, 0, 2), direction=(0, 0, -1), power=500.0,
                          spot_size=math.radians(60), blend=0.0)
    image = render_rgb(lambert_floor_scene(spot, cam))[..., 0]
    xy = pixel_centres_on_floor(cam)
    r = np.linalg.norm(xy, axis=-1)
    d2 = r ** 2 + 4
    angle = np.arctan2(r, 2)
    point = ALBEDO / math.pi * 500 / (4 * math.pi * d2) * (2 / np.sqrt(d2))
    inside = angle < math.radians(30) - 0.01
    outside = angle > math.radians(30) + 0.01
    np.testing.assert_allclose(image[inside], point[inside], rtol=1e-4)
    assert np.all(image[outside] == 0)


def test_small_area_light_far_away_approaches_a_point_light():
    cam = top_down_camera(size=2.0, pixels=9)
    area = core.AreaLight(position=(0, 0, 10), direction=(0, 0, -1), size_x=0.01,
                          power=1000.0)
    image = render_rgb(lambert_floor_scene(area, cam), area_samples=4)[..., 0]
    # An area light emits over a hemisphere with cosine falloff: straight below it gives
    # E = P/(π d²), four times a point light of the same power.
    expected = ALBEDO / math.pi * 1000 / (math.pi * 100)
    assert image[4, 4] == pytest.approx(expected, rel=1e-3)


def test_shadow_blocks_the_light_and_ambient_remains():
    cam = top_down_camera(size=2.0, pixels=9)
    scene = lambert_floor_scene(core.PointLight(position=(0, 0, 4), power=1000.0), cam)
    blocker = scene.add_material(core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_mesh(np.array([[-5.0, -5, 2], [5, -5, 2], [0, 5, 2]]), np.array([[0, 1, 2]]),
                   blocker)
    scene.camera = core.Camera(position=(0, 0, 1), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=2, width=9, height=9)
    scene.world = core.World(color=(0.1, 0.1, 0.1))
    image = render_rgb(scene)
    # Only the ambient term: world colour × albedo.
    np.testing.assert_allclose(image[..., :3], 0.1 * ALBEDO, rtol=1e-12)
    scene.lights[0].cast_shadow = False
    lit = render_rgb(scene)
    assert np.all(lit[..., 0] > 0.1 * ALBEDO + 1.0)


@pytest.mark.parametrize("depth", [0, 1, 5, 8])
def test_facing_mirrors_give_the_geometric_series(depth):
    scene = core.Scene()
    mirror = scene.add_material(core.Material(diffuse=(0, 0, 0), reflect=(0.9, 0.9, 0.9),
                                              emission=(1.0, 1.0, 1.0)))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mirror)
    scene.add_plane(point=(0, 0, 1), normal=(0, 0, -1), material=mirror)
    scene.camera = core.Camera(position=(0, 0, 0.5), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=1, width=4, height=4)
    # no error pass: its one-sample probes would trace rays of their own
    result = core.render(scene, core.RenderSettings(samples=1, max_depth=depth, cutoff=0.0,
                                                    threads=1), passes=("depth",))
    expected = sum(0.9 ** k for k in range(depth + 1))
    np.testing.assert_allclose(result.image[..., :3], expected, rtol=1e-6)
    assert result.stats["rays"]["reflection"] == 16 * depth


def test_glass_sphere_at_normal_incidence_splits_by_fresnel():
    """Looking through the centre of a glass sphere at a white emitter behind it."""
    scene = core.Scene()
    glass = scene.add_material(core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5))
    white = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(1, 1, 1)))
    scene.add_sphere((0, 0, 0), 1.0, glass)
    scene.add_plane((0, 0, -3), (0, 0, 1), white)
    scene.camera = core.Camera(position=(0, 0, 3), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=0.01, width=1, height=1)
    result = core.render(scene, core.RenderSettings(samples=1, max_depth=2, cutoff=0.0,
                                                    threads=1))
    # Two interfaces at normal incidence each pass 0.96; the reflections see the black world.
    assert result.image[0, 0, 0] == pytest.approx(0.96 ** 2, rel=1e-6)   # image is float32
