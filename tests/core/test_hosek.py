"""The Hosek/Wilkie sky (core/scene/hosek.py): its data, its interpolation, its bake."""
import math

import numpy as np
import pytest

import core
from core.scene.hosek import datasets, hosek_configuration, hosek_radiance, hosek_texture

SUN = (math.cos(0.4), 0.0, math.sin(0.4))


def test_the_coefficients_are_the_models_tables():
    params, radiance = datasets()
    assert params.shape == (3, 2, 10, 6, 9) and radiance.shape == (3, 2, 10, 6)
    assert params[0, 0, 0, 0, 0] == -1.117001      # X, albedo 0, turbidity 1, first value
    assert np.all(np.isfinite(params)) and np.all(np.isfinite(radiance))


def test_integer_turbidity_and_albedo_pick_their_tables():
    """At turbidity 3 and albedo 0 with the sun at the zenith ((π/2 / (π/2))^(1/3) = 1),
    the Bézier is its last control point of that table alone."""
    configs, radiances, _ = hosek_configuration((0.0, 0.0, 1.0), 3.0, 0.0)
    params, radiance = datasets()
    assert np.allclose(configs, params[:, 0, 2, 5])
    assert np.allclose(radiances, radiance[:, 0, 2, 5])
    mixed, _, _ = hosek_configuration((0.0, 0.0, 1.0), 3.5, 0.25)
    expected = (0.5 * (0.75 * params[:, 0, 2, 5] + 0.25 * params[:, 1, 2, 5])
                + 0.5 * (0.75 * params[:, 0, 3, 5] + 0.25 * params[:, 1, 3, 5]))
    assert np.allclose(mixed, expected)


def test_the_bake_is_finite_brighter_towards_the_sun_and_blue_at_the_zenith():
    texture = hosek_texture(SUN, 2.5, 0.3)
    pixels = texture.image.pixels
    assert np.all(np.isfinite(pixels)) and pixels.min() >= 0
    d = np.array([[1.0, 0.0, 0.45], [-1.0, 0.0, 0.45], [0.0, 0.0, 1.0]])
    d /= np.linalg.norm(d, axis=1)[:, None]
    near, far, zenith = hosek_radiance(d, SUN, 2.5, 0.3)
    assert near.sum() > 2 * far.sum() > 0 and zenith[2] > zenith[0]


def test_a_sun_below_the_horizon_is_held_at_it_and_turbidity_is_clamped():
    below = hosek_configuration((1.0, 0.0, -0.2), 2.0, 0.3)
    at = hosek_configuration((1.0, 0.0, 0.0), 2.0, 0.3)
    assert np.allclose(below[0], at[0]) and np.allclose(below[2], (1.0, 0.0, 0.0))
    d = np.array([[0.0, 0.6, 0.8]])
    assert np.allclose(hosek_texture(SUN, 14.0, 0.3).radiance(d),
                       hosek_texture(SUN, 10.0, 0.3).radiance(d))


@pytest.mark.parametrize("args, name", [((SUN, math.nan, 0.3), "turbidity"),
                                        ((SUN, 2.0, 1.5), "ground_albedo"),
                                        (((0, 0, 0), 2.0, 0.3), "sun_direction")])
def test_bad_settings_are_named(args, name):
    with pytest.raises(core.SceneError, match=name):
        hosek_texture(*args)
