"""The thin-lens camera (depth of field): rays through the aperture meet on the plane of
focus, the aperture is a disk or a polygon, an out-of-focus point spreads into the circle
of confusion geometry predicts, both back ends agree, and the adaptive sampler sees it."""
import math

import numpy as np
import pytest

import core
from core.scene.camera import aperture_point
from core.kernels.compiled import NumbaStages
from core.reference.stages import NumpyStages
from test_backends import both, close

LENS = dict(aperture_radius=0.3, focus_distance=4.0)


def lens_camera(**kw):
    args = dict(eye=(0, -6, 1), target=(0, 0, 1), width=24, height=16, fov_y=40.0, **LENS)
    args.update(kw)
    return core.Camera.look_at(**args)


def glowing_sphere(center, radius=0.05, camera=None):
    scene = core.Scene()
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(1, 1, 1)))
    scene.add_sphere(center=center, radius=radius, material=glow)
    scene.camera = camera
    return scene


@pytest.mark.parametrize("blades", [0, 5])
@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_both_back_ends_trace_the_same_lens_rays(projection, blades):
    cam = lens_camera(projection=projection, ortho_height=3.0, aperture_blades=blades,
                      aperture_rotation=20.0, clip_start=0.5)
    ref, fast = both(glowing_sphere((0, 0, 1), camera=cam))
    pixels = np.arange(cam.width * cam.height)
    for spp, stage in ((1, 0), (4, 0), (9, 2)):
        a, b = ref.camera_rays(pixels, spp, stage), fast.camera_rays(pixels, spp, stage)
        close(a.o, b.o)
        close(a.d, b.d)
        close(a.tmax, b.tmax)
        assert np.array_equal(a.key, b.key)


def test_the_rays_of_one_film_point_meet_on_the_plane_of_focus():
    cam = lens_camera()
    n = 500
    rng = np.random.default_rng(1)
    px, py = np.full(n, 7.3), np.full(n, 11.6)
    o, d, _ = cam.generate_rays(px, py, rng.uniform(size=n), rng.uniform(size=n))
    t = (cam.focus_distance - (o - cam.position) @ cam.forward) / (d @ cam.forward)
    meet = o + t[:, None] * d
    assert np.ptp(meet, axis=0).max() < 1e-9
    po, pd, _ = cam.generate_rays(px[:1], py[:1])
    pinhole = po[0] + pd[0] * cam.focus_distance / (pd[0] @ cam.forward)
    assert np.allclose(meet[0], pinhole)
    offsets = o - cam.position
    assert np.abs(offsets @ cam.forward).max() < 1e-12        # the aperture is in the lens plane
    assert np.linalg.norm(offsets, axis=1).max() <= cam.aperture_radius * (1 + 1e-12)
    assert np.linalg.norm(offsets, axis=1).max() > 0.9 * cam.aperture_radius


def test_the_round_aperture_is_sampled_uniformly_and_the_polygon_has_its_corners():
    rng = np.random.default_rng(2)
    u, v = rng.uniform(size=200_000), rng.uniform(size=200_000)
    x, y = aperture_point(u, v, 0, 0.0)
    r2 = x * x + y * y
    assert r2.max() <= 1 + 1e-12 and abs(r2.mean() - 0.5) < 0.005   # uniform disk: E[r²] = ½
    blades, turn = 6, math.radians(15)
    step = 2 * math.pi / blades
    x, y = aperture_point(u, v, blades, turn)
    # Cycles' polygon: edge k faces the angle turn + k·step, corners lie half a step on.
    for k in range(blades):
        normal = turn + k * step
        assert (x * math.cos(normal) + y * math.sin(normal)).max() <= math.cos(step / 2) + 1e-9
    far = np.hypot(x, y) > 0.99                                       # only near the corners
    corner = np.round((np.arctan2(y[far], x[far]) - turn) / step - 0.5) % blades
    assert set(corner.astype(int).tolist()) == set(range(blades))
    # Uniform over the polygon: E[r²] = (2 + cos(2π/n)) / 6 for circumradius 1.
    assert abs((x * x + y * y).mean() - (2 + math.cos(step)) / 6) < 0.003


def blur_radius_px(image):
    """Radius of a uniform disk with the image's second moment of brightness."""
    w = image[..., :3].sum(axis=2)
    ys, xs = np.indices(w.shape) + 0.5
    total = w.sum()
    cx, cy = (w * xs).sum() / total, (w * ys).sum() / total
    r2 = (w * ((xs - cx) ** 2 + (ys - cy) ** 2)).sum() / total
    return math.sqrt(2 * r2)


