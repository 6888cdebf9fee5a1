"""The world as a light (core/scene/world_light.py): known answers for a constant world and
for an environment map, sky shadows, the world's ray visibility, and both back ends alike."""
import math

import numpy as np
import pytest

import core
from core.scene.emitters import scene_lights
from core.scene.environment import EnvironmentTexture
from core.scene.world_light import WorldLight
from core.wavefront.plan import make_plan
from core_helpers import top_down_camera

ALBEDO = 0.8


def floor_scene(world, *spheres, pixels=16, size=4.0):
    scene = core.Scene()
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1),
                    material=core.Material(diffuse=(ALBEDO,) * 3))
    for center, radius in spheres:
        scene.add_sphere(center=center, radius=radius,
                         material=core.Material(diffuse=(ALBEDO,) * 3))
    scene.camera = top_down_camera(size=size, pixels=pixels)
    scene.world = world
    return scene


def render(scene, **settings):
    settings.setdefault("threads", 1)
    return core.render(scene, core.RenderSettings(**settings)).image[..., :3]


def flat_texture(radiance, height=16, width=32, strength=1.0, **mapping):
    pixels = np.broadcast_to(np.asarray(radiance, np.float64), (height, width, 3)).copy()
    return EnvironmentTexture(core.ImageTexture(pixels=pixels), strength=strength, **mapping)


def test_a_constant_world_gives_a_white_furnace_its_exact_answer():
    """Unoccluded, cosine-weighted samples of a constant L make ρ/π ∫ L cos = ρ L exactly."""
    L = np.array([0.5, 0.25, 1.5])
    image = render(floor_scene(core.World(color=L, lighting="light")), samples=1,
                   world_samples=4)
    assert np.allclose(image, ALBEDO * L, rtol=1e-6, atol=0)     # float32 film


def test_a_constant_environment_map_lights_like_its_colour():
    """Luminance-CDF samples of a map of one colour (strength 2) converge on ρ · 2L."""
    world = core.World(texture=flat_texture((0.3, 0.3, 0.3), strength=2.0), lighting="light")
    image = render(floor_scene(world), samples=16, world_samples=16)
    assert image.mean() == pytest.approx(ALBEDO * 0.6, rel=0.01)


def test_a_rotated_map_is_sampled_through_its_mapping():
    """A Mapping node's rotation and scale change the sampled directions, not the answer
    of a map of one colour (the Jacobian |det M| / |M d|³ balances a scale)."""
    matrix = np.diag([1.0, 2.0, 0.5]) @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    world = core.World(texture=flat_texture((0.5, 0.5, 0.5), matrix=matrix), lighting="light")
    image = render(floor_scene(world), samples=16, world_samples=16)
    assert image.mean() == pytest.approx(ALBEDO * 0.5, rel=0.01)


def patch_texture(theta_deg, phi_deg, radiance=200.0, height=64, width=128):
    """A dark map with one bright pixel whose centre is at (θ, φ) (z up, φ from +X)."""
    pixels = np.zeros((height, width, 3))
    row = int(theta_deg / 180 * height)
    u = (math.pi - math.radians(phi_deg)) / (2 * math.pi)
    col = int(u * width) % width
    pixels[row, col] = radiance
    # The pixel's solid angle, and its centre's direction: an equivalent sun.
    t0, t1 = math.pi * row / height, math.pi * (row + 1) / height
    omega = (math.cos(t0) - math.cos(t1)) * 2 * math.pi / width
    theta = math.pi * (row + 0.5) / height
    phi = math.pi - 2 * math.pi * (col + 0.5) / width
    toward = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                       math.cos(theta)])
    return core.ImageTexture(pixels=pixels), radiance * omega, toward


def test_a_small_bright_patch_lights_like_an_equivalent_sun():
    """A map's one bright pixel (radiance L over solid angle Ω, bilinear spreading it over
    its neighbours) lights a floor as a sun of strength L·Ω from the pixel's direction;
    measured at three directions: 0.9993 of the sun's (the bilinear spread over
    neighbours of other cosines and solid angles), so 0.5 % is asked."""
    image, strength, toward = patch_texture(40, 30)
    world = core.World(texture=EnvironmentTexture(image), lighting="light")
    lit = render(floor_scene(world), samples=16, world_samples=16).mean()
    sun = floor_scene(core.World())
    sun.add_light(core.SunLight(direction=tuple(-toward), strength=strength))
    expected = render(sun, samples=1).mean()
    assert expected == pytest.approx(ALBEDO / math.pi * strength * toward[2], rel=1e-6)
    assert lit == pytest.approx(expected, rel=0.005)


