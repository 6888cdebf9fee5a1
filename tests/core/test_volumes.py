"""Homogeneous media (core/wavefront/volume.py, inscatter.py): known answers for
Beer–Lambert along camera and shadow rays, emission along a segment, and single
scattering of a point light against a numeric integral. Run with either back end
(WHITTED_BACKEND=numpy for the reference)."""
import math

import numpy as np
import pytest

import core
from core.scene.generators import box
from core.wavefront.plan import make_plan
from core_helpers import top_down_camera
from test_glass_shadows import FLOOR_ALBEDO, SUN, slab_scene

SIGMA = np.array([0.4, 1.0, 2.0])
THICKNESS = 0.5             # slab_scene's and absorbing_slab's


def absorbing_slab(volume, world=(1.0, 1.0, 1.0), ior=1.0):
    """A clear slab of THICKNESS holding `volume`, seen from above against the world."""
    scene = core.Scene()
    scene.world = core.World(color=world)
    glass = scene.add_material(core.Material(diffuse=0, transmit=1, ior=ior, volume=volume))
    vertices, triangles = box(center=(0, 0, 0), size=(2, 2, THICKNESS))[:2]
    scene.add_mesh(vertices, triangles, material=glass)
    scene.camera = top_down_camera(size=0.4, pixels=8, height=2.0)
    return scene


def mean_rgb(scene, **settings):
    settings = {"samples": 1, "threads": 1, **settings}
    result = core.render(scene, core.RenderSettings(**settings))
    return result.image[..., :3].reshape(-1, 3).mean(axis=0).astype(np.float64), result


def test_camera_rays_through_an_absorbing_slab_keep_exp_minus_sigma_d():
    rgb, result = mean_rgb(absorbing_slab(core.Volume(absorption=SIGMA)))
    assert rgb == pytest.approx(np.exp(-SIGMA * THICKNESS), rel=2e-6)
    assert result.stats["plan"]["volumes"] and not result.stats["plan"]["scattering"]


@pytest.mark.parametrize("mode", ["filtered", "opaque"])
def test_shadow_rays_through_absorbing_glass_keep_exp_minus_sigma_d(mode):
    """The sun's shadow rays cross the slab straight down: filtered glass passes
    (1 − F)² exp(−σ d); an IOR-1 one passes exp(−σ d) in either mode."""
    ior, F = (1.5, 0.04) if mode == "filtered" else (1.0, 0.0)
    scene = slab_scene(transmit=(1, 1, 1), ior=ior)
    scene.materials[1].volume = core.Volume(absorption=SIGMA)
    rgb, _ = mean_rgb(scene, transmissive_shadows=mode)
    unshadowed = FLOOR_ALBEDO / np.pi * SUN
    assert rgb == pytest.approx(unshadowed * (1 - F) ** 2 * np.exp(-SIGMA * THICKNESS),
                                rel=5e-6)


def test_emission_along_a_segment_is_e_times_one_minus_exp_over_sigma():
    emission = np.array([1.0, 2.0, 3.0])
    rgb, _ = mean_rgb(absorbing_slab(core.Volume(absorption=SIGMA, emission=emission),
                                     world=0.0))
    expected = emission * (1 - np.exp(-SIGMA * THICKNESS)) / SIGMA
    assert rgb == pytest.approx(expected, rel=2e-6)


def test_emission_without_absorption_is_e_times_d():
    rgb, _ = mean_rgb(absorbing_slab(core.Volume(emission=(1.0, 0.5, 0.0)), world=0.0))
    assert rgb == pytest.approx(np.array([1.0, 0.5, 0.0]) * THICKNESS, rel=2e-6, abs=1e-9)


# -- single scattering: a camera ray through world fog past a point light ------------------
LENGTH, HEIGHT, RADIUS, POWER = 4.0, 1.0, 0.05, 1000.0


def fog_scene(scattering, absorption, g):
    """One pixel looking along +x through World fog at a small black sphere, a point light
    beside the ray's middle: the fog is bounded by the camera, the light and the sphere."""
    scene = core.Scene()
    scene.world = core.World(volume=core.Volume(absorption=absorption, scattering=scattering,
                                                anisotropy=g))
    black = scene.add_material(core.Material(diffuse=0))
    scene.add_sphere(center=(LENGTH, 0, 0), radius=RADIUS, material=black)
    scene.add_light(core.PointLight(position=(LENGTH / 2, HEIGHT, 0), power=POWER))
    scene.camera = core.Camera(position=(0, 0, 0), forward=(1, 0, 0), up=(0, 0, 1),
                               projection="orthographic", ortho_height=1e-4, width=1,
                               height=1)
    return scene


