"""The DESIGN.md API contract, stats, determinism, textures and the effect plan basics."""
import numpy as np

import core
from core_helpers import three_spheres, top_down_camera


def test_design_api_example_runs_as_written():
    scene = core.Scene()
    glass = scene.add_material(core.Material(diffuse=(0, 0, 0), specular=(1, 1, 1),
                                             shininess=200, reflect=(0, 0, 0),
                                             transmit=(1, 1, 1), ior=1.5))
    vertices = np.array([[-1.0, 2, 0], [1, 2, 0], [0, 2, 1.5]])
    scene.add_mesh(vertices, np.array([[0, 1, 2]]), material=glass)
    scene.add_sphere(center=(0, 0, 1), radius=1.0, material=glass)
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=glass)
    scene.add_light(core.PointLight(position=(4, -4, 6), color=(1, 1, 1), power=1000.0))
    scene.add_light(core.SunLight(direction=(-1, 1, -2), color=(1, 1, 1), strength=3.0))
    scene.camera = core.Camera.look_at(eye=(0, -8, 3), target=(0, 0, 1), up=(0, 0, 1),
                                       fov_y=40.0, width=64, height=48)
    scene.world = core.World(color=(0.05, 0.05, 0.08))
    result = core.render(scene, core.RenderSettings(samples=4, max_depth=8, threads=2))
    assert result.image.shape == (48, 64, 4) and result.image.dtype == np.float32
    assert np.all(np.isfinite(result.image))
    # The design's four kinds, and the kinds added since (rough reflection's "glossy").
    assert {"camera", "shadow", "reflection", "refraction"} <= set(result.stats["rays"])
    assert result.stats["rays"]["camera"] == 48 * 64 * 4
    assert result.stats["rays"]["refraction"] > 0 and result.stats["rays"]["shadow"] > 0
    for stage in ("build", "intersect", "shade", "total"):
        assert result.stats["seconds"][stage] >= 0
    assert result.stats["plan"]["refraction"] is True


def test_same_image_bit_for_bit_across_runs_and_thread_counts():
    scene = three_spheres(48, 32)
    settings = dict(samples=4, max_depth=6, chunk_size=1024)
    a = core.render(scene, core.RenderSettings(threads=1, **settings)).image
    b = core.render(scene, core.RenderSettings(threads=1, **settings)).image
    c = core.render(scene, core.RenderSettings(threads=2, **settings)).image
    assert np.array_equal(a, b)
    assert np.array_equal(a, c)


def test_different_seed_changes_only_the_jitter():
    scene = three_spheres(48, 32)
    a = core.render(scene, core.RenderSettings(samples=4, seed=0)).image
    b = core.render(scene, core.RenderSettings(samples=4, seed=1)).image
    assert not np.array_equal(a, b)
    assert abs(a.mean() - b.mean()) < 0.01      # same picture, different noise


def test_diffuse_only_scene_spawns_no_secondary_rays():
    scene = core.Scene()
    scene.add_sphere((0, 0, 1), 1.0, scene.add_material(core.Material()))
    scene.add_plane((0, 0, 0), (0, 0, 1))
    scene.add_light(core.PointLight(position=(2, -2, 4)))
    scene.camera = core.Camera.look_at((0, -6, 2), (0, 0, 1), width=32, height=24)
    stats = core.render(scene, core.RenderSettings(samples=2)).stats
    assert stats["rays"]["reflection"] == 0 and stats["rays"]["refraction"] == 0
    assert stats["rays"]["shadow"] > 0
    assert stats["plan"]["reflection"] is False and stats["plan"]["max_depth"] == 0


def test_alpha_is_coverage_and_background_is_world_colour():
    scene = core.Scene()
    scene.add_sphere((0, 0, 0), 1.0, scene.add_material(core.Material(emission=(1, 0, 0))))
    scene.world = core.World(color=(0.0, 0.2, 0.0))
    scene.camera = top_down_camera(size=4.0, pixels=16)
    image = core.render(scene, core.RenderSettings(samples=1)).image
    assert image[0, 0, 3] == 0 and image[8, 8, 3] == 1
    np.testing.assert_allclose(image[0, 0, :3], [0, 0.2, 0])


