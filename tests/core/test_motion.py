"""Motion blur (core/scene/motion.py, core/integrator/shutter.py): the shutter's time slices,
their transforms, and the smeared image against the sharp instants it averages."""
import numpy as np
import pytest

import core
from core.integrator.render import render as render_instant
from core.integrator.shutter import slice_count, slice_samples
from core.scene.generators import uv_sphere
from core.scene.motion import Motion, interpolate, inverse_cdf

W, H = 64, 32


def translation(x, y=0.0, z=0.0):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def rotation_z(angle):
    m = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def moving_sphere_scene(x0=-1.5, x1=1.5):
    """A white sphere (radius 0.5, instanced) sliding from x0 to x1 over the shutter, seen
    by an orthographic camera under a sun, on black."""
    scene = core.Scene()
    white = scene.add_material(core.Material(diffuse=0.8, ambient=0.0))
    v, t, n, uv = uv_sphere(radius=0.5, segments=24, rings=12)
    mesh = scene.add_mesh(v, t, white, normals=n, uvs=uv)
    scene.add_instance(mesh, translation(0.0))
    scene.add_light(core.SunLight(direction=(0, 1, -0.3), strength=3.0))
    scene.camera = core.Camera(position=(0, -5, 0), forward=(0, 1, 0), up=(0, 0, 1),
                               projection="orthographic", ortho_height=2.0, width=W, height=H)
    scene.motion = Motion(times=[0.0, 1.0], instances={0: [translation(x0), translation(x1)]})
    return scene


def settings(**kw):
    base = dict(samples=8, time_samples=8, threads=2)
    base.update(kw)
    return core.RenderSettings(**base)


def sharp_at(scene, t, s):
    return core.render(scene.motion.scene_at(scene, t), s).image


def test_blur_is_the_mean_of_the_sharp_instants_it_samples():
    scene = moving_sphere_scene()
    blurred = core.render(scene, settings())
    times = scene.motion.slice_times(8)
    assert blurred.stats["time_slices"]["count"] == 8
    assert np.allclose(blurred.stats["time_slices"]["times"], (np.arange(8) + 0.5) / 8)
    sharp = [render_instant(scene.motion.scene_at(scene, t), settings(samples=1),
                            sample_block=(k, 8)).image for k, t in enumerate(times)]
    assert np.allclose(blurred.image, np.mean(sharp, axis=0), atol=1e-6)


def test_one_sample_slices_are_as_good_as_a_stratified_render():
    """Slices of one sample each take strata of the pixel's whole set (dealt out by
    core.sampling.stratum_stride, so that a sample's time is not its place in the pixel):
    on a shutter over which nothing in view moves, their error against a converged
    render is a stratified 8-sample render's, not a pixel-centre render's. Measured (fixed
    seeds, so these do not vary): 0.0037 for the slices; 0.0030 and 0.0034 for 8 stratified
    samples of seeds 0 and 1; 0.0055 for the pixel centres."""
    scene = moving_sphere_scene(0.0, 0.0)
    scene.motion = Motion(times=[0, 1], instances={0: [translation(0), translation(0)]},
                          camera=[camera_matrix(0.0), camera_matrix(1e-9)])
    assert scene.motion.moves
    blurred = core.render(scene, settings()).image
    assert core.render(scene, settings()).stats["time_slices"]["count"] == 8
    scene.motion = None
    rms = lambda a, b: float(np.sqrt(np.mean((a[..., :3] - b[..., :3]) ** 2)))  # noqa: E731
    reference = core.render(scene, settings(samples=256)).image
    stratified = max(rms(core.render(scene, settings(seed=s)).image, reference) for s in (0, 1))
    centred = rms(core.render(scene, settings(samples=1)).image, reference)
    assert rms(blurred, reference) < 1.3 * stratified
    assert rms(blurred, reference) < 0.8 * centred


def camera_matrix(x):
    """The orthographic test camera's camera-to-world matrix, moved by x."""
    m = np.eye(4)
    m[:3, :3] = np.column_stack([(1, 0, 0), (0, 0, 1), (0, -1, 0)])
    m[:3, 3] = (x, -5, 0)
    return m


