"""The Nishita sky (core/scene/nishita.py, nishita_model.py): its bake, its sun, its known
behaviour, bad settings, and both back ends alike on a scene it lights."""
import math
import time

import numpy as np
import pytest

import core
from core.scene import nishita_data as D
from core.scene.nishita import (NishitaParameters, nishita_sky, sky_xyz, sun_disc, sun_light,
                                xyz_to_rgb)
from core.scene.nishita_model import optical_depth, sky_lut, sun_pixels
from core.scene.sun_disc import SunDisc

SUN_UP = NishitaParameters(sun_elevation=math.radians(20), sun_rotation=math.radians(40))


def unit(*v):
    v = np.asarray(v, np.float64).reshape(-1, 3)
    return v / np.linalg.norm(v, axis=1)[:, None]


def towards(elevation_deg, rotation_deg):
    e, r = math.radians(elevation_deg), math.radians(rotation_deg)
    return unit(math.cos(e) * math.sin(r), math.cos(e) * math.cos(r), math.sin(e))


def test_the_bake_is_finite_non_negative_and_quick():
    start = time.perf_counter()
    sky = nishita_sky(SUN_UP)
    took = time.perf_counter() - start
    pixels = sky.texture.image.pixels
    assert pixels.shape == (512, 1024, 3)
    assert np.all(np.isfinite(pixels)) and pixels.min() >= 0 and pixels.max() > 0
    print(f"BAKE {took:.3f} s")
    assert took < 3.0           # 0.6-1.2 s measured on 2 shared cores at load 4


def test_the_sky_is_brighter_towards_the_sun_and_black_deep_under_the_horizon():
    sky = nishita_sky(SUN_UP).texture
    near, far, zenith = sky.radiance(np.concatenate([towards(25, 40), towards(25, 220),
                                                     towards(90, 0)]))
    assert near.sum() > 3 * far.sum() > 0 and zenith.sum() > 0
    assert zenith[2] > zenith[0]                  # Rayleigh: a blue zenith
    below = sky.radiance(unit([0.3, 0.2, -0.95], [0.9, 0.1, -0.45]))
    assert np.all(below == 0)                     # Cycles fades the ground out by z = -0.4


def test_the_sky_at_night_is_far_darker_and_has_no_sun():
    day = nishita_sky(SUN_UP)
    night = nishita_sky(NishitaParameters(sun_elevation=math.radians(-10)))
    assert night.sun is None
    assert night.texture.image.pixels.mean() < 1e-3 * day.texture.image.pixels.mean()


def test_the_lut_row_zero_is_the_horizon_and_mirrored_about_the_sun():
    lut = sky_lut(math.radians(10), 1.0, 1.0, 1.0, 1.0, size=(16, 32))
    assert np.array_equal(lut[:, :16], lut[:, 16:][:, ::-1])
    # Towards the sun (the middle columns) the horizon glows more than at the zenith row.
    assert lut[0, 15, 1] > lut[-1, 15, 1]


def test_denser_air_or_ozone_change_the_sky_as_the_physics_says():
    base = xyz_to_rgb(sky_xyz(towards(60, 220), sky_lut(math.radians(30), 1, 1, 1, 1), SUN_UP))
    no_air = xyz_to_rgb(sky_xyz(towards(60, 220), sky_lut(math.radians(30), 1, 0, 1, 1), SUN_UP))
    ozone = xyz_to_rgb(sky_xyz(towards(60, 220), sky_lut(math.radians(30), 1, 1, 1, 8), SUN_UP))
    assert no_air[0, 2] < 0.5 * base[0, 2]          # the blue is Rayleigh's
    assert ozone[0, 1] < base[0, 1]                 # ozone absorbs (most in the green-red)


