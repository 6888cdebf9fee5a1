"""Blender's Sky Texture, computed as Cycles computes it, baked into an equirectangular
image so that escaped rays see it and the world light samples it as any environment.

Preetham ("A Practical Analytic Model for Daylight", Preetham, Shirley & Smits 1999), as
Cycles evaluates it: the zenith's xyY from the turbidity T and the sun's zenith angle θs
(the luminance scaled by 0.06), the Perez function F(θ, γ) = (1 + A e^{B/cos θ})(1 + C
e^{Dγ} + E cos²γ) for each of Y, x and y with the paper's linear fits in T, each channel
normalised by F(0, θs); θ is clamped to just above the horizon, so the ground shows the
horizon's colour. xyY → XYZ → linear Rec. 709, negative channels clamped to 0.

Baking: one radiance per pixel centre (bilinear lookups between them). The sky is smooth
at the resolution chosen here; what it changes is measured against Cycles in the tests.
"""
from __future__ import annotations

import math

import numpy as np

from ..checks import number, unit3
from .environment import EnvironmentTexture
from .material import ImageTexture

# CIE XYZ → linear Rec. 709 (D65), as scene-linear Blender converts the sky's XYZ.
XYZ_TO_REC709 = np.array([[3.2404542, -1.5371385, -0.4985314],
                          [-0.9692660, 1.8760108, 0.0415560],
                          [0.0556434, -0.2040259, 1.0572252]])
BAKE_SIZE = (256, 512)      # rows × columns of the baked sky


def _perez(lam, cos_theta, gamma):
    return ((1 + lam[0] * np.exp(lam[1] / cos_theta))
            * (1 + lam[2] * np.exp(lam[3] * gamma) + lam[4] * np.cos(gamma) ** 2))


def preetham_coefficients(sun_direction, turbidity: float):
    """(zenith xyY normalised by F(0, θs), Perez coefficients of Y, x, y)."""
    theta = math.acos(min(max(sun_direction[2], -1.0), 1.0))
    t2, t3 = theta * theta, theta ** 3
    T = turbidity
    chi = (4.0 / 9.0 - T / 120.0) * (math.pi - 2.0 * theta)
    zenith_Y = ((4.0453 * T - 4.9710) * math.tan(chi) - 0.2155 * T + 2.4192) * 0.06
    zenith_x = ((0.00166 * t3 - 0.00375 * t2 + 0.00209 * theta) * T * T
                + (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * theta + 0.00394) * T
                + (0.11693 * t3 - 0.21196 * t2 + 0.06052 * theta + 0.25886))
    zenith_y = ((0.00275 * t3 - 0.00610 * t2 + 0.00317 * theta) * T * T
                + (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * theta + 0.00516) * T
                + (0.15346 * t3 - 0.26756 * t2 + 0.06670 * theta + 0.26688))
    perez_Y = [0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251,
               0.1206 * T - 2.5771, -0.0670 * T + 0.3703]
    perez_x = [-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125,
               -0.0641 * T - 0.8989, -0.0033 * T + 0.0452]
    perez_y = [-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102,
               -0.0441 * T - 1.6537, -0.0109 * T + 0.0529]
    zenith = [z / _perez(lam, 1.0, theta) for z, lam in
              ((zenith_Y, perez_Y), (zenith_x, perez_x), (zenith_y, perez_y))]
    return zenith, (perez_Y, perez_x, perez_y)


def xyz_to_rgb(xyz: np.ndarray) -> np.ndarray:
    return np.maximum(xyz @ XYZ_TO_REC709.T, 0.0)


def preetham_radiance(d: np.ndarray, sun_direction, turbidity: float) -> np.ndarray:
    """Linear RGB radiance (n, 3) of the Preetham sky from unit directions d (n, 3)."""
    sun = np.asarray(sun_direction, np.float64)
    (zY, zx, zy), (pY, px, py) = preetham_coefficients(sun, turbidity)
    gamma = np.arccos(np.clip(d @ sun / max(np.linalg.norm(sun), 1e-300), -1.0, 1.0))
    theta = np.minimum(np.arccos(np.clip(d[:, 2], -1.0, 1.0)), math.pi / 2 - 0.001)
    cos_theta = np.cos(theta)
    Y = zY * _perez(pY, cos_theta, gamma)
    x = zx * _perez(px, cos_theta, gamma)
    y = zy * _perez(py, cos_theta, gamma)
    with np.errstate(divide="ignore", invalid="ignore"):
        X = np.where(y != 0, x / y * Y, 0.0)
        Z = np.where(y != 0, (1 - x - y) / y * Y, 0.0)
    return xyz_to_rgb(np.stack([X, Y, Z], axis=1))


def pixel_directions(height: int, width: int) -> np.ndarray:
    """Unit directions (h·w, 3) of an equirectangular map's pixel centres, row 0 the top
    (core/scene/environment.py's convention)."""
    rows, cols = np.indices((height, width))
    theta = math.pi * (rows.ravel() + 0.5) / height
    phi = math.pi - 2 * math.pi * (cols.ravel() + 0.5) / width
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                     np.cos(theta)], axis=1)


def preetham_texture(sun_direction, turbidity: float, strength: float = 1.0,
                     size: tuple[int, int] = BAKE_SIZE) -> EnvironmentTexture:
    """The Preetham sky baked as an environment texture (radiance × the Background's
    strength)."""
    sun = unit3(sun_direction, "sky texture: sun_direction")
    turbidity = number(turbidity, "sky texture: turbidity", low=1.0, high=64.0)
    h, w = size
    pixels = preetham_radiance(pixel_directions(h, w), sun, turbidity).reshape(h, w, 3)
    return EnvironmentTexture(ImageTexture(pixels=pixels), strength=strength)
