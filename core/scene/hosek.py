"""Blender's Hosek/Wilkie Sky Texture as Cycles 4.5 computes it, baked like Preetham.

The model (Hosek & Wilkie, "An Analytic Model for Full Spectral Sky-Dome Radiance",
SIGGRAPH 2012, version 1.4a, its CIE XYZ coefficients in hosek_xyz.json): for each of X,
Y and Z nine parameters A…I, each a quintic Bézier in (solar elevation / (π/2))^(1/3)
over six control values, interpolated linearly between the integer turbidities around T
and between ground albedo 0 and 1; likewise one radiance scale per channel. Then

    F(θ, γ) = (1 + A e^{B / (cos θ + 0.01)}) · (C + D e^{E γ} + F cos²γ
              + G (1 + cos²γ) / (1 + I² − 2 I cos γ)^{3/2} + H sqrt(cos θ))

times the channel's radiance, XYZ → linear Rec. 709 clamped at 0, × 2π/683 (Cycles'
scale). As in Cycles, the turbidity is clamped to [1, 10] (Blender's own range; below 1 the
model has no data), the sun is held at the horizon when below it, and θ is clamped just
above the horizon, so the ground shows the horizon's colour.
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..checks import number, unit3
from .environment import EnvironmentTexture
from .material import ImageTexture
from .sky import BAKE_SIZE, pixel_directions, xyz_to_rgb

DATA = Path(__file__).with_name("hosek_xyz.json")
BERNSTEIN = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])


@lru_cache(maxsize=1)
def datasets() -> tuple[np.ndarray, np.ndarray]:
    """(3, 2, 10, 6, 9) parameter and (3, 2, 10, 6) radiance control values: channel,
    albedo 0|1, turbidity 1…10, Bézier control point (and parameter)."""
    doc = json.loads(DATA.read_text())
    return (np.array(doc["xyz"]).reshape(3, 2, 10, 6, 9),
            np.array(doc["radiance"]).reshape(3, 2, 10, 6))


def _cook(control: np.ndarray, turbidity: float, albedo: float, elevation: float):
    """The model's interpolation of control values (…, 2, 10, 6[, 9]) at the solar
    elevation (radians, ≥ 0), turbidity in [1, 10] and albedo in [0, 1]."""
    low = int(turbidity)
    rest = turbidity - low
    e = (elevation / (math.pi / 2)) ** (1.0 / 3.0)
    k = np.arange(6)
    weights = BERNSTEIN * (1 - e) ** (5 - k) * e ** k
    curve = np.einsum("k,...k->...", weights, np.moveaxis(control, 3, -1))  # (…, 2, 10[, 9])

    def at(t):
        return (1 - albedo) * curve[:, 0, t - 1] + albedo * curve[:, 1, t - 1]
    return (1 - rest) * at(low) + (rest * at(low + 1) if low < 10 else 0.0)


def hosek_configuration(sun_direction, turbidity: float, albedo: float):
    """(configs (3, 9), radiances (3,), the sun direction held above the horizon)."""
    sun = np.asarray(sun_direction, np.float64)
    theta = min(max(math.acos(min(max(sun[2], -1.0), 1.0)), 0.0), math.pi / 2)
    phi = math.atan2(sun[1], sun[0])
    held = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                     math.cos(theta)])
    params, radiance = datasets()
    elevation = math.pi / 2 - theta
    return (_cook(params, turbidity, albedo, elevation),
            _cook(radiance, turbidity, albedo, elevation), held)


def hosek_radiance(d: np.ndarray, sun_direction, turbidity: float, albedo: float) -> np.ndarray:
    """Linear RGB radiance (n, 3) of the Hosek/Wilkie sky from unit directions d (n, 3)."""
    configs, radiances, sun = hosek_configuration(sun_direction, turbidity, albedo)
    cos_gamma = np.clip(d @ sun, -1.0, 1.0)
    gamma = np.arccos(cos_gamma)
    theta = np.minimum(np.arccos(np.clip(d[:, 2], -1.0, 1.0)), math.pi / 2 - 0.001)
    cos_theta = np.cos(theta)
    xyz = np.empty((len(d), 3))
    for c, (A, B, C, D_, E, F, G, H, I) in enumerate(configs):
        mie = (1 + cos_gamma ** 2) / (1 + I * I - 2 * I * cos_gamma) ** 1.5
        xyz[:, c] = radiances[c] * ((1 + A * np.exp(B / (cos_theta + 0.01)))
                                    * (C + D_ * np.exp(E * gamma) + F * cos_gamma ** 2
                                       + G * mie + H * np.sqrt(cos_theta)))
    return xyz_to_rgb(xyz) * (2 * math.pi / 683)


def hosek_texture(sun_direction, turbidity: float, albedo: float, strength: float = 1.0,
                  size: tuple[int, int] = BAKE_SIZE) -> EnvironmentTexture:
    """The Hosek/Wilkie sky baked as an environment texture (× the Background's strength)."""
    sun = unit3(sun_direction, "sky texture (Hosek/Wilkie): sun_direction")
    turbidity = min(max(number(turbidity, "sky texture (Hosek/Wilkie): turbidity"), 1.0), 10.0)
    albedo = number(albedo, "sky texture (Hosek/Wilkie): ground_albedo", low=0.0, high=1.0)
    h, w = size
    pixels = hosek_radiance(pixel_directions(h, w), sun, turbidity, albedo).reshape(h, w, 3)
    return EnvironmentTexture(ImageTexture(pixels=pixels), strength=strength)
