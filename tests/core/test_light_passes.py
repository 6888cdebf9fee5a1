"""Cycles' light passes (core/wavefront/light_passes.py): they sum to the image as Cycles
promises, each contribution lands where Cycles files it, both back ends agree, and they
cost nothing unless asked for."""
import numpy as np
import pytest

import core
from core.wavefront.film import OPTIONAL_PASSES, check_passes
from core.wavefront.light_passes import LIGHT_PASSES, safe_divide_even_color
from core_helpers import ROOT, pixel_centres_on_floor, three_spheres, top_down_camera
from test_backends import close, render_with, rough_metal_scene

LOBES = ("diffuse", "glossy", "transmission")


def recombined(p) -> np.ndarray:
    """Combined as Blender's compositor rebuilds it from the light passes."""
    total = p["emission"] + p["environment"] + p["volume_direct"] + p["volume_indirect"]
    for lobe in LOBES:
        total = total + (p[f"{lobe}_direct"] + p[f"{lobe}_indirect"]) * p[f"{lobe}_color"]
    return total


def render(scene, passes=("light",), **kw):
    kw.setdefault("threads", 1)
    return core.render(scene, core.RenderSettings(**kw),
                       passes=None if passes is None else list(passes))


def every_kind_scene():
    """Emission, an ambient world, a mirror, a Phong highlight, an IOR-1 surface, glass."""
    scene = core.Scene()
    scene.world = core.World(color=(0.2, 0.3, 0.4))
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0.7, 0.5, 0.3)))
    scene.add_sphere((-1.2, 0, 0.6), 0.6, core.Material(diffuse=(0, 0, 0),
                                                       reflect=(0.9, 0.8, 0.7)))
    scene.add_sphere((0, 0, 0.5), 0.5, core.Material(diffuse=(0.2, 0.6, 0.2),
                                                    specular=(0.5, 0.5, 0.5)))
    scene.add_sphere((1.2, 0, 0.6), 0.6, core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1),
                                                      ior=1.5))
    scene.add_sphere((0.5, 1.5, 1.5), 0.4, core.Material(diffuse=(0, 0, 0),
                                                      emission=(3.0, 1.0, 0.5)))
    scene.add_sphere((0, -1.1, 0.3), 0.3, core.Material(diffuse=(0, 0, 0),
                                                       transmit=(0.5, 0.9, 0.9), ior=1.0))
    scene.add_light(core.PointLight(position=(2, -2, 4), power=800.0))
    scene.camera = core.Camera.look_at(eye=(0, -6, 1.2), target=(0, 0, 0.6), width=48,
                                       height=32)
    return scene


def scenes():
    yield "three spheres", three_spheres(40, 30)
    yield "every kind", every_kind_scene()
    yield "rough metal", rough_metal_scene()
    for name in ("glass_stack", "fog_glass"):
        scene = core.load_scene(ROOT / "scenes" / f"{name}.json")
        scene.camera = scene.camera.with_resolution(48, 27)
        yield name, scene


@pytest.mark.parametrize("name,scene", list(scenes()), ids=lambda v: v
                         if isinstance(v, str) else "")
def test_light_passes_sum_to_the_image_as_cycles_promises(name, scene):
    result = render(scene, samples=2, area_samples=2, max_depth=6)
    p = result.passes
    assert set(LIGHT_PASSES) <= set(p)
    image = result.image[..., :3]
    assert np.abs(recombined(p) - image).max() <= 1e-5 * max(1.0, image.max())
    assert not np.any(p["diffuse_indirect"])     # no ray leaves a diffuse surface


def test_with_light_passes_the_image_is_the_same():
    scene = every_kind_scene()
    plain = render(scene, passes=(), samples=2)
    with_light = render(scene, samples=2)
    assert np.abs(plain.image - with_light.image).max() <= 1e-5
    assert plain.stats["rays"] == with_light.stats["rays"]


def test_each_contribution_lands_where_cycles_files_it():
    p = render(every_kind_scene(), samples=1).passes
    assert p["emission"].max() > 2.5              # the glowing ball, seen directly
    assert p["environment"].max() > 0            # the sky above the horizon
    assert p["glossy_direct"].max() > 0           # the highlight, the sky in the mirror
    assert p["glossy_indirect"].max() > 0         # the lit floor in the mirror
    assert p["transmission_indirect"].max() > 0   # the floor through the glass
    # the floor, alone: its colour is its albedo, its light the lamp's and the ambient
    floor = p["diffuse_color"][-1, 24]
    assert np.allclose(floor, (0.7, 0.5, 0.3), atol=1e-6)
    assert p["glossy_color"][-1, 24].max() == 0 and p["transmission_color"][-1, 24].max() == 0