def test_an_out_of_focus_point_spreads_into_the_circle_of_confusion():
    """A point at depth z seen through an aperture A focused at f spreads over a disk of
    radius A·|1/f − 1/z| on the view plane at distance 1: a known answer. The sphere's own
    disk and the pixel's box add their second moments (a uniform disk of radius s: s²/2,
    a pixel: 1/6), so the measured radius is √(R² + s² + 1/3)."""
    cam = core.Camera.look_at(eye=(0, 0, 0), target=(0, 1, 0), width=64, height=64, fov_y=30,
                              aperture_radius=0.5, focus_distance=5.0)
    settings = core.RenderSettings(samples=64, threads=1)
    pixels_per_unit = cam.height / 2 / cam.view_half_extent[1]
    radius = 0.15
    for z in (10.0, 3.0, 5.0):
        image = core.render(glowing_sphere((0, z, 0), radius=radius, camera=cam),
                            settings).image
        blur = 0.5 * abs(1 / 5.0 - 1 / z) * pixels_per_unit
        own = radius / math.sqrt(z * z - radius * radius) * pixels_per_unit
        expected = math.sqrt(blur ** 2 + own ** 2 + 1 / 3)
        assert blur_radius_px(image) == pytest.approx(expected, rel=0.05), z


def test_the_plan_names_depth_of_field_only_with_an_aperture():
    settings = core.RenderSettings()
    scene = glowing_sphere((0, 0, 1), camera=lens_camera())
    plan = core.wavefront.plan.make_plan(scene, settings)
    assert plan.depth_of_field and "depth of field" in plan.summary()
    scene.camera = lens_camera(aperture_radius=0.0)
    assert not core.wavefront.plan.make_plan(scene, settings).depth_of_field


def test_the_adaptive_sampler_refines_a_blurred_edge():
    """The blur of a defocused sphere's edge is noise within a pixel; the pixels of that
    band get more samples, which pixels beside a sharp edge would not."""
    def refined(aperture):
        cam = core.Camera.look_at(eye=(0, -6, 0), target=(0, 0, 0), width=48, height=48,
                                  fov_y=30, aperture_radius=aperture, focus_distance=2.0)
        scene = glowing_sphere((0, 0, 0), radius=0.8, camera=cam)
        s = core.RenderSettings(samples=4, adaptive_threshold=0.05, max_samples=64, threads=1)
        return core.render(scene, s).passes["samples"] > 4
    sharp, blurred = refined(0.0), refined(0.25)
    assert blurred.sum() > 2 * sharp.sum()


@pytest.mark.parametrize("bad, phrase", [
    (dict(aperture_radius=-0.1), "aperture_radius"),
    (dict(focus_distance=0.0), "focus_distance"),
    (dict(aperture_blades=2), "aperture_blades"),
    (dict(aperture_blades=True), "aperture_blades"),
    (dict(aperture_rotation=math.nan), "aperture_rotation"),
])
def test_a_bad_lens_is_a_clear_error(bad, phrase):
    with pytest.raises(core.SceneError, match=phrase):
        lens_camera(**bad)


def test_the_lens_survives_a_scene_file(tmp_path):
    scene = glowing_sphere((0, 0, 1), camera=lens_camera(aperture_blades=7,
                                                         aperture_rotation=12.5))
    again = core.load_scene(core.save_scene(scene, tmp_path / "lens.json")).camera
    for key in ("aperture_radius", "focus_distance", "aperture_blades", "aperture_rotation"):
        assert getattr(again, key) == getattr(scene.camera, key)


def test_the_back_end_classes_are_the_ones_compared():
    assert issubclass(NumbaStages, NumpyStages)


def test_the_lens_noise_falls_with_the_sample_count():
    """Lens and pixel samples are paired at random per pixel: with a fixed pairing the
    estimate kept an error of its own that more samples did not remove (RMS 0.015 at 64,
    256 and 1024 samples on this scene), with the random one it falls as 1/√n."""
    scene = core.Scene()
    checker = scene.add_material(core.Material(texture=core.CheckerTexture(
        color1=(0.7, 0.6, 0.3), color2=(0.25, 0.3, 0.5), scale=4)))
    scene.add_mesh([[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]], [[0, 1, 2], [0, 2, 3]],
                   material=checker, uvs=[[0, 0], [1, 0], [1, 1], [0, 1]])
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=3.0))
    scene.camera = core.Camera.look_at(eye=(0, -2, 0.6), target=(0, 0, 0), width=24,
                                       height=24, fov_y=48, aperture_radius=0.2,
                                       focus_distance=2.088)

    def noise(spp):
        a, b = (core.render(scene, core.RenderSettings(samples=spp, seed=seed, threads=1))
                .image[..., :3] for seed in (0, 1))
        return float(np.sqrt(((a - b) ** 2).mean() / 2))
    low, high = noise(16), noise(256)
    assert high < 0.4 * low          # 1/√16 = 0.25 expected; a fixed pairing gives ~1


def test_whole_renders_through_the_lens_agree_on_both_back_ends(monkeypatch):
    scene = glowing_sphere((0, 0, 1), radius=0.6, camera=lens_camera(aperture_blades=6))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1))
    scene.add_light(core.PointLight(position=(2, -3, 4), power=800.0))
    settings = core.RenderSettings(samples=9, threads=1)
    images = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images[backend] = core.render(scene, settings).image
    assert images["numpy"][..., :3].mean() > 0.05
    assert np.allclose(images["numpy"], images["numba"], rtol=1e-6, atol=1e-6)