def single_scattering_integral(scattering, absorption, g):
    """∫ σs e^(−σt x) p(θ) P/(4π r²) e^(−σt r) dx along the ray up to the sphere, by the
    trapezoid rule on 200 001 points."""
    extinction = scattering + absorption
    x = np.linspace(0, LENGTH - RADIUS, 200_001)
    r = np.hypot(x - LENGTH / 2, HEIGHT)
    cos = (LENGTH / 2 - x) / r         # the light's travel · the scattered ray's (+x)
    phase = (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * cos) ** 1.5)
    f = (scattering * np.exp(-extinction * x) * phase * POWER / (4 * math.pi * r * r)
         * np.exp(-extinction * r))
    return float(np.sum((f[1:] + f[:-1]) / 2 * np.diff(x)))


@pytest.mark.parametrize("g", [0.0, 0.6, -0.4])
def test_single_scattering_of_a_point_light_matches_the_integral(g):
    """64 samples × 64 steps: 4096 stratified equiangular distances; measured over 6
    seeds within 0.13 % of the integral at every g here. 8 steps (the default): within
    0.6 % at g = 0 and −0.4, up to 2.6 % at g = 0.6, whose forward lobe the equiangular
    distances do not follow: noise, not bias (the 6 seeds' mean is −1.0 %)."""
    expected = single_scattering_integral(0.3, 0.2, g)
    rgb, result = mean_rgb(fog_scene(0.3, 0.2, g), samples=64, volume_steps=64)
    assert rgb == pytest.approx(np.full(3, expected), rel=5e-3)
    assert result.stats["plan"]["scattering"]
    coarse, _ = mean_rgb(fog_scene(0.3, 0.2, g), samples=64, volume_steps=8)
    assert coarse == pytest.approx(np.full(3, expected), rel=3e-2 if g > 0 else 1e-2)


def test_a_shadowed_fog_gets_no_light_from_behind_an_opaque_wall():
    scene = fog_scene(0.3, 0.2, 0.0)
    wall = scene.add_material(core.Material(diffuse=0))
    vertices, triangles = box(center=(LENGTH / 2, HEIGHT / 2, 0), size=(2 * LENGTH, 0.01, 1))[:2]
    scene.add_mesh(vertices, triangles, material=wall)
    rgb, _ = mean_rgb(scene, samples=4)
    assert np.all(rgb == 0.0)


def test_no_volume_means_no_volume_stage():
    plan = make_plan(slab_scene(), core.RenderSettings())
    assert not plan.volumes and not plan.scattering


def test_a_volume_on_an_opaque_material_is_named_in_the_plan_notes():
    scene = slab_scene()
    scene.materials[0].volume = core.Volume(absorption=1.0)
    scene.materials[0].name = "floor"
    plan = make_plan(scene, core.RenderSettings())
    assert any("volume of floor not rendered" in n for n in plan.notes)


@pytest.mark.parametrize("field, value, message", [
    ("absorption", -1.0, "volume absorption"),
    ("scattering", (1, 2), "volume scattering"),
    ("emission", float("nan"), "volume emission"),
    ("anisotropy", 1.0, "volume anisotropy"),
])
def test_bad_volume_values_are_clear_errors(field, value, message):
    with pytest.raises(core.SceneError, match=message):
        core.Material(name="m", volume=core.Volume(**{field: value}))


def test_a_volume_must_be_a_volume():
    with pytest.raises(core.SceneError, match="world: volume must be a core.Volume"):
        core.World(volume={"absorption": 1})


def test_volume_steps_is_checked():
    with pytest.raises(core.SettingsError, match="volume_steps"):
        core.render(fog_scene(0.3, 0.2, 0.0), core.RenderSettings(volume_steps=0))


def glowing_glass_in_fog():
    """A glass ball holding a smaller absorbing, scattering, glowing ball, on a floor, in
    World fog lit by a spot and a soft point light: every medium path at once."""
    scene = core.Scene()
    scene.world = core.World(color=0.05, volume=core.Volume(scattering=0.05,
                                                            absorption=0.01, anisotropy=0.3))
    floor = scene.add_material(core.Material(diffuse=0.6))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    glass = scene.add_material(core.Material(diffuse=0, transmit=1, ior=1.5,
                                             volume=core.Volume(absorption=(0.1, 0.3, 0.6))))
    scene.add_sphere(center=(0, 0, 1), radius=1, material=glass)
    core_ = scene.add_material(core.Material(diffuse=0, transmit=1, ior=1.0, volume=core.Volume(
        absorption=(1.0, 0.2, 0.1), scattering=0.5, emission=(2.0, 0.5, 0.1))))
    scene.add_sphere(center=(0, 0, 1), radius=0.5, material=core_)
    scene.add_light(core.SpotLight(position=(2, -2, 4), direction=(-2, 2, -4), power=2000,
                                   spot_size=math.radians(40)))
    scene.add_light(core.PointLight(position=(-2, -1, 3), power=300, radius=0.2))
    scene.camera = core.Camera.look_at(eye=(0, -5, 2), target=(0, 0, 1), width=24,
                                       height=16, fov_y=50)
    return scene


