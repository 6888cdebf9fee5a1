"""Render windows (Blender's border), the depth and normal passes, and per-chunk delivery."""
import numpy as np
import pytest

import core
from core_helpers import three_spheres, top_down_camera


def test_window_renders_exactly_the_pixels_of_the_full_image():
    scene = three_spheres(40, 30)
    settings = core.RenderSettings(samples=4, max_depth=4, threads=1)
    full = core.render(scene, settings)
    part = core.render(scene, settings, window=(7, 5, 31, 22))
    assert part.image.shape == (17, 24, 4)
    assert np.array_equal(part.image, full.image[5:22, 7:31])
    assert np.array_equal(part.passes["depth"], full.passes["depth"][5:22, 7:31])
    assert part.stats["rays"]["camera"] == 17 * 24 * 4


@pytest.mark.parametrize("window", [(0, 0, 0, 4), (0, 0, 41, 30), (5, 5, 4, 9), "all"])
def test_window_outside_the_image_is_refused(window):
    with pytest.raises(core.SettingsError, match="window"):
        core.render(three_spheres(40, 30), core.RenderSettings(samples=1), window=window)


def test_depth_pass_is_the_view_axis_distance_and_misses_are_far():
    scene = core.Scene()
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1))
    scene.camera = core.Camera(position=(0, 0, 5), forward=(0, 0, -1), up=(0, 1, 0),
                               fov_y=60, width=16, height=16)
    depth = core.render(scene, core.RenderSettings(samples=1)).passes["depth"]
    # A plane facing a perspective camera has one view-axis depth in every pixel.
    assert np.allclose(depth, 5.0, rtol=1e-5)
    scene.camera = scene.camera.__class__(position=(0, 0, 5), forward=(0, 0, 1), up=(0, 1, 0),
                                          width=4, height=4)
    assert np.all(core.render(scene, core.RenderSettings(samples=1)).passes["depth"] == 1e10)


def test_normal_pass_faces_the_camera():
    scene = core.Scene()
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, -1))   # its back is to the camera
    scene.camera = top_down_camera(pixels=8)
    normal = core.render(scene, core.RenderSettings(samples=2)).passes["normal"]
    assert np.allclose(normal, (0, 0, 1))


def test_on_chunk_delivers_every_pixel_once_in_order_of_the_image():
    scene = three_spheres(32, 24)
    seen = np.zeros((24 * 32, 4), dtype=np.float32)
    calls = []

    def on_chunk(first, rgba, rays):
        calls.append((first, len(rgba)))
        assert rays["camera"] == (first + len(rgba)) * 4     # running totals
        seen[first:first + len(rgba)] = rgba

    result = core.render(scene, core.RenderSettings(samples=4, chunk_size=400, threads=2),
                         on_chunk=on_chunk)
    assert len(calls) == result.stats["chunks"] > 1
    assert sum(n for _, n in calls) == 24 * 32
    assert np.array_equal(seen.reshape(24, 32, 4), result.image)


def test_radiance_past_float32_is_zeroed_counted_and_located():
    """Each input fits float32, their sum does not: the film names what it zeroed."""
    scene = core.Scene()
    hot = scene.add_material(core.Material(diffuse=1.0, emission=3e38))
    scene.add_sphere(center=(0, 0, 0), radius=0.5, material=hot)
    scene.world = core.World(color=(3e38, 3e38, 3e38))
    scene.camera = core.Camera.look_at(eye=(0, -4, 0), target=(0, 0, 0), width=16, height=16)
    result = core.render(scene, core.RenderSettings(samples=1))
    bad = ~np.isfinite(result.image).all(axis=2)
    assert not bad.any()
    assert result.stats["nonfinite_pixels"] > 0
    x, y = result.stats["first_nonfinite_pixel"]
    assert np.all(result.image[y, x] == 0) and 0 <= x < 16 and 0 <= y < 16
