"""The picture's own error estimate (core/wavefront/error.py): the strata's contrasts, and
stats["estimated_rmse"] against a reference where first differences overstated it."""
import sys

import numpy as np
import pytest
from core_helpers import ROOT

import core
from core.sampling import grid_shape
from core.wavefront.error import stratum_contrasts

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