def test_both_back_ends_agree_on_media(monkeypatch):
    from test_backends import RTOL, close, render_with
    settings = core.RenderSettings(samples=2, area_samples=4, threads=2, volume_steps=4)
    a = render_with("numpy", monkeypatch, glowing_glass_in_fog(), settings)
    b = render_with("numba", monkeypatch, glowing_glass_in_fog(), settings)
    assert a.stats["rays"] == b.stats["rays"]
    close(a.image, b.image, RTOL)
    assert a.image[..., :3].max() > 0.05


def test_volumes_round_trip_through_a_scene_file(tmp_path):
    scene = glowing_glass_in_fog()
    path = core.save_scene(scene, tmp_path / "fog.json")
    again = core.load_scene(path)
    assert again.world.volume.scattering == pytest.approx([0.05] * 3)
    assert again.world.volume.anisotropy == 0.3
    inner = again.materials[2].volume
    assert inner.emission == pytest.approx([2.0, 0.5, 0.1])
    assert inner.absorption == pytest.approx([1.0, 0.2, 0.1])


def test_a_bad_volume_in_a_scene_file_names_its_path(tmp_path):
    import json
    path = core.save_scene(glowing_glass_in_fog(), tmp_path / "fog.json")
    doc = json.loads(path.read_text())
    doc["world"]["volume"]["anisotropy"] = 2
    name = next(iter(doc["materials"]))
    doc["materials"][name]["volume"] = {"absorption": -1}
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError) as err:
        core.load_scene(path)
    assert "world.volume.anisotropy" in str(err.value)
    assert f"materials.{name}.volume.absorption" in str(err.value)


def test_the_command_line_takes_volume_steps(tmp_path):
    from core.cli.main import main
    path = core.save_scene(fog_scene(0.3, 0.2, 0.0), tmp_path / "fog.json")
    out = tmp_path / "fog.npy"
    assert main(["render", str(path), "-o", str(out), "--volume-steps", "3",
                 "--quiet"]) == 0
    assert np.load(out).max() > 0


def glass_ball(inner=None):
    """A glass ball (IOR 1.5) on a checker floor under a point light, optionally holding
    a smaller ball of the material `inner`."""
    scene = core.Scene()
    floor = scene.add_material(core.Material(texture=core.CheckerTexture(scale=4)))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    glass = scene.add_material(core.Material(diffuse=0, transmit=1, ior=1.5))
    scene.add_sphere(center=(0, 0, 1), radius=1, material=glass)
    if inner is not None:
        scene.add_sphere(center=(0.1, 0, 1.05), radius=0.5,
                         material=scene.add_material(inner))
    scene.add_light(core.PointLight(position=(2, -3, 5), power=1500))
    scene.camera = core.Camera.look_at(eye=(0, -5, 2), target=(0, 0, 1), width=24,
                                       height=16, fov_y=50)
    return scene


def test_a_boundary_without_surface_bends_and_reflects_nothing_inside_glass():
    """Blender's Volume-only material inside glass: its boundary takes the glass's index,
    so the picture is the glass ball's alone (an IOR-1 surface would refract there)."""
    settings = core.RenderSettings(samples=1, threads=1, transmissive_shadows="opaque")
    alone = core.render(glass_ball(), settings).image
    empty = core.render(glass_ball(core.Material(surface=False)), settings).image
    assert np.allclose(empty, alone, atol=1e-5)
    ior_one = core.render(glass_ball(core.Material(diffuse=0, transmit=1, ior=1.0)),
                          settings).image
    assert np.abs(ior_one - alone).max() > 0.05


def test_a_surfaceless_material_is_only_its_medium():
    m = core.Material(diffuse=0.5, emission=1.0, surface=False,
                      volume=core.Volume(absorption=1.0))
    assert np.all(m.diffuse == 0) and np.all(m.emission == 0) and np.all(m.transmit == 1)


def test_the_bundled_fog_scene_renders_alike_on_both_back_ends(monkeypatch):
    from core_helpers import ROOT
    from test_backends import RTOL, close, render_with
    scene = core.load_scene(ROOT / "scenes" / "fog_glass.json")
    scene.camera = scene.camera.with_resolution(32, 18)
    assert not scene.materials[2].surface and scene.world.volume.scatters
    settings = core.RenderSettings(samples=1, area_samples=2, threads=2, volume_steps=2)
    a = render_with("numpy", monkeypatch, scene, settings)
    b = render_with("numba", monkeypatch, scene, settings)
    close(a.image, b.image, RTOL)


def test_in_scattering_in_pieces_adds_up_to_the_same_picture():
    """chunk_size bounds the shadow rays of in-scattering too (pieces of segments)."""
    settings = core.RenderSettings(samples=1, threads=1, volume_steps=16, area_samples=2)
    whole = core.render(glowing_glass_in_fog(), settings).image
    small = core.render(glowing_glass_in_fog(), core.RenderSettings(
        samples=1, threads=1, volume_steps=16, area_samples=2, chunk_size=64)).image
    assert np.allclose(whole, small, rtol=1e-6, atol=1e-7)
