"""Blender's Nishita Sky Texture as Cycles 4.5 shows it: the precomputed sky
(core/scene/nishita_model.py) looked up as Cycles' kernel looks it up, baked into an
equirectangular map that escaped rays see and the world light samples; and the sun disc
as a sun light.

Cycles' lookup (kernel/svm/sky.h, Blender 2.91-4.5): the texture's column from the
direction's longitude relative to the sun's, its row from sqrt(elevation / (π/2)) (the
texture has more rows near the horizon), bilinear with clamped edges. Below the horizon
the horizon row fades to black as (1 + 2.5 z)³, black under z = −0.4. The disc, where a
direction is within half the sun's size of it and above the horizon, replaces the sky:
the radiance interpolated between its bottom and top edge × sun intensity × limb
darkening 1 − 0.6 (1 − sqrt(1 − (angle / half size)²)). XYZ → linear Rec. 709, negative
channels clamped at 0.

The disc is not in the map: a pixel of the map is coarser than the disc, and the world
light would spend most of its samples on it. Escaped camera, mirror and refraction rays
see it evaluated per ray (core/scene/sun_disc.py, World.sun_disc), and it becomes a core
SunLight from the sun's direction of the disc's irradiance (its radiance integrated over
its solid angle, the disc's size as its angle), so that it lights surfaces with shadow
rays (soft shadows: directions uniform over the disc, its limb darkening left out) and
rough highlights.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import flag, number
from .environment import EnvironmentTexture
from .lights import SunLight
from .material import ImageTexture
from .nishita_model import sky_lut, sun_pixels
from .sky import XYZ_TO_REC709, pixel_directions
from .sun_disc import SunDisc

BAKE_SIZE = (512, 1024)     # rows × columns of the baked sky: 0.35° a pixel
# Cycles clamps the altitude: below 1 m the model misbehaves, above 60 km is space.
ALTITUDE_RANGE = (1.0, 59999.0)
MIN_SUN_SIZE = 0.0005
DISC_RINGS, DISC_SPOKES = 48, 48     # the disc's integral, midpoint rule in angle and azimuth


@dataclass
class NishitaParameters:
    """The Sky Texture node's Nishita settings, in Blender's units (radians, metres)."""
    sun_elevation: float = math.radians(15.0)
    sun_rotation: float = 0.0
    sun_size: float = math.radians(0.545)
    sun_intensity: float = 1.0
    sun_disc: bool = True
    altitude: float = 0.0
    air_density: float = 1.0
    dust_density: float = 1.0
    ozone_density: float = 1.0

    def __post_init__(self):
        where = "sky texture (Nishita)"
        self.sun_elevation = number(self.sun_elevation, f"{where}: sun_elevation")
        self.sun_rotation = number(self.sun_rotation, f"{where}: sun_rotation")
        self.sun_size = number(self.sun_size, f"{where}: sun_size", low=0, high=math.pi / 2)
        self.sun_intensity = number(self.sun_intensity, f"{where}: sun_intensity", low=0)
        self.sun_disc = flag(self.sun_disc, f"{where}: sun_disc")
        self.altitude = number(self.altitude, f"{where}: altitude")
        for name in ("air_density", "dust_density", "ozone_density"):
            setattr(self, name, number(getattr(self, name), f"{where}: {name}", low=0))

    @property
    def disc_size(self) -> float:
        """The size Cycles uses: at least 0.0005 rad (0.03°), for numerical precision."""
        return max(self.sun_size, MIN_SUN_SIZE)

    @property
    def model_altitude(self) -> float:
        return min(max(self.altitude, ALTITUDE_RANGE[0]), ALTITUDE_RANGE[1])

    @property
    def cycles_rotation(self) -> float:
        """The rotation Cycles' kernel is given: 2π − (rotation mod 2π)."""
        return 2 * math.pi - (self.sun_rotation % (2 * math.pi))

    @property
    def sun_direction(self) -> np.ndarray:
        """Unit direction towards the sun: rotation 0 faces +Y, 90° faces +X."""
        e, r = self.sun_elevation, self.sun_rotation
        return np.array([math.cos(e) * math.sin(r), math.cos(e) * math.cos(r), math.sin(e)])


def xyz_to_rgb(xyz: np.ndarray) -> np.ndarray:
    return np.maximum(xyz @ XYZ_TO_REC709.T, 0.0)