def test_smooth_normals_are_interpolated():
    from core.scene.generators import uv_sphere
    verts, tris, normals, _ = uv_sphere(radius=1.0, segments=12, rings=6)
    images = []
    for n in (None, normals):
        scene = core.Scene()
        scene.add_mesh(verts, tris, scene.add_material(core.Material()), normals=n)
        scene.add_light(core.SunLight(direction=(0, 0, -1), strength=3.0))
        scene.camera = core.Camera.look_at((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov_y=30,
                                           width=48, height=48)
        images.append(core.render(scene, core.RenderSettings(samples=1)).image[..., 0])
    flat, smooth = (im[16:32, 16:32] for im in images)    # inside the silhouette
    # Neighbouring pixels jump at facet edges when flat; smooth shading changes gently.
    assert np.abs(np.diff(smooth, axis=1)).max() < 0.6 * np.abs(np.diff(flat, axis=1)).max()


def test_material_per_triangle():
    scene = core.Scene()
    red = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(1, 0, 0)))
    blue = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(0, 0, 1)))
    verts = np.array([[-1.0, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
    scene.add_mesh(verts, np.array([[0, 1, 2], [0, 2, 3]]), material=np.array([red, blue]))
    scene.camera = top_down_camera(size=2.0, pixels=8)
    image = core.render(scene, core.RenderSettings(samples=1)).image
    assert tuple(image[7, 6, :3]) == (1, 0, 0)     # below the diagonal: triangle 0
    assert tuple(image[1, 1, :3]) == (0, 0, 1)


def test_checker_and_image_textures_through_uvs():
    scene = core.Scene()
    checker = core.CheckerTexture(color1=(1, 1, 1), color2=(0, 0, 0), scale=1.0)
    scene.add_plane((0, 0, 0), (0, 0, 1), scene.add_material(
        core.Material(texture=checker)))
    scene.world = core.World(color=(1, 1, 1))      # ambient only: radiance = albedo
    scene.camera = top_down_camera(size=4.0, pixels=8)
    image = core.render(scene, core.RenderSettings(samples=1)).image[..., 0]
    assert image[1, 1] != image[1, 3] and image[1, 1] == image[3, 3]

    pixels = np.zeros((2, 2, 3), np.float32)
    pixels[0, 0] = (1, 0, 0)                       # top left of the image = uv (0, 1)
    pixels[1, 1] = (0, 0, 1)
    tex = core.ImageTexture(pixels=pixels)
    uv = np.array([[0.25, 0.75], [0.75, 0.25], [0.5, 0.5]])
    looked = tex.lookup(uv)
    np.testing.assert_allclose(looked[0], (1, 0, 0))
    np.testing.assert_allclose(looked[1], (0, 0, 1))
    np.testing.assert_allclose(looked[2], (0.25, 0, 0.25))


def test_progress_and_cancel():
    scene = three_spheres(32, 32)
    calls = []
    core.render(scene, core.RenderSettings(samples=1, chunk_size=128, threads=1),
                progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (1024, 1024) and len(calls) == 8
    result = core.render(scene, core.RenderSettings(samples=1, chunk_size=128, threads=1),
                         cancel=lambda: True)
    assert result.stats["cancelled"] and result.stats["rays"]["camera"] == 0


def test_chunk_size_bounds_every_batch():
    """Wavefronts are split so no stage sees more rays than chunk_size."""
    stages = core.integrator.backend.stages_class()
    seen = []
    original = stages.intersect

    def spy(self, rays):
        seen.append(len(rays))
        return original(self, rays)

    stages.intersect = spy
    try:
        core.render(three_spheres(64, 48), core.RenderSettings(samples=4, chunk_size=500))
    finally:
        stages.intersect = original
    assert max(seen) <= 500 and len(seen) > 10
