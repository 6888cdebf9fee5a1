"""Only the effects a scene calls for: the plan, per-ray pruning, adaptive anti-aliasing,
and the passes that show where the rays go."""
import math

import numpy as np
import pytest

import core
from core.wavefront.film import OPTIONAL_PASSES
from core_helpers import three_spheres, top_down_camera

MIRROR = dict(diffuse=(0, 0, 0), reflect=(0.9, 0.9, 0.9))
GLASS = dict(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5)


# Every pass but the error pass: a one-sample render keeping it traces error probes
# besides the pixels' own samples (core/integrator/error_probes.py), which the ray counts
# here leave out.
NO_ERROR_PASS = [p for p in OPTIONAL_PASSES if p != "error"]


def render(scene, **kw):
    kw.setdefault("threads", 1)
    return core.render(scene, core.RenderSettings(**kw), passes=NO_ERROR_PASS)


def floor_and_ball(ball_material, lights=True):
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0.7, 0.7, 0.7)))
    scene.add_sphere((0, 0, 1), 1.0, core.Material(**ball_material))
    if lights:
        scene.add_light(core.PointLight(position=(3, -3, 5), power=1000.0))
        scene.add_light(core.SunLight(direction=(-1, 1, -2), strength=2.0))
    scene.camera = top_down_camera(size=4.0, pixels=32, height=5.0)
    return scene


def test_a_diffuse_only_scene_traces_no_secondary_rays():
    result = render(floor_and_ball(dict(diffuse=(0.8, 0.2, 0.2))), samples=2)
    assert result.stats["rays"]["reflection"] == result.stats["rays"]["refraction"] == 0
    plan = result.stats["plan"]
    assert not plan["reflection"] and not plan["refraction"] and plan["max_depth"] == 0


def test_shadows_off_on_every_light_trace_no_shadow_rays():
    scene = floor_and_ball(dict(diffuse=(0.8, 0.2, 0.2)))
    for light in scene.lights:
        light.cast_shadow = False
    result = render(scene)
    assert result.stats["rays"]["shadow"] == 0 and result.stats["plan"]["shadow_lights"] == []


def test_a_lone_convex_shape_needs_no_shadow_rays_and_black_lights_none_at_all():
    scene = core.Scene()
    scene.add_sphere((0, 0, 0), 1.0)
    scene.add_light(core.PointLight(position=(3, 0, 0), power=100.0))
    scene.add_light(core.PointLight(position=(-3, 0, 0), power=0.0))
    scene.camera = core.Camera.look_at((0, -5, 0), (0, 0, 0), width=16, height=16)
    result = render(scene)
    assert result.stats["rays"]["shadow"] == 0
    assert result.stats["plan"]["lit_lights"] == [0]
    assert result.image[..., 0].max() > 0


def test_one_mirror_reflects_only_the_samples_that_see_it():
    """Top-down orthographic view, one sample per pixel: the camera rays that meet the
    mirror ball are the pixel centres inside its disk, and only they spawn mirror rays."""
    result = render(floor_and_ball(MIRROR), samples=1, max_depth=8)
    n = 32
    c = (np.arange(n) + 0.5) / n * 4.0 - 2.0
    x, y = np.meshgrid(c, -c)
    assert result.stats["rays"]["reflection"] == int((x * x + y * y < 1.0).sum())
    assert result.stats["plan"]["max_depth"] == 1          # one convex mirror
    assert result.stats["rays"]["refraction"] == 0


def test_a_glass_free_scene_has_no_refraction_stage():
    result = render(floor_and_ball(MIRROR))
    assert result.stats["plan"]["refraction"] is False
    assert result.stats["rays"]["refraction"] == 0


def test_mirrors_alone_stop_when_their_reflectance_falls_below_the_cutoff():
    scene = three_spheres(24, 16)
    scene.materials[scene.spheres[2].material] = core.Material(diffuse=(0.5, 0.5, 0.5))
    plan = render(scene, samples=1, max_depth=30, cutoff=1e-3).stats["plan"]
    # Two mirrors of 0.9 can face each other; 0.9^66 < 1e-3 < 0.9^65.
    assert plan["max_depth"] == math.ceil(math.log(1e-3) / math.log(0.9)) or \
        plan["max_depth"] == 1


def test_no_shadow_rays_from_black_surfaces_or_outside_a_spot_cone():
    scene = floor_and_ball(MIRROR, lights=False)
    scene.add_light(core.SpotLight(position=(0, 0, 6), direction=(0, 0, 1), power=1000.0))
    assert render(scene).stats["rays"]["shadow"] == 0       # the spot points at the sky
    scene = floor_and_ball(MIRROR)
    per_light_hits = render(scene, samples=1, max_depth=0).stats["rays"]
    # Only floor points shade; the mirror ball is black for direct light.
    n = 32
    c = (np.arange(n) + 0.5) / n * 4.0 - 2.0
    x, y = np.meshgrid(c, -c)
    floor_pixels = int((x * x + y * y >= 1.0).sum())
    assert 0 < per_light_hits["shadow"] <= 2 * floor_pixels


