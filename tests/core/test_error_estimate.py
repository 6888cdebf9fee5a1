"""The picture's own error estimate (core/wavefront/error.py): the strata's contrasts, and
stats["estimated_rmse"] against a reference where first differences overstated it; the
one-sample estimate from probes (core/integrator/error_probes.py)."""
import sys

import numpy as np
import pytest
from core_helpers import ROOT, three_spheres

import core
from core.integrator.error_probes import probe_block, probed_pixels
from core.sampling import grid_shape
from core.scene.image import linear_to_srgb
from core.wavefront.error import probe_squared_error, stratum_contrasts

sys.path.insert(0, str(ROOT))
from bench.common.metrics import rmse  # noqa: E402
from bench.peers.scenes import load  # noqa: E402


def contrast_variance(samples: np.ndarray, spp: int) -> np.ndarray:
    index, weight = stratum_contrasts(spp)
    return (np.einsum("kmj,mj->km", samples[:, index], weight) ** 2).mean(axis=1)


@pytest.mark.parametrize("spp", [3, 4, 8, 16, 64])
def test_contrasts_cancel_a_mean_that_changes_linearly_across_the_pixel(spp):
    cols, rows = grid_shape(spp)
    j = np.arange(spp)
    ramp = 0.2 + 0.3 * (j % cols + 0.5) / cols - 0.1 * (j // cols + 0.5) / rows
    assert contrast_variance(ramp[None], spp) == pytest.approx([0.0], abs=1e-12)


@pytest.mark.parametrize("spp", [2, 4, 16, 64])
def test_contrasts_of_independent_noise_give_its_variance(spp):
    noise = np.random.default_rng(5).normal(0.0, 0.1, (20000, spp))
    assert contrast_variance(noise, spp).mean() == pytest.approx(0.01, rel=0.05)


def test_contrast_weights_sum_to_zero_with_unit_squares():
    for spp in range(2, 40):
        _, weight = stratum_contrasts(spp)
        assert np.allclose(weight.sum(axis=1), 0.0) and np.allclose((weight ** 2).sum(axis=1), 1)
    assert len(stratum_contrasts(1)[0]) == 0


@pytest.fixture(scope="module")
def terrain():
    scene, _ = load("terrain", 128, 72)
    reference = core.render(scene, core.RenderSettings(samples=256, max_depth=4)).image
    return scene, reference


def test_terrain_sub_pixel_relief_is_not_taken_for_noise(terrain):
    """Every terrain pixel holds relief whose mean changes across it: first differences
    of strata overstated the error 1.45 times at 16 samples here, second differences 1.16."""
    scene, reference = terrain
    result = core.render(scene, core.RenderSettings(samples=16, max_depth=4, seed=3))
    measured = rmse(result.image, reference)
    assert 0.8 * measured <= result.stats["estimated_rmse"] <= 1.25 * measured


# -- one sample: the error probes (core/integrator/error_probes.py) ---------------------------
def draw_pixel(rng, lo, hi, k=200_000):
    """k samples of a grey pixel whose radiance is uniform over [lo, hi]."""
    return np.repeat(rng.uniform(lo, hi, (k, 1)), 3, axis=1)


def test_probe_estimate_is_unbiased_for_a_known_pixel():
    """A pixel uniform over [0.3, 0.5] (mean 0.4), its centre 0.6: the probes' estimates
    average the centre's squared display error, (sRGB(0.6) - sRGB(0.4))², but for the
    curve's bend; over a spread as wide as [0.2, 0.6] that bend shows, and the estimate is
    exactly the error from the pixel's mean display value."""
    rng = np.random.default_rng(2)
    d = lambda x: float(linear_to_srgb(np.asarray(x)))  # noqa: E731
    centre = np.full((200_000, 3), 0.6)
    se2 = probe_squared_error(centre, draw_pixel(rng, 0.3, 0.5), draw_pixel(rng, 0.3, 0.5))
    assert se2.mean() == pytest.approx((d(0.6) - d(0.4)) ** 2, rel=0.06)
    at_mean = probe_squared_error(np.full_like(centre, 0.4), draw_pixel(rng, 0.3, 0.5),
                                  draw_pixel(rng, 0.3, 0.5))
    assert (at_mean < 0).any()       # unbiased, so at times below 0
    wide = probe_squared_error(centre, draw_pixel(rng, 0.2, 0.6), draw_pixel(rng, 0.2, 0.6))
    mean_display = linear_to_srgb(np.linspace(0.2, 0.6, 100_001)).mean()
    assert wide.mean() == pytest.approx((d(0.6) - mean_display) ** 2, rel=0.03)


def test_a_black_centre_beside_a_bright_mean_is_not_blown_up_by_the_tangent():
    black, bright = np.zeros((1, 3)), np.ones((1, 3))
    assert probe_squared_error(black, bright, bright) == pytest.approx([1.0])


def test_probed_pixels_are_one_a_block_and_a_tile_picks_its_frames():
    full = probed_pixels((0, 0, 240, 135), 240, 135, seed=4)
    assert probe_block(240, 135) == 2 and probe_block(1920, 1080) == 4
    assert len(full) == pytest.approx(240 * 135 / 4, rel=0.02)
    x, y = full % 240, full // 240
    window = (50, 20, 130, 90)
    tile = probed_pixels(window, 240, 135, seed=4)
    inside = (x >= 50) & (x < 130) & (y >= 20) & (y < 90)
    assert np.array_equal(tile, (y[inside] - 20) * 80 + x[inside] - 50)


@pytest.fixture(scope="module")
def spheres():
    scene = three_spheres(96, 54)
    reference = core.render(scene, core.RenderSettings(samples=256)).image
    return scene, reference


def test_one_sample_render_estimates_its_error(spheres):
    """Within 30 % of the RMSE against 256 samples (0.78-1.06 over 10 seeds at 96x54, by
    the bench's measure), the probes' rays counted, and the picture the one-sample one."""
    scene, reference = spheres
    result = core.render(scene, core.RenderSettings(samples=1, seed=2))
    estimate = result.stats["estimated_rmse"]
    measured = rmse(result.image, reference)
    assert estimate is not None and np.isfinite(estimate) and estimate > 0
    assert 0.7 * measured <= estimate <= 1.3 * measured, (estimate, measured)
    probes = result.stats["error_probes"]["samples"]
    pixels = 96 * 54
    assert probes == 2 * len(probed_pixels((0, 0, 96, 54), 96, 54, seed=2))
    assert result.stats["rays"]["camera"] == pixels + probes
    assert result.stats["samples_per_pixel"] == 1.0
    lean = core.render(scene, core.RenderSettings(samples=1, seed=2), passes=("depth",))
    assert lean.stats["error_probes"]["samples"] == 0 and lean.stats["estimated_rmse"] is None
    assert np.array_equal(lean.image, result.image)
    error = result.passes["error"]
    assert np.isfinite(error).all() and (error >= 0).all() and (error > 0).any()


def test_one_sample_error_pass_of_a_window_is_the_frames(spheres):
    scene, _ = spheres
    settings = core.RenderSettings(samples=1, seed=5)
    full = core.render(scene, settings).passes["error"]
    part = core.render(scene, settings, window=(17, 9, 61, 40)).passes["error"]
    assert np.array_equal(part, full[9:40, 17:61])


def test_adaptive_one_sample_render_probes_only_the_unrefined(spheres):
    scene, reference = spheres
    settings = core.RenderSettings(samples=1, adaptive_threshold=0.05, max_samples=16)
    result = core.render(scene, settings)
    refined = result.stats["refined_pixels"]
    assert 0 < refined < 96 * 54
    samples = result.passes["samples"].ravel()
    probed = probed_pixels((0, 0, 96, 54), 96, 54, seed=0)
    assert result.stats["error_probes"]["samples"] == 2 * int((samples[probed] == 1).sum())
    measured = rmse(result.image, reference)
    assert 0.6 * measured <= result.stats["estimated_rmse"] <= 1.4 * measured


def test_both_back_ends_agree_on_a_one_sample_error_pass(spheres, monkeypatch):
    scene, _ = spheres
    settings = core.RenderSettings(samples=1, seed=3)
    results = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        results.append(core.render(scene, settings))
        assert results[-1].stats["backend"] == backend
    a, b = results
    assert a.stats["rays"] == b.stats["rays"]
    assert np.allclose(a.passes["error"], b.passes["error"], rtol=1e-5, atol=1e-6)
    assert a.stats["estimated_rmse"] == pytest.approx(b.stats["estimated_rmse"], rel=1e-5)


def test_a_target_never_adds_a_pass_of_one_sample():
    """A one-sample pass traces the pixel centres again: where one more sample would do,
    a target adds two jittered ones (or none, where two do not fit a budget)."""
    from types import SimpleNamespace

    from core.integrator.target import more_samples
    combined = SimpleNamespace(stats={"estimated_rmse": 0.11})     # one more would do
    last = SimpleNamespace(stats={"seconds": {"total": 1.0}, "samples_per_pixel": 1.0})
    assert more_samples(core.RenderSettings(target_error=0.1), combined, last, 1, 1, 0.0) == 2
    budget = core.RenderSettings(time_budget=2.0)
    assert more_samples(budget, combined, last, 1, 1, 0.7) == 0      # one fits, not two
    both = core.RenderSettings(target_error=0.1, time_budget=3.0)
    assert more_samples(both, combined, last, 1, 1, 0.0) == 2


def test_a_mesh_s_box_is_kept_until_its_vertices_are_replaced():
    from core.scene.generators import terrain
    scene = core.Scene()
    vertices, triangles, normals, uvs = terrain(size=2.0, resolution=11, height=0.3)
    scene.add_mesh(vertices, triangles, normals=normals, uvs=uvs)
    mesh = scene.meshes[0]
    lo, hi = mesh.bounds()
    assert np.array_equal(lo, mesh.vertices.min(axis=0))
    assert mesh.bounds()[0] is lo                          # kept, not found again
    mesh.vertices = mesh.vertices + 5.0                    # a new array: a new box
    assert np.allclose(mesh.bounds()[0], lo + 5.0)
    assert np.allclose(mesh.bounds()[1], hi + 5.0)


def test_squared_error_only_where_pixels_have_a_spread():
    from core.wavefront.error import squared_error, srgb_slope
    moments = np.array([[[0.2] * 3, [0.01] * 3], [[0.5] * 3, [0.04] * 3],
                        [[0.0] * 3, [0.0] * 3]], np.float32)
    samples = np.array([4, 1, 0], np.int32)
    se2 = squared_error(moments, samples, probed=np.array([np.nan, 0.003, np.nan]))
    assert se2[0] == pytest.approx(0.01 / 4 * srgb_slope(np.float64(0.2)) ** 2, rel=1e-5)
    assert se2[1] == pytest.approx(0.003)                  # the probe's
    assert np.isnan(se2[2])
