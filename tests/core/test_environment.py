"""The environment texture: Cycles' equirectangular orientation, seen by escaped camera,
reflection and refraction rays with its strength and Mapping, alike on both back ends."""
import math

import numpy as np
import pytest

import core
from core.scene.environment import EnvironmentTexture, equirectangular_lookup, equirectangular_uv


def columns_texture(width=8, height=4, strength=1.0, **mapping):
    """Each pixel a colour of its own: column in red, row in green."""
    ys, xs = np.indices((height, width))
    pixels = np.stack([xs / width, ys / height, np.full(xs.shape, 0.5)], axis=2)
    return EnvironmentTexture(core.ImageTexture(pixels=pixels), strength=strength, **mapping)


def test_the_orientation_is_cycles():
    d = np.array([[1, 0, 0], [0, 1, 0], [-1, 0, 0.0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    uv = equirectangular_uv(d)
    assert np.allclose(uv[:4], [[0.5, 0.5], [0.25, 0.5], [0.0, 0.5], [0.75, 0.5]])
    assert np.allclose(uv[4:, 1], [1.0, 0.0])
    assert np.allclose(equirectangular_uv(np.zeros((1, 3))), 0.0)


def test_pixel_centres_give_their_pixel_and_the_poles_do_not_wrap():
    env = columns_texture()
    h, w, _ = env.image.pixels.shape
    ys, xs = np.indices((h, w))
    uv = np.stack([(xs.ravel() + 0.5) / w, 1 - (ys.ravel() + 0.5) / h], axis=1)
    assert np.allclose(equirectangular_lookup(env.image.pixels, uv),
                       env.image.pixels.reshape(-1, 3))
    top = equirectangular_lookup(env.image.pixels, np.array([[0.3, 1.0], [0.3, 0.0]]))
    assert top[0, 1] == 0.0 and top[1, 1] == pytest.approx(3 / 4)   # rows 0 and 3, no blend


def scene_with(env, *materials, camera_target=(0, 1, 0)):
    scene = core.Scene()
    for i, m in enumerate(materials):
        scene.add_sphere(center=(0, 3 + 3 * i, 0), radius=1.0, material=m)
    scene.camera = core.Camera.look_at(eye=(0, 0, 0), target=camera_target, width=32,
                                       height=24, fov_y=50)
    scene.world = core.World(color=(0, 0, 0), texture=env)
    return scene


def centre(image):
    h, w = image.shape[:2]
    return image[h // 2 - 1:h // 2 + 1, w // 2 - 1:w // 2 + 1, :3].mean(axis=(0, 1))


def test_escaped_camera_rays_see_the_texture_with_its_strength():
    env = columns_texture(strength=2.5)
    settings = core.RenderSettings(samples=1, threads=1)
    image = core.render(scene_with(env, camera_target=(1, 0, 0)), settings).image
    # The four centre pixels straddle the +X direction: their rays average to +X's colour.
    cam = core.Camera.look_at(eye=(0, 0, 0), target=(1, 0, 0), width=32, height=24, fov_y=50)
    o, d, _ = cam.generate_rays(np.array([15.5, 16.5, 15.5, 16.5]),
                                np.array([11.5, 11.5, 12.5, 12.5]))
    assert np.allclose(centre(image), env.radiance(d).mean(axis=0), atol=1e-6)
    assert np.allclose(env.radiance(d) / 2.5, columns_texture().radiance(d))


def test_a_mirror_and_a_glass_sphere_show_the_environment():
    """The centre of a mirror sphere reflects what lies behind the camera (−Y), weighted
    by the mirror's reflectance; a clear glass sphere in a uniform environment shows it
    unchanged (what is not refracted through it is reflected off it, and both escape)."""
    env = columns_texture()
    settings = core.RenderSettings(samples=1, threads=1)
    mirror = core.Material(diffuse=(0, 0, 0), reflect=(0.8, 0.8, 0.8))
    image = core.render(scene_with(env, mirror), settings).image
    behind = env.radiance(np.array([[0.0, -1.0, 0.0]]))[0]
    assert np.allclose(centre(image), 0.8 * behind, rtol=0.02)
    uniform = EnvironmentTexture(core.ImageTexture(pixels=np.full((4, 8, 3), 0.3)))
    glass = core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5)
    image = core.render(scene_with(uniform, glass), settings).image
    assert np.allclose(image[..., :3], 0.3, rtol=0.01)


def test_the_mapping_turns_the_texture():
    """A Mapping of 90° about Z turns the lookup: looking at +Y sees what +X held."""
    turn = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1.0]])      # (x, y, z) → (y, −x, z)
    env = columns_texture(matrix=turn)
    plain = columns_texture()
    d = np.array([[0.0, 1.0, 0.0], [0.3, 0.2, 0.9]])
    assert np.allclose(env.radiance(d[:1]), plain.radiance(np.array([[1.0, 0, 0]])))
    assert np.allclose(env.radiance(d), plain.radiance(d @ turn.T))


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_both_back_ends_render_the_environment_alike(backend, monkeypatch):
    env = columns_texture(strength=1.7, matrix=np.diag([1.0, -1.0, 1.0]),
                          offset=np.array([0.1, 0.0, 0.2]))
    mirror = core.Material(diffuse=(0.2, 0.1, 0.1), reflect=(0.6, 0.6, 0.6))
    glass = core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.4)
    scene = scene_with(env, glass, mirror)
    settings = core.RenderSettings(samples=4, threads=1)
    monkeypatch.setenv("WHITTED_BACKEND", "numpy")
    ref = core.render(scene, settings).image
    monkeypatch.setenv("WHITTED_BACKEND", backend)
    ours = core.render(scene, settings).image
    assert ref[..., :3].mean() > 0.05
    assert np.allclose(ours, ref, rtol=1e-6, atol=1e-6)


def test_the_environment_survives_a_scene_file(tmp_path):
    np.save(tmp_path / "sky.npy", columns_texture().image.pixels)
    env = EnvironmentTexture(core.ImageTexture.from_file(str(tmp_path / "sky.npy")),
                             strength=3.0, matrix=np.diag([1.0, 2.0, 1.0]), offset=(0, 0, 1))
    scene = scene_with(env)
    again = core.load_scene(core.save_scene(scene, tmp_path / "env.json")).world.texture
    assert again.strength == 3.0
    assert np.array_equal(again.matrix, env.matrix) and np.array_equal(again.offset, env.offset)
    assert np.array_equal(again.image.pixels, env.image.pixels)


@pytest.mark.parametrize("bad, phrase", [
    (dict(strength=-1.0), "strength"),
    (dict(matrix=np.full((3, 3), math.nan)), "matrix"),
    (dict(offset=(0, 0)), "offset"),
])
def test_a_bad_environment_is_a_clear_error(bad, phrase):
    with pytest.raises(core.SceneError, match=phrase):
        columns_texture(**bad)
    with pytest.raises(core.SceneError, match="EnvironmentTexture"):
        core.World(texture="sky.hdr")


def test_the_environment_survives_a_bundle_even_made_from_pixels(tmp_path):
    """What the add-on sends to farm workers: an image from Blender may have no file."""
    env = columns_texture(strength=2.0, matrix=np.diag([1.0, -1.0, 1.0]))
    scene = scene_with(env)
    again = core.load_bundle(core.save_bundle(scene, tmp_path / "bundle")).world.texture
    assert again.strength == 2.0 and np.array_equal(again.matrix, env.matrix)
    assert np.array_equal(again.image.pixels, env.image.pixels)