def _bilinear_clamped(lut: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cycles' linear image lookup with EXTENSION_EXTEND (row 0 at v = 0)."""
    h, w, _ = lut.shape
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    ix0, iy0 = np.clip(x0, 0, w - 1).astype(np.int64), np.clip(y0, 0, h - 1).astype(np.int64)
    ix1, iy1 = np.clip(x0 + 1, 0, w - 1).astype(np.int64), np.clip(y0 + 1, 0, h - 1).astype(np.int64)
    low = lut[iy0, ix0] * (1 - fx) + lut[iy0, ix1] * fx
    high = lut[iy1, ix0] * (1 - fx) + lut[iy1, ix1] * fx
    return low * (1 - fy) + high * fy


def sky_xyz(d: np.ndarray, lut: np.ndarray, params: NishitaParameters) -> np.ndarray:
    """XYZ (n, 3) of the sky without the disc from unit directions d (n, 3)."""
    phi = np.arctan2(d[:, 1], d[:, 0])
    elevation = math.pi / 2 - np.arccos(np.clip(d[:, 2], -1.0, 1.0))
    u = (-phi - math.pi / 2 + params.cycles_rotation) / (2 * math.pi)
    u -= np.floor(u)
    above = d[:, 2] >= 0
    v = np.where(above, np.sqrt(np.maximum(elevation, 0.0) / (math.pi / 2)), -0.5)
    xyz = _bilinear_clamped(lut, u, v)
    fade = np.where(above, 1.0, np.where(d[:, 2] < -0.4, 0.0,
                                         np.maximum(1.0 + 2.5 * d[:, 2], 0.0) ** 3))
    return xyz * fade[:, None]


def sun_disc(params: NishitaParameters, strength: float) -> SunDisc | None:
    """The disc as escaped rays see it, or None where there is none to see (switched off,
    zero intensity or strength, wholly under the horizon)."""
    if (not params.sun_disc or params.sun_intensity == 0 or strength == 0
            or params.sun_elevation + params.disc_size / 2 <= 0):
        return None
    bottom, top = sun_pixels(params.sun_elevation, params.disc_size, params.model_altitude,
                             params.air_density, params.dust_density)
    scale = params.sun_intensity * strength
    return SunDisc(direction=params.sun_direction, size=params.disc_size,
                   elevation=params.sun_elevation, bottom=XYZ_TO_REC709 @ bottom * scale,
                   top=XYZ_TO_REC709 @ top * scale)


def _disc_directions(params: NishitaParameters) -> tuple[np.ndarray, np.ndarray]:
    """Directions over the disc and their solid angles (midpoint rule in polar angle)."""
    half = params.disc_size / 2
    s = params.sun_direction
    helper = np.array([0.0, 0.0, 1.0]) if abs(s[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    t = np.cross(s, helper)
    t /= np.linalg.norm(t)
    b = np.cross(s, t)
    rho = (np.arange(DISC_RINGS) + 0.5) * half / DISC_RINGS
    az = (np.arange(DISC_SPOKES) + 0.5) * 2 * math.pi / DISC_SPOKES
    rho, az = (a.ravel() for a in np.meshgrid(rho, az, indexing="ij"))
    d = (np.cos(rho)[:, None] * s + (np.sin(rho) * np.cos(az))[:, None] * t
         + (np.sin(rho) * np.sin(az))[:, None] * b)
    weight = np.sin(rho) * (half / DISC_RINGS) * (2 * math.pi / DISC_SPOKES)
    return d, weight


def sun_light(params: NishitaParameters, disc: SunDisc | None) -> SunLight | None:
    """The disc as a SunLight: its irradiance ∫ L dω over the disc in linear Rec. 709."""
    if disc is None:
        return None
    d, weight = _disc_directions(params)
    irradiance = (disc.radiance(d) * weight[:, None]).sum(axis=0)
    if not np.any(irradiance > 0):
        return None
    return SunLight(direction=tuple(-params.sun_direction), color=tuple(irradiance),
                    strength=1.0, name="sun disc of the Sky Texture", angle=disc.size)


@dataclass
class NishitaSky:
    texture: EnvironmentTexture       # the sky, baked (no disc)
    disc: SunDisc | None              # the disc as rays see it
    sun: SunLight | None              # the disc's light


def nishita_sky(params: NishitaParameters, strength: float = 1.0,
                size: tuple[int, int] = BAKE_SIZE) -> NishitaSky:
    """The Nishita sky baked as an environment texture (× the Background's strength) and
    its sun disc as a light."""
    strength = number(strength, "sky texture (Nishita): strength", low=0)
    lut = sky_lut(params.sun_elevation, params.model_altitude, params.air_density,
                  params.dust_density, params.ozone_density)
    h, w = size
    pixels = xyz_to_rgb(sky_xyz(pixel_directions(h, w), lut, params)).reshape(h, w, 3)
    disc = sun_disc(params, strength)
    return NishitaSky(EnvironmentTexture(ImageTexture(pixels=pixels), strength=strength),
                      disc, sun_light(params, disc))