def test_the_optical_depth_straight_up_is_the_scale_heights():
    """Straight up from sea level, ∫ e^{-h/H} dh over 60 km ≈ H (1 − e^{-60/H}): the
    Gauss-Laguerre rule gives that within 1 % for air and dust; ozone's tent integrates
    to 15 km."""
    depth = optical_depth(np.array([0.0, 0.0, D.EARTH_RADIUS]), np.array([0.0, 0.0, 1.0]))
    assert depth[0] == pytest.approx(8000 * (1 - math.exp(-60 / 8)), rel=0.01)
    assert depth[1] == pytest.approx(1200, rel=0.01)
    assert depth[2] == pytest.approx(15000, rel=0.05)


def test_the_sun_light_carries_the_disc_irradiance():
    """A high sun: the disc's radiance varies little from bottom to top, so its integral
    is about the mean edge radiance × limb darkening's mean (1 − 0.6/3 = 0.8) × its solid
    angle."""
    params = NishitaParameters(sun_elevation=math.radians(60), sun_intensity=2.0)
    disc = sun_disc(params, strength=0.5)
    light = sun_light(params, disc)
    bottom, top = sun_pixels(params.sun_elevation, params.disc_size, 1.0, 1.0, 1.0)
    omega = 2 * math.pi * (1 - math.cos(params.sun_size / 2))
    expected = xyz_to_rgb((bottom + top) / 2) * 0.8 * omega * 2.0 * 0.5
    assert np.allclose(light.color * light.strength, expected, rtol=0.01)
    assert np.allclose(light.direction, -params.sun_direction)
    centre = disc.radiance(unit(params.sun_direction))[0]
    assert np.allclose(centre, xyz_to_rgb((bottom + top) / 2) * 2.0 * 0.5)   # no darkening
    edge = params.sun_direction + 0.999 * params.sun_size / 2 * np.cross(
        params.sun_direction, (0, 0, 1)) / math.cos(params.sun_elevation)
    assert 0.4 * centre.sum() < disc.radiance(unit(edge))[0].sum() < 0.6 * centre.sum()
    assert sun_disc(NishitaParameters(sun_disc=False), 1.0) is None
    assert sun_disc(NishitaParameters(sun_elevation=math.radians(-1)), 1.0) is None
    # Cycles keeps a disc of size 0 at 0.0005 rad: the same irradiance (radiance is ∝ 1/Ω)
    tiny_params = NishitaParameters(sun_elevation=math.radians(60), sun_size=0.0)
    tiny = sun_light(tiny_params, sun_disc(tiny_params, 1.0))
    assert np.allclose(tiny.color, light.color / 2.0 / 0.5, rtol=0.01)


def test_a_disc_cut_by_the_horizon_shows_only_its_upper_part():
    params = NishitaParameters(sun_elevation=0.0, sun_size=math.radians(2))
    disc = sun_disc(params, 1.0)
    up, down = disc.radiance(unit([0, 1, 0.005], [0, 1, -0.005]))
    assert up.sum() > 0 and down.sum() == 0


@pytest.mark.parametrize("name, value", [("sun_elevation", math.nan), ("altitude", math.inf),
                                         ("air_density", -1.0), ("sun_size", math.nan),
                                         ("ozone_density", "much")])
def test_bad_settings_are_named(name, value):
    with pytest.raises(core.SceneError, match=name):
        NishitaParameters(**{name: value})
    with pytest.raises(core.SceneError, match="strength"):
        nishita_sky(SUN_UP, strength=math.nan)


def sun_scene(sky, roughness=None):
    scene = core.Scene()
    floor = core.Material(diffuse=(0.8,) * 3)
    if roughness is not None:
        floor = core.Material(diffuse=0, reflect=1.0, roughness=roughness)
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_sphere(center=(0, 0, 1), radius=0.7, material=core.Material(diffuse=(0.6, 0.4, 0.3)))
    scene.add_light(sky.sun)
    scene.world = core.World(texture=sky.texture, lighting="light", sun_disc=sky.disc)
    return scene