def test_a_sphere_over_the_floor_casts_the_sky_shadow_of_its_solid_angle():
    """Under a constant world, the floor point right under a sphere of radius r centred h
    above it loses the sphere's cap of half-angle asin(r/h), whose cosine-weighted share
    of the hemisphere is (r/h)²: L_out = ρ L (1 − (r/h)²)."""
    r, h = 1.0, 2.0
    scene = floor_scene(core.World(color=(1, 1, 1), lighting="light"), ((0, 0, h), r),
                        pixels=1, size=1e-3)
    scene.camera = core.Camera(position=(0, 0, 0.5), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=1e-4, width=1,
                               height=1)
    value = render(scene, samples=64, world_samples=64).mean()
    assert value == pytest.approx(ALBEDO * (1 - (r / h) ** 2), rel=0.01)
    assert value < ALBEDO * 0.8


def test_a_black_world_is_no_light_and_changes_nothing():
    sun = floor_scene(core.World(), ((0, 0, 1), 0.5))
    sun.add_light(core.SunLight(direction=(0.3, 0.2, -1), strength=3.0))
    before = render(sun, samples=4)
    for world in (core.World(color=(0, 0, 0), lighting="light"),
                  core.World(texture=flat_texture((0, 0, 0)), lighting="light")):
        sun.world = world
        assert not any(isinstance(light, WorldLight)
                       for light in (scene_lights(sun)[i]
                                     for i in make_plan(sun, core.RenderSettings()).lit_lights))
        assert np.array_equal(render(sun, samples=4), before)


def test_the_world_visibility_switches():
    world = core.World(color=(0.5, 0.5, 0.5), lighting="light", visible_diffuse=False)
    assert render(floor_scene(world), samples=1).max() == 0.0     # lights nothing
    scene = floor_scene(core.World(color=(0.5, 0.5, 0.5), lighting="light",
                                   visible_camera=False), size=40.0)
    scene.planes.clear()
    assert render(scene, samples=1).max() == 0.0                  # the camera sees black
    scene.world.visible_camera = True
    assert render(scene, samples=1).min() == pytest.approx(0.5)


def test_ambient_lighting_stays_the_default():
    world = core.World(color=(0.5, 0.5, 0.5))
    assert world.lighting == "ambient"
    assert render(floor_scene(world), samples=1) == pytest.approx(ALBEDO * 0.5)
    with pytest.raises(core.SceneError, match="lighting"):
        core.World(lighting="sky")


@pytest.mark.parametrize("kind", ["colour", "map", "mapped"])
def test_both_back_ends_agree(kind, monkeypatch):
    pixels = np.random.default_rng(3).random((8, 16, 3)) ** 4 * 5
    texture = {"colour": None,
               "map": EnvironmentTexture(core.ImageTexture(pixels=pixels), strength=1.5),
               "mapped": EnvironmentTexture(core.ImageTexture(pixels=pixels),
                                            offset=(0.1, 0, 0))}[kind]
    world = core.World(color=(0.4, 0.5, 0.6), texture=texture, lighting="light")
    scene = floor_scene(world, ((0, 0, 1), 0.7), pixels=12)
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images.append(render(scene, samples=2, world_samples=5))
    assert np.allclose(images[0], images[1], rtol=1e-9, atol=1e-12)
    assert images[0].max() > 0


@pytest.mark.parametrize("roughness", [0.3, 0.7])
def test_the_world_light_adds_no_highlight_to_rough_metal(roughness):
    """The world lights the diffuse lobe only: the rough lobe sees the world through its
    glossy rays, so a GGX highlight from the world light would count it twice. A black-
    diffuse rough metal under a world that lights must look as under one that does not."""
    def metal_plane(world_lights: bool):
        scene = core.Scene()
        metal = scene.add_material(core.Material(diffuse=0.0, reflect=0.9,
                                                 roughness=roughness))
        scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=metal)
        scene.world = core.World(color=(0.6, 0.7, 0.9), lighting="light",
                                 visible_diffuse=world_lights)
        scene.camera = core.Camera.look_at(eye=(0, -3, 2), target=(0, 0, 0), width=24,
                                           height=16)
        return core.render(scene, core.RenderSettings(samples=2, glossy_samples=4)).image
    lit, unlit = metal_plane(True), metal_plane(False)
    assert unlit[..., :3].max() > 0.05              # the glossy rays do see the world
    np.testing.assert_allclose(lit, unlit, atol=1e-6)