def test_smear_covers_the_swept_path_and_keeps_the_mean():
    """Orthographic, a sun: each instant covers as many pixels as another, so the smeared
    image's mean is the sharp one's; the smear spans the path, thinner towards its ends."""
    scene = moving_sphere_scene()
    blurred = core.render(scene, settings(samples=32, time_samples=32)).image
    sharp = sharp_at(scene, 0.5, settings(samples=32))
    assert abs(blurred[..., :3].mean() / sharp[..., :3].mean() - 1) < 0.02
    row = blurred[H // 2, :, :3].mean(axis=1)
    lit = np.flatnonzero(row > 1e-3)
    # The path's x from -2 to 2 (centre ±1.5, radius 0.5) is the whole width of 4 units.
    assert lit[0] <= 2 and lit[-1] >= W - 3
    sharp_row = sharp[H // 2, :, :3].mean(axis=1)
    assert np.count_nonzero(sharp_row > 1e-3) < W // 3     # the sharp one is a disc
    assert row[W // 2] > 0 and row[W // 2] < sharp_row[W // 2]    # spread, dimmer


def test_a_shutter_that_moves_nothing_renders_the_sharp_image():
    scene = moving_sphere_scene(0.0, 0.0)
    assert not scene.motion.moves
    still = core.render(scene, settings())
    scene.motion = None
    assert np.array_equal(still.image, core.render(scene, settings()).image)
    assert "time_slices" not in still.stats


@pytest.mark.parametrize("backend", ["numba"])
def test_both_back_ends_agree_on_a_smear(backend, monkeypatch):
    scene = moving_sphere_scene()
    monkeypatch.setenv("WHITTED_BACKEND", "numpy")
    a = core.render(scene, settings())
    monkeypatch.setenv("WHITTED_BACKEND", backend)
    b = core.render(scene, settings())
    assert a.stats["backend"] == "numpy" and b.stats["backend"] == backend
    assert a.stats["rays"] == b.stats["rays"]
    assert np.allclose(a.image, b.image, rtol=1e-6, atol=1e-6)


def test_a_moving_camera_smears_a_still_sphere_as_the_sphere_moving_back():
    scene = moving_sphere_scene(0.0, 0.0)
    cam = np.eye(4)
    cam[:3, :3] = np.column_stack([(1, 0, 0), (0, 0, 1), (0, -1, 0)])  # looks down +Y
    steps = []
    for x in (1.5, -1.5):
        m = cam.copy()
        m[:3, 3] = (x, -5, 0)
        steps.append(m)
    scene.motion = Motion(times=[0, 1], camera=steps)
    moving_camera = core.render(scene, settings()).image
    moving_sphere = core.render(moving_sphere_scene(), settings()).image
    # The same relative motion; the sun's shading of an orthographic view is the same.
    assert np.abs(moving_camera - moving_sphere).max() < 1e-5


def test_rotation_between_steps_keeps_the_size():
    m = interpolate(np.array([0.0, 1.0]), np.array([rotation_z(0), rotation_z(np.pi / 2)]),
                    0.5)
    assert np.allclose(m[:3, :3], rotation_z(np.pi / 4)[:3, :3])
    scaled = np.diag([2.0, 2.0, 2.0, 1.0])
    m = interpolate(np.array([0.0, 1.0]), np.array([np.eye(4), scaled @ rotation_z(1.0)]), 0.5)
    assert np.isclose(np.linalg.det(m[:3, :3]), 1.5 ** 3)


def test_the_shutter_curve_weighs_the_instants():
    assert np.allclose(inverse_cdf(np.array([1.0, 1.0]), np.array([0.25, 0.5])), [0.25, 0.5])
    # A ramp opening linearly: CDF x², so the weight's median is at 1/√2.
    assert np.isclose(inverse_cdf(np.array([0.0, 1.0]), np.array([0.5]))[0], 2 ** -0.5)
    # A shutter shut before 0.2 and after 0.8 (points every 0.2, linear between) samples
    # only between, symmetrically.
    middle = np.array([0, 0, 1, 1, 0, 0], float)
    times = Motion(times=[0, 1], curve=middle).slice_times(6)
    assert times.min() > 0.2 and times.max() < 0.8
    assert np.allclose(times + times[::-1], 1.0)


def test_samples_are_shared_among_slices():
    assert slice_count(settings(samples=4, time_samples=16)) == 4
    assert slice_samples(10, 4) == [3, 3, 2, 2]
    result = core.render(moving_sphere_scene(), settings(samples=10, time_samples=4))
    assert result.stats["samples_per_pixel"] == 10
    assert result.passes["samples"].min() == 10


@pytest.mark.parametrize("kwargs,message", [
    (dict(times=[0.5, 0.5], instances={0: [np.eye(4)] * 2}), "increase strictly"),
    (dict(times=[0, 1.5]), r"lie in \[0, 1\]"),
    (dict(times=[0, 1], instances={0: [np.eye(4)]}), r"expected shape \(2, 4, 4\)"),
    (dict(times=[0, 1], instances={-1: [np.eye(4)] * 2}), "instance index"),
    (dict(times=[0, 1], camera=[np.eye(4), np.full((4, 4), np.nan)]), "step"),
    (dict(times=[0, 1], curve=[1, -1]), ">= 0"),
    (dict(times=[0, 1], curve=[0, 0]), "never opens"),
])
def test_bad_motion_is_refused_by_name(kwargs, message):
    with pytest.raises(core.SceneError, match=message):
        Motion(**kwargs)


def test_motion_of_a_missing_instance_is_refused():
    scene = moving_sphere_scene()
    scene.motion = Motion(times=[0, 1], instances={3: [np.eye(4)] * 2})
    with pytest.raises(core.SceneError, match=r"instances\[3\] names no instance"):
        core.render(scene, settings())


def test_bad_time_samples_is_refused():
    with pytest.raises(core.SettingsError, match="time_samples"):
        core.render(moving_sphere_scene(), settings(time_samples=0))


def test_motion_survives_scene_files_and_bundles(tmp_path):
    scene = moving_sphere_scene()
    scene.motion = Motion(times=[0, 0.5, 1], curve=[0.2, 1, 0.2],
                          instances={0: [translation(-1), translation(0), translation(1.5)]},
                          camera=[np.eye(4)] * 3)
    scene.camera = core.Camera(position=(0, 0, 5), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=2.0, width=W, height=H)
    s = settings(samples=4, time_samples=4)
    want = core.render(scene, s).image
    loaded = core.load_scene(core.save_scene(scene, tmp_path / "moving.json"))
    assert np.allclose(loaded.motion.curve, [0.2, 1, 0.2])
    assert np.array_equal(core.render(loaded, s).image, want)
    core.save_bundle(scene, tmp_path / "bundle", s)
    from core.io.bundle import load_bundle_with_settings
    bundled, bundle_settings = load_bundle_with_settings(tmp_path / "bundle")
    assert bundle_settings["time_samples"] == 4
    assert np.array_equal(core.render(bundled, s).image, want)


@pytest.mark.parametrize("motion,message", [
    ({"times": [0, 2]}, "motion.times"),
    ({"times": [0, 1], "instances": [{"instance": 0, "matrices": [np.eye(4).tolist()]}]},
     r"expected shape \(2, 4, 4\)"),
    ({"times": [0, 1], "instances": [{"instance": 5,
                                      "matrices": [np.eye(4).tolist()] * 2}]},
     "names no instance"),
    ({"times": [0, 1], "speed": 3}, "speed"),
])
def test_bad_motion_in_a_scene_file_is_named(tmp_path, motion, message):
    import json
    path = core.save_scene(moving_sphere_scene(), tmp_path / "s.json")
    doc = json.loads(path.read_text())
    doc["motion"] = motion
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError, match=message):
        core.load_scene(path)


def test_a_target_error_gives_a_moving_scene_its_time_slices():
    """The pilot prices one instant; the first pass still takes time_samples samples, so
    that the smear is not a few sharp copies."""
    result = core.render(moving_sphere_scene(), settings(target_error=0.05, time_samples=8))
    assert result.stats["time_slices"]["count"] == 8
    assert result.stats["target"]["passes"][0] >= 8


def growing_sphere_scene():
    """The sphere's vertices (not its transform) move: it grows from radius 0.5 to 1."""
    scene = moving_sphere_scene(0.0, 0.0)
    scene.motion = None
    v = scene.meshes[0].vertices
    n = scene.meshes[0].normals
    scene.motion = Motion(times=[0, 1], meshes={0: [v, 2 * v]}, mesh_normals={0: [n, n]})
    return scene


def test_deformation_blurs_between_the_vertices_of_its_steps():
    scene = growing_sphere_scene()
    assert scene.motion.moves
    blurred = core.render(scene, settings())
    at_half = scene.motion.scene_at(scene, 0.5)
    assert np.allclose(at_half.meshes[0].vertices, 1.5 * scene.meshes[0].vertices)
    assert scene.meshes[0].vertices is not at_half.meshes[0].vertices    # the scene is kept
    sharp = [render_instant(scene.motion.scene_at(scene, t), settings(samples=1),
                            sample_block=(k, 8)).image
             for k, t in enumerate(scene.motion.slice_times(8))]
    assert np.allclose(blurred.image, np.mean(sharp, axis=0), atol=1e-6)
    # Lit pixels: more than the small sphere's, fewer than the large one's.
    lit = lambda image: np.count_nonzero(image[..., :3].max(axis=2) > 1e-3)  # noqa: E731
    small = lit(core.render(scene.motion.scene_at(scene, 0.0), settings()).image)
    large = lit(core.render(scene.motion.scene_at(scene, 1.0), settings()).image)
    assert small < lit(blurred.image) <= large


def test_deformation_agrees_in_both_back_ends(monkeypatch):
    scene = growing_sphere_scene()
    monkeypatch.setenv("WHITTED_BACKEND", "numpy")
    a = core.render(scene, settings())
    monkeypatch.setenv("WHITTED_BACKEND", "numba")
    b = core.render(scene, settings())
    assert a.stats["rays"] == b.stats["rays"]
    assert np.allclose(a.image, b.image, rtol=1e-6, atol=1e-6)


def test_deformation_survives_scene_files(tmp_path):
    scene = growing_sphere_scene()
    loaded = core.load_scene(core.save_scene(scene, tmp_path / "grow.json"))
    assert np.allclose(loaded.motion.meshes[0], scene.motion.meshes[0])
    s = settings(samples=4, time_samples=4)
    assert np.array_equal(core.render(loaded, s).image, core.render(scene, s).image)


@pytest.mark.parametrize("meshes,normals,message", [
    ({0: np.zeros((3, 5, 3))}, {}, r"expected shape \(2, N, 3\)"),
    ({0: np.full((2, 5, 3), np.nan)}, {}, "finite"),
    ({}, {0: np.zeros((2, 5, 3))}, "no meshes"),
    ({True: np.zeros((2, 5, 3))}, {}, "mesh index"),
])
def test_bad_deformation_is_refused_by_name(meshes, normals, message):
    with pytest.raises(core.SceneError, match=message):
        Motion(times=[0, 1], meshes=meshes, mesh_normals=normals)


def test_deformation_of_the_wrong_vertex_count_is_refused():
    scene = moving_sphere_scene()
    scene.motion = Motion(times=[0, 1], meshes={0: np.zeros((2, 5, 3))})
    with pytest.raises(core.SceneError, match=r"meshes\[0\] gives 5 vertices a step; mesh 0"):
        core.render(scene, settings())


def test_the_prediction_prices_every_slice_s_build_and_fixed_cost():
    from core.integrator.calibration import load_calibration
    from core.integrator.pilot import run_pilot
    from core.integrator.predict import extrapolate
    scene = moving_sphere_scene()
    s = settings(samples=8, time_samples=8)
    pilot = run_pilot(scene, s)
    moving = extrapolate(pilot, scene, s, load_calibration())
    still = extrapolate(pilot, moving_sphere_scene(0.0, 0.0), s, load_calibration())
    assert moving.detail["time_slices"] == 8 and still.detail["time_slices"] == 1
    assert np.isclose(moving.seconds - still.seconds,
                      7 * (pilot.build_seconds + pilot.fixed_seconds))


def test_a_tile_of_a_smear_is_the_frame_s_pixels():
    """Distributed tiles (core/distributed/tiles.py) render over the shutter too, and a
    tile is the whole frame's pixels there."""
    from core.distributed.tiles import render_tile
    scene = moving_sphere_scene()
    whole = core.render(scene, settings()).image
    tile = render_tile(scene, settings(), (16, 8, 48, 24))
    assert np.array_equal(tile.image, whole[8:24, 16:48])


def test_a_moving_camera_builds_the_bvh_once(monkeypatch):
    """Only the camera moves: the shapes stand still, and the slices share one BVH."""
    from core.kernels.compiled import CompiledGeometry, NumbaStages
    built = []

    class Counted(CompiledGeometry):
        def __init__(self, *args, **kwargs):
            built.append(1)
            super().__init__(*args, **kwargs)

    monkeypatch.setenv("WHITTED_BACKEND", "numba")
    monkeypatch.setattr(NumbaStages, "geometry_class", Counted)
    scene = moving_sphere_scene(0.0, 0.0)
    scene.motion = Motion(times=[0, 1], camera=[camera_matrix(1.5), camera_matrix(-1.5)])
    shared = core.render(scene, settings()).image
    assert len(built) == 1
    core.render(moving_sphere_scene(), settings())
    assert len(built) == 1 + 8                      # an instance moves: one BVH a slice
    assert shared[..., :3].max() > 0
