"""Rough reflection and refraction (core/reference/glossy.py): a known answer (the GGX lobe's
albedo under a uniform sky), no cliff along a roughness sweep, a smooth surface still one
mirror ray, and the two back ends agreeing ray for ray."""
import json
import math

import numpy as np
import pytest

import core
from core.reference.glossy import sample_visible_normal, shadowing_over_masking
from core.scene.material import CheckerTexture
from core_helpers import top_down_camera


def ggx_albedo(alpha: float, cos_o: float, n: int = 1500) -> float:
    """∫ D·G2 / (4 cos_o) dωi over the hemisphere (F = 1), by the midpoint rule: what a
    white GGX mirror under a sky of radiance 1 reflects, independent of the sampler."""
    th = (np.arange(n) + 0.5) / n * (math.pi / 2)
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * (2 * math.pi)
    T, P = np.meshgrid(th, ph, indexing="ij")
    wi = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    wo = np.array([math.sqrt(1 - cos_o ** 2), 0.0, cos_o])
    h = wi + wo
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    a2 = alpha * alpha
    D = a2 / (math.pi * (h[..., 2] ** 2 * (a2 - 1) + 1) ** 2)
    lam = lambda c: 0.5 * (np.sqrt(1 + a2 * (1 - c * c) / (c * c)) - 1)
    G2 = 1 / (1 + lam(np.full_like(T, cos_o)) + lam(wi[..., 2]))
    f = D * G2 / (4 * cos_o)
    return float((f * np.sin(T)).sum() * (math.pi / 2 / n) * (math.pi / n))


@pytest.mark.parametrize("roughness,cos_o", [(0.3, 1.0), (0.7, 1.0), (0.7, 0.5), (1.0, 0.8)])
def test_the_lobe_sampler_integrates_to_the_ggx_albedo(roughness, cos_o):
    alpha = roughness ** 2
    n = 400_000
    rng = np.random.default_rng(1)
    wo = np.tile([math.sqrt(1 - cos_o ** 2), 0.0, cos_o], (n, 1))
    normal = np.tile([0.0, 0.0, 1.0], (n, 1))
    m = sample_visible_normal(wo, normal, np.full(n, alpha), rng.random(n), rng.random(n))
    wi = 2 * np.einsum("ij,ij->i", wo, m)[:, None] * m - wo
    g = shadowing_over_masking(wo[:, 2], wi[:, 2], np.full(n, alpha))
    estimate = np.where(wi[:, 2] > 0, g, 0.0).mean()
    assert estimate == pytest.approx(ggx_albedo(alpha, cos_o), abs=3e-3)


def furnace(roughness, size=8, glossy_samples=64):
    """A white rough mirror plane seen straight down under a sky of radiance 1."""
    scene = core.Scene()
    mirror = scene.add_material(core.Material(diffuse=0, reflect=1, roughness=roughness))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mirror)
    scene.world = core.World(color=(1, 1, 1))
    scene.camera = top_down_camera(pixels=size)
    return core.render(scene, core.RenderSettings(samples=4, threads=1,
                                                  glossy_samples=glossy_samples))


@pytest.mark.parametrize("roughness", [0.5, 1.0])
def test_a_rough_white_mirror_under_a_white_sky_reflects_the_ggx_albedo(roughness):
    result = furnace(roughness)
    # Mirror ambient: the plane's diffuse is black, so all it shows is the lobe's sky.
    assert result.image[..., :3].mean() == pytest.approx(ggx_albedo(roughness ** 2, 1.0),
                                                         abs=0.01)
    assert result.stats["rays"]["glossy"] > 0 and result.stats["rays"]["reflection"] == 0


def sphere_scene(roughness, size=32):
    scene = core.Scene()
    floor = scene.add_material(core.Material(texture=CheckerTexture(scale=2)))
    metal = scene.add_material(core.Material(diffuse=0, reflect=0.9, roughness=roughness))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_sphere(center=(0, 0, 1), radius=1, material=metal)
    scene.add_light(core.SunLight(direction=(-1, 1, -2), strength=3.0))
    scene.world = core.World(color=(0.3, 0.4, 0.6))
    scene.camera = core.Camera.look_at(eye=(0, -5, 1.5), target=(0, 0, 1), up=(0, 0, 1),
                                       fov_y=30, width=size, height=size)
    return scene


