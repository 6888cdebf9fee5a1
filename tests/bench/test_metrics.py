"""The accuracy study's arithmetic: error metrics, the Pareto front, time to an error."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.accuracy.report import time_to_reach  # noqa: E402
from bench.common.metrics import ONE_STEP, errors, pareto_front  # noqa: E402


def test_identical_images_have_no_error():
    img = np.random.default_rng(0).uniform(0, 1, (8, 8, 4))
    e = errors(img, img)
    assert e["rmse"] == 0 and e["max_abs"] == 0 and e["psnr"] == math.inf
    assert e["off_share"] == 0


def test_errors_are_measured_after_srgb_encoding():
    ref = np.zeros((4, 4, 3))
    img = ref.copy()
    img[0, 0] = 0.5                                # linear 0.5 is sRGB 0.7354
    e = errors(img, ref)
    assert e["max_abs"] == pytest.approx(0.7354, abs=1e-4)
    assert e["off_share"] == pytest.approx(1 / 16)
    assert e["rmse"] == pytest.approx(0.7354 / 4, abs=1e-4)
    assert e["psnr"] == pytest.approx(20 * math.log10(4 / 0.7354), abs=1e-2)


def test_half_a_step_is_not_a_pixel_off():
    ref = np.full((2, 2, 3), 0.5)
    img = ref.copy()
    img[..., 0] += 0.4 * ONE_STEP                  # under one step even before encoding
    assert errors(img, ref)["off_share"] == 0


def test_pareto_front_keeps_only_undominated_points():
    pts = [(1.0, 0.5), (2.0, 0.4), (2.5, 0.45), (3.0, 0.1), (0.5, 0.9), (4.0, 0.1)]
    assert pareto_front(pts) == [4, 0, 1, 3]


def test_time_to_reach_interpolates_log_log_and_says_when_not_reached():
    curve = [{"seconds": 1.0, "rmse": 0.1}, {"seconds": 4.0, "rmse": 0.05},
             {"seconds": 16.0, "rmse": 0.025}]
    assert time_to_reach(curve, 0.05) == pytest.approx(4.0)
    assert time_to_reach(curve, 0.1 / math.sqrt(2)) == pytest.approx(2.0)
    assert time_to_reach(curve, 0.2) == 1.0        # the fastest run already beats it
    assert time_to_reach(curve, 0.01) is None
