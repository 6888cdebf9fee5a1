"""LuxCore, the second peer (bench/peers/luxcore.py), keeps Whitted's light units: a diffuse
plane under each kind of light, rendered by LuxCore in a process of its own, gives the
radiance Whitted and Cycles give, pixel by pixel. Skipped where pyluxcore is not installed.

    point of power P [W]:   L = ρ/π · P/(4π d²) · cosθ
    sun of strength S:      L = ρ/π · S · cosθ
    spot of power P:        the point light's L times the smoothstep of its cone
    world of radiance W:    L = ρ · W (nothing above the plane to shadow it)
"""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.peers import luxcore  # noqa: E402

pytestmark = pytest.mark.skipif(not luxcore.available(), reason="pyluxcore is not installed")

ALBEDO = 0.5
SIZE = 24


def plane_under(light=None, world=(0.0, 0.0, 0.0)) -> core.Scene:
    """A grey plane at z = 0 seen from 5 above, a little off the vertical, so that the
    image is lit unevenly and a flipped or shifted picture would not pass."""
    scene = core.Scene()
    grey = scene.add_material(core.Material(diffuse=(ALBEDO,) * 3))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=grey)
    if light is not None:
        scene.add_light(light)
    scene.world = core.World(color=world)
    scene.camera = core.Camera.look_at(eye=(0.4, -0.3, 5), target=(0, 0, 0), up=(0, 1, 0),
                                       fov_y=30, width=SIZE, height=SIZE)
    return scene


def floor_points(camera: core.Camera, sub: int = 1) -> np.ndarray:
    """Where rays through a sub x sub grid in each pixel meet z = 0: (H, W, sub², 3), row 0
    at the top. LuxCore's pixels are one-pixel boxes, as Whitted's: a pixel's value is the
    mean over its area, which the grid's mean stands for."""
    k = (np.arange(sub) + 0.5) / sub
    py, px, dy, dx = np.meshgrid(np.arange(camera.height), np.arange(camera.width), k, k,
                                 indexing="ij")
    o, d, _ = camera.generate_rays((px + dx).ravel(), (py + dy).ravel())
    t = -o[:, 2] / d[:, 2]
    return (o + t[:, None] * d).reshape(camera.height, camera.width, sub * sub, 3)


def point_radiance(p: np.ndarray, position, power: float) -> np.ndarray:
    to_light = np.asarray(position, float) - p
    d2 = np.einsum("...i,...i", to_light, to_light)
    cos = to_light[..., 2] / np.sqrt(d2)
    return ALBEDO / math.pi * power / (4 * math.pi * d2) * cos


def rendered(scene: core.Scene, spp: int = 16) -> np.ndarray:
    image, info, _ = luxcore.render_process(scene, 1, spp=spp, threads=1)
    assert image.shape == (SIZE, SIZE, 3)
    assert info["spp"] >= spp
    return image[..., 0]


def assert_close(image: np.ndarray, expected: np.ndarray, rel: float = 0.02) -> None:
    ratio = image / expected
    assert np.all(np.abs(ratio - 1) < rel), (
        f"LuxCore / formula from {ratio.min():.4f} to {ratio.max():.4f}")


def test_a_point_light_of_power_p_watts_gives_whitteds_radiance():
    light = core.PointLight(position=(0.5, 0.3, 2.0), power=100.0)
    scene = plane_under(light)
    expected = point_radiance(floor_points(scene.camera, 4), light.position, light.power)
    assert_close(rendered(scene), expected.mean(-1))


def test_a_sun_of_strength_s_gives_whitteds_radiance():
    direction = np.array([0.3, 0.5, -0.8])
    scene = plane_under(core.SunLight(direction=direction, strength=2.0))
    cos = -direction[2] / np.linalg.norm(direction)
    assert_close(rendered(scene), np.full((SIZE, SIZE), ALBEDO / math.pi * 2.0 * cos))


def test_a_spot_follows_whitteds_cone():
    spot = core.SpotLight(position=(0.2, 0.1, 2.0), direction=(0, 0, -1), power=100.0,
                          spot_size=math.radians(60), blend=0.5)
    scene = plane_under(spot)
    p = floor_points(scene.camera, 8)
    from_light = p - spot.position
    from_light /= np.linalg.norm(from_light, axis=-1, keepdims=True)
    theta = np.arccos(np.clip(from_light @ spot.direction, -1, 1))
    expected = (point_radiance(p, spot.position, spot.power)
                * luxcore.spot_profile(spot, theta)).mean(-1)
    image = rendered(scene, spp=256)     # enough samples per pixel for the cone's edge
    inside = expected > 0.05 * expected.max()
    assert inside.sum() > SIZE * SIZE / 4 and (~inside).sum() > 0
    # A texel of the cone's map is 0.09°: the ramp is drawn to within a per cent or two,
    # and beyond the cone nothing is lit.
    assert_close(image[inside], expected[inside], rel=0.03)
    assert np.all(image[expected == 0] < 1e-3 * expected.max())


def test_the_world_lights_the_plane_as_a_uniform_sky():
    scene = plane_under(world=(0.2, 0.3, 0.4))
    image, _, _ = luxcore.render_process(scene, 1, spp=64, threads=1)
    mean = image.reshape(-1, 3).mean(0)
    # Sampled, not delta light: within a few per cent at 64 samples.
    assert mean == pytest.approx(ALBEDO * np.array([0.2, 0.3, 0.4]), rel=0.03)


def test_a_scene_pickled_by_the_addon_is_read_as_this_processs_core():
    """The accuracy headline pickles the add-on's export, whose classes live under
    `whitted.core` in Blender; the worker must see them as its own `core` classes, or the
    converter's isinstance checks would miss the checker texture and the lights."""
    import pickle
    scene = plane_under(core.SunLight(direction=(0, 0, -1), strength=1.0))
    scene.materials[0].texture = core.CheckerTexture(color1=(1, 1, 1), color2=(0, 0, 0),
                                                     scale=2.0)
    text = pickle.dumps(scene, protocol=0)          # module names spelled out: c<module>\n
    assert b"(ccore.scene" in text
    as_addon = text.replace(b"ccore.", b"cwhitted.core.")
    import io
    read = luxcore._CoreUnpickler(io.BytesIO(as_addon)).load()
    assert isinstance(read, core.Scene)
    assert isinstance(read.materials[0].texture, core.CheckerTexture)
    assert isinstance(read.lights[0], core.SunLight)