def test_the_reflection_changes_continuously_with_roughness():
    """Issue 14's cliff: 0.19 was a perfect mirror and 0.2 black with one highlight. The
    Reflection pass: the sun's own highlight in the lobe is direct light, and sharpens
    towards a point as the roughness falls."""
    roughness = [0.0, 0.05, 0.19, 0.2, 0.5]
    stats = []
    for r in roughness:
        image = core.render(sphere_scene(r), core.RenderSettings(
            samples=2, threads=1, glossy_samples=16)).passes["reflection"][8:24, 11:21, :3]
        stats.append((image.mean(), image.std()))
    means, stds = np.array(stats).T
    assert means.min() > 0.5 * means.max()         # nothing goes black
    # 0.19 → 0.2 changes the picture about as little as roughness changes.
    assert abs(means[2] - means[3]) < 0.01 and abs(stds[2] - stds[3]) < 0.01
    assert np.all(np.diff(stds) < 0.005)            # blurrier, never sharper, as r grows
    assert stds[0] - stds[-1] > 0.02


def test_roughness_zero_stays_one_mirror_ray():
    a = core.render(sphere_scene(0.0, 16), core.RenderSettings(samples=1, threads=1))
    assert a.stats["rays"]["glossy"] == 0
    assert 0 < a.stats["rays"]["reflection"] <= a.stats["rays"]["camera"]


def test_fewer_lobe_rays_where_the_lobe_carries_less():
    """A 4 % dielectric layer gets one ray per hit, a 90 % metal nearly all N."""
    def glossy_rays(**material):
        scene = core.Scene()
        m = scene.add_material(core.Material(diffuse=0, roughness=0.5, **material))
        scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=m)
        scene.world = core.World(color=(1, 1, 1))
        scene.camera = top_down_camera(pixels=4)
        return core.render(scene, core.RenderSettings(samples=1, threads=1, glossy_samples=16)
                           ).stats["rays"]["glossy"]
    assert glossy_rays(fresnel_reflect=1, ior=1.5) <= 16 * 2     # ceil(16 · 0.04) = 1
    assert glossy_rays(reflect=0.9) >= 16 * 12      # ceil(16 · 0.9) = 15, less those
    # that leave under the surface


def test_ior_near_zero_reflects_everything_like_a_metal():
    """Principled IOR 0 means F0 = 1: the layer is a white mirror, not black."""
    scene = core.Scene()
    m = scene.add_material(core.Material(diffuse=0, fresnel_reflect=1, ior=1e-3,
                                         roughness=0.5))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=m)
    scene.world = core.World(color=(1, 1, 1))
    scene.camera = top_down_camera(pixels=8)
    image = core.render(scene, core.RenderSettings(samples=4, threads=1,
                                                   glossy_samples=64)).image
    assert image[..., :3].mean() == pytest.approx(ggx_albedo(0.25, 1.0), abs=0.01)


def rough_glass_scene():
    scene = core.Scene()
    floor = scene.add_material(core.Material(texture=CheckerTexture(scale=3)))
    frosted = scene.add_material(core.Material(diffuse=0, transmit=(0.9, 0.95, 1),
                                               ior=1.45, roughness=0.3))
    layered = scene.add_material(core.Material(diffuse=(0.5, 0.1, 0.1), fresnel_reflect=1,
                                               roughness=0.4))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_sphere(center=(-0.6, 0, 0.6), radius=0.6, material=frosted)
    scene.add_sphere(center=(0.7, 0.3, 0.5), radius=0.5, material=layered)
    scene.add_light(core.PointLight(position=(2, -2, 4), power=500))
    scene.world = core.World(color=(0.2, 0.25, 0.3))
    scene.camera = core.Camera.look_at(eye=(0, -4, 1.5), target=(0, 0, 0.5), up=(0, 0, 1),
                                       fov_y=40, width=24, height=16)
    return scene


def test_rough_glass_and_layers_agree_between_back_ends(monkeypatch):
    settings = core.RenderSettings(samples=2, threads=1, glossy_samples=6)
    results = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        results.append(core.render(rough_glass_scene(), settings))
    a, b = results
    assert a.stats["rays"] == b.stats["rays"] and a.stats["rays"]["glossy"] > 0
    assert np.allclose(a.image, b.image, rtol=1e-6, atol=1e-6)
    assert np.isfinite(a.image).all()


def test_scene_files_carry_roughness_layers_and_the_new_knobs(tmp_path):
    from core.io.scenefile import load_scene_with_settings
    scene = rough_glass_scene()
    path = tmp_path / "rough.json"
    core.save_scene(scene, path)
    doc = json.loads(path.read_text())
    doc["render"] = {"glossy_samples": 5, "transmissive_shadows": "opaque"}
    path.write_text(json.dumps(doc))
    loaded, render = load_scene_with_settings(path)
    assert [m.roughness for m in loaded.materials] == [m.roughness for m in scene.materials]
    assert np.array_equal(loaded.materials[2].fresnel_reflect, (1, 1, 1))
    settings = core.RenderSettings(**render)
    assert settings.glossy_samples == 5 and settings.transmissive_shadows == "opaque"
    doc["render"] = {"glossy_samples": 257}
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError, match="glossy_samples"):
        load_scene_with_settings(path)