def test_pruned_render_matches_the_unpruned_within_the_cutoff_bound():
    scene = three_spheres(48, 32)
    full = render(scene, samples=2, max_depth=8, cutoff=0.0)
    pruned = render(scene, samples=2, max_depth=8, cutoff=0.02)
    rays = lambda r: r.stats["rays"]["reflection"] + r.stats["rays"]["refraction"]
    assert rays(pruned) < rays(full)
    # Each pruned branch carried less than the cutoff of throughput; at most two branch
    # off per bounce, and nothing a ray can see is brighter than the brightest pixel.
    bound = 2 * 8 * 0.02 * full.image[..., :3].max()
    assert np.abs(full.image - pruned.image).max() <= bound


def test_passes_sum_to_combined_and_rays_pass_counts_every_ray():
    result = render(three_spheres(40, 30), samples=2, max_depth=6, area_samples=2)
    p = result.passes
    total = p["direct"] + p["reflection"] + p["refraction"]
    assert np.abs(total - result.image[..., :3]).max() <= 1e-5
    assert p["reflection"].max() > 0 and p["refraction"].max() > 0
    assert p["rays"].sum() == sum(result.stats["rays"].values())


def test_adaptive_aa_leaves_flat_regions_at_the_base_samples():
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=1.0))
    scene.camera = top_down_camera(pixels=16)
    result = render(scene, samples=4, adaptive_threshold=0.02, max_samples=64)
    assert np.all(result.passes["samples"] == 4) and result.stats["refined_pixels"] == 0


def test_adaptive_aa_edge_matches_analytic_coverage():
    """A black half-plane edge across white: pixel values equal the covered fraction, to
    1/255 on average over the edge pixels and 2/255 at worst (jittered stratified samples
    converge at an edge like N^-3/4; 1/255 everywhere would take some 3,000 samples)."""
    scene = core.Scene()
    # A white emitter behind a black square whose edge runs at an angle through pixels.
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0, 0, 0),
                                                        emission=(1, 1, 1)))
    v = np.array([[-0.31, -5, 0.1], [5, -5, 0.1], [5, 5, 0.1], [0.17, 5, 0.1]])
    scene.add_mesh(v, np.array([[0, 1, 2], [0, 2, 3]]), core.Material(diffuse=(0, 0, 0)))
    scene.camera = top_down_camera(size=2.0, pixels=16)
    result = render(scene, samples=4, adaptive_threshold=0.01, max_samples=1024)
    # Exact coverage of each pixel by the white side, x < edge(y), by fine sampling.
    n, fine = 16, 256
    offs = (np.arange(fine) + 0.5) / fine
    img = np.zeros((n, n))
    for row in range(n):
        for col in range(n):
            x = -1 + (col + offs[None, :]) * 2 / n
            y = 1 - (row + offs[:, None]) * 2 / n
            edge = -0.31 + (y + 5) / 10 * (0.17 + 0.31)
            img[row, col] = np.mean(x < edge)
    diff = np.abs(result.image[..., 0] - img)
    edge = (img > 0) & (img < 1)
    assert diff[~edge].max() <= 1e-6                  # flat pixels: exact
    assert diff[edge].mean() <= 1 / 255 and diff.max() <= 2 / 255
    assert result.stats["refined_pixels"] >= edge.sum()
    assert result.stats["samples_per_pixel"] < 1024 / 4     # the flat pixels kept 4


def test_adaptive_aa_finds_a_sphere_a_third_of_a_pixel_wide():
    scene = core.Scene()
    scene.add_sphere((0.013, -0.021, 0), 0.15 * 4.0 / 32, core.Material(diffuse=(1, 1, 1),
                                                                        ambient=(1, 1, 1)))
    scene.world = core.World(color=(0.0, 0.0, 0.0))
    scene.camera = top_down_camera(size=4.0, pixels=32)
    scene.world = core.World(color=(1e-9, 1e-9, 1e-9))
    uniform = render(scene, samples=1)
    adaptive = render(scene, samples=1, adaptive_threshold=0.05, max_samples=64)
    assert uniform.image[..., 3].max() == 0.0            # one centre sample misses it
    assert adaptive.image[..., 3].max() > 0.0            # the refined pixels find it


def test_adaptive_settings_are_checked():
    with pytest.raises(core.SettingsError, match="max_samples"):
        render(three_spheres(8, 8), samples=8, adaptive_threshold=0.1, max_samples=8)
    with pytest.raises(core.SettingsError, match="adaptive_threshold"):
        render(three_spheres(8, 8), adaptive_threshold=2.0)