def test_a_lone_diffuse_floor_is_diffuse_direct_times_its_albedo():
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0.6, 0.4, 0.2)))
    scene.add_light(core.PointLight(position=(0.5, 0.5, 3), power=500.0))
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    result = render(scene, passes=("light",), samples=1)
    p = result.passes
    assert np.allclose(p["diffuse_color"], (0.6, 0.4, 0.2), atol=1e-6)
    assert np.allclose(p["diffuse_direct"] * p["diffuse_color"], result.image[..., :3],
                       rtol=1e-5, atol=1e-7)
    # Divided by the albedo, the direct light is grey: the irradiance over π.
    d = p["diffuse_direct"]
    assert np.allclose(d[..., 0], d[..., 2], rtol=1e-5)
    for name in ("glossy_direct", "transmission_indirect", "emission", "environment"):
        assert not np.any(p[name]), name


def test_light_passes_are_kept_only_when_named():
    assert "light" not in check_passes(None)
    assert check_passes(None) == frozenset(OPTIONAL_PASSES)
    result = render(three_spheres(8, 6), passes=None, samples=1)
    assert "diffuse_direct" not in result.passes
    with pytest.raises(core.SettingsError, match="light"):
        check_passes(["lights"])


def test_safe_divide_even_color_keeps_grey_where_a_channel_is_black():
    out = safe_divide_even_color(np.array([[0.4, 0.0, 0.2]]), np.array([[0.5, 0.0, 0.25]]))
    assert np.allclose(out, [[0.8, 0.8, 0.8]])
    assert np.array_equal(safe_divide_even_color(np.ones((1, 3)), np.zeros((1, 3))),
                          np.zeros((1, 3)))


@pytest.mark.parametrize("name,scene", [s for s in scenes() if s[0] != "three spheres"],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_both_back_ends_agree_on_the_light_passes(name, scene, monkeypatch):
    pytest.importorskip("numba")
    settings = core.RenderSettings(samples=2, adaptive_threshold=0.05, max_samples=8,
                                   area_samples=2, threads=2)
    monkeypatch.setattr(core, "render", _with_light(core.render))
    a = render_with("numpy", monkeypatch, scene, settings)
    b = render_with("numba", monkeypatch, scene, settings)
    for key in LIGHT_PASSES:
        close(a.passes[key], b.passes[key], 1e-6)


def _with_light(render_fn):
    return lambda scene, settings: render_fn(scene, settings, passes=["light"])


def test_the_position_pass_is_the_first_hit_and_0_on_the_sky():
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material())
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    position = render(scene, passes=("position",), samples=1).passes["position"]
    xy = pixel_centres_on_floor(scene.camera)
    assert np.allclose(position[..., :2], xy, atol=1e-5)
    assert np.allclose(position[..., 2], 0.0, atol=1e-5)
    assert "position" not in render(scene, passes=None, samples=1).passes
    sky = core.Scene()
    sky.camera = scene.camera
    sky.add_sphere((0, 0, -3), 0.1, core.Material())
    assert np.count_nonzero(np.abs(render(sky, passes=("position",), samples=1)
                                   .passes["position"]).max(axis=2) == 0) > 200


def test_both_back_ends_agree_on_the_position_pass(monkeypatch):
    pytest.importorskip("numba")
    settings = core.RenderSettings(samples=2, adaptive_threshold=0.05, max_samples=8,
                                   threads=2)
    monkeypatch.setattr(core, "render", lambda scene, s, f=core.render: f(
        scene, s, passes=["position", "light"]))
    scene = every_kind_scene()
    a = render_with("numpy", monkeypatch, scene, settings)
    b = render_with("numba", monkeypatch, scene, settings)
    close(a.passes["position"], b.passes["position"], 1e-6)
    assert np.abs(a.passes["position"]).max() > 0


def test_a_target_renders_passes_still_sum_to_its_image():
    """Passes of fresh samples averaged as a target render does (core/integrator/target.py):
    Direct·Color mixes, then is divided again."""
    from core.integrator.target import combine
    scene = every_kind_scene()
    results = [render(scene, samples=n, seed=seed, area_samples=2)
               for n, seed in ((1, 0), (3, 1))]
    mixed = combine(results, [1, 3])
    image = mixed.image[..., :3]
    assert np.abs(recombined(mixed.passes) - image).max() <= 1e-5 * max(1.0, image.max())
    assert np.abs(mixed.passes["glossy_color"] - results[0].passes["glossy_color"]).max() > 0
