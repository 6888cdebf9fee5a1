"""The Preetham sky (core/scene/sky.py): its own normalisation, and its bake."""
import math

import numpy as np
import pytest

import core
from core.scene.sky import XYZ_TO_REC709, preetham_radiance, preetham_texture


def test_the_zenith_has_the_models_zenith_colour():
    """Each channel is normalised by F(0, θs), so the zenith (θ = 0, γ = θs) shows the
    paper's zenith luminance and chromaticity themselves."""
    T, theta = 3.0, math.pi / 2 - 0.5
    sun = np.array([math.sin(theta), 0.0, math.cos(theta)])
    chi = (4 / 9 - T / 120) * (math.pi - 2 * theta)
    zenith_Y = ((4.0453 * T - 4.9710) * math.tan(chi) - 0.2155 * T + 2.4192) * 0.06
    zenith_x = ((0.00166 * theta ** 3 - 0.00375 * theta ** 2 + 0.00209 * theta) * T * T
                + (-0.02903 * theta ** 3 + 0.06377 * theta ** 2 - 0.03202 * theta
                   + 0.00394) * T
                + (0.11693 * theta ** 3 - 0.21196 * theta ** 2 + 0.06052 * theta + 0.25886))
    rgb = preetham_radiance(np.array([[0.0, 0.0, 1.0]]), sun, T)[0]
    assert rgb.min() > 0                      # nothing clamped: XYZ comes back exactly
    xyz = np.linalg.solve(XYZ_TO_REC709, rgb)
    assert xyz[1] == pytest.approx(zenith_Y, rel=1e-9)
    assert xyz[0] / xyz.sum() == pytest.approx(zenith_x, rel=1e-9)


def test_the_bake_is_brighter_towards_the_sun_and_feeds_the_world_light():
    sun = (1.0, 0.0, 0.3)
    texture = preetham_texture(sun, 2.2)
    d = np.array([[1.0, 0.0, 0.35], [-1.0, 0.0, 0.35]])
    d /= np.linalg.norm(d, axis=1)[:, None]
    near, far = texture.radiance(d)
    assert near.sum() > 2 * far.sum() > 0
    with pytest.raises(core.SceneError, match="turbidity"):
        preetham_texture(sun, 0.0)