def test_both_back_ends_agree_under_a_nishita_sky_and_see_its_disc(monkeypatch):
    sky = nishita_sky(NishitaParameters(sun_elevation=math.radians(35),
                                        sun_size=math.radians(5)), strength=0.05,
                      size=(64, 128))
    scene = sun_scene(sky)
    # from below the floor's edge… the camera looks at the sun over the sphere: the disc
    # (5° here) fills the middle of a 10° view
    scene.camera = core.Camera.look_at(eye=(0, -3, 1.2), target=tuple(
        np.array([0, -3, 1.2]) + sky.disc.direction), width=16, height=12, fov_y=10)
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images.append(core.render(scene, core.RenderSettings(samples=2, world_samples=4,
                                                             threads=1)).image[..., :3])
    assert np.allclose(images[0], images[1], rtol=1e-9, atol=1e-12)
    centre = sky.disc.radiance(unit(sky.disc.direction))[0]
    assert np.allclose(images[0][6, 8], centre, rtol=0.05)      # ~limb-darkened at 0.1 r
    assert images[0][0, 0].sum() < 0.01 * centre.sum()          # the sky beside it


def test_a_rough_floor_shows_the_sun_once(monkeypatch):
    """A rough lobe's rays do not see the disc (its sun light adds the lobe's highlight),
    so the disc on or off in the world changes nothing on a rough mirror."""
    sky = nishita_sky(NishitaParameters(sun_elevation=math.radians(30)), strength=0.05,
                      size=(64, 128))
    scene = sun_scene(sky, roughness=0.3)
    scene.camera = core.Camera.look_at(eye=(0, 4, 2), target=(0, -1, 0), width=12, height=8,
                                       fov_y=60)
    with_disc = core.render(scene, core.RenderSettings(samples=2, threads=1)).image
    scene.world = core.World(texture=sky.texture, lighting="light")
    without = core.render(scene, core.RenderSettings(samples=2, threads=1)).image
    assert np.array_equal(with_disc, without)


def test_the_disc_round_trips_through_a_scene_file(tmp_path):
    disc = SunDisc(direction=(0, 1, 1), size=0.01, elevation=0.7, bottom=(1, 2, -0.1),
                   top=(2, 3, 0.5))
    scene = core.Scene()
    scene.world = core.World(sun_disc=disc)
    scene.camera = core.Camera.look_at(eye=(0, -3, 1), target=(0, 0, 0), width=4, height=3)
    path = tmp_path / "scene.json"
    core.save_scene(scene, str(path))
    back = core.load_scene(str(path)).world.sun_disc
    assert back.document() == disc.document()
    with pytest.raises(core.SceneError, match="sun disc: size"):
        SunDisc(direction=(0, 0, 1), size=0.0, elevation=1, bottom=(1, 1, 1), top=(1, 1, 1))
    with pytest.raises(core.SceneError, match="sun_disc"):
        core.World(sun_disc="sun")


def test_a_sun_with_an_angle_casts_a_penumbra_of_that_angle(monkeypatch):
    """A floor under a wide, high half-plane lit by a sun straight down with a 10° disc:
    under the plane's edge half the disc is hidden, so E/2; tan(5°)·h beyond it, all of
    it; as far inside, none. Both back ends alike."""
    h = 2.0
    scene = core.Scene()
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=core.Material(diffuse=(1.0,) * 3))
    quad = np.array([[-50, -50, h], [0, -50, h], [0, 50, h], [-50, 50, h]], float)
    scene.add_mesh(quad, np.array([[0, 1, 2], [0, 2, 3]]), material=core.Material(diffuse=0))
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=math.pi,
                                  angle=math.radians(10)))
    reach = h * math.tan(math.radians(5))
    scene.camera = core.Camera.look_at(eye=(0, 0, 1.0), target=(0, 0, 0), up=(0, 1, 0),
                                       width=3, height=1, projection="orthographic",
                                       ortho_height=2 * reach * 1.2 / 3)
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images.append(core.render(scene, core.RenderSettings(
            samples=1, area_samples=256, threads=1, adaptive_threshold=0)).image[0, :, 0])
    assert np.allclose(images[0], images[1], rtol=1e-9, atol=1e-12)
    print("PENUMBRA", images[0])
    inside, edge, outside = images[0]
    assert edge == pytest.approx(0.5, abs=0.03)
    assert inside < 0.08 and outside > 0.92
