"""Nishita's single-scattering atmosphere as Blender precomputes it (Blender 2.91-4.5,
intern/sky: SKY_nishita_skymodel_precompute_texture and _sun), in NumPy.

The model: a spherical Earth (6360 km) under a 60 km atmosphere, seen from `altitude`
above the ground. Air scatters by Rayleigh (scale height 8 km), dust by Mie (1.2 km,
Cornette-Shanks phase with g = 0.76, extinction 1.11 × scattering), ozone only absorbs
(a tent between 10 and 40 km). Each view ray is cut into 32 segments; at each midpoint
the sun's light, attenuated along the way to it (an 8-point Gauss-Laguerre optical depth)
and along the view ray so far, is scattered towards the camera. The spectrum is kept at
21 wavelengths and turned into CIE XYZ at the end. air, dust and ozone scale the three
densities.

Blender's own quirks are kept, since the point is to give Cycles' numbers: the optical
depth of a segment is counted in full before its in-scattering, and the texture is
computed at latitudes (π/2 + half a row) · (row / rows)², longitudes 2π·column/width − π
(no half-pixel), mirrored about the sun's meridian.
"""
from __future__ import annotations

import math

import numpy as np

from . import nishita_data as D

LUT_SIZE = (128, 512)       # Cycles' sky texture: rows (horizon to zenith) × columns
_EXTINCTION = np.stack([D.RAYLEIGH_COEFF, np.full(21, D.MIE_EXTINCTION * D.MIE_COEFF),
                        D.OZONE_COEFF])                         # (3, 21): per density
_TO_XYZ = D.CMF_XYZ * D.STEP_LAMBDA                              # (21, 3)


def geographical_to_direction(lat, lon) -> np.ndarray:
    lat, lon = np.asarray(lat, np.float64), np.asarray(lon, np.float64)
    return np.stack(np.broadcast_arrays(np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon),
                                        np.sin(lat)), axis=-1)


def densities(height: np.ndarray) -> np.ndarray:
    """(…, 3) Rayleigh, Mie and ozone densities (relative) at heights above sea level;
    the ozone's tent, 0 at 10 and 40 km and 1 at 25 km, written as one expression."""
    out = np.empty(np.shape(height) + (3,))
    _add_densities(height, out, 1.0, assign=True)
    return out


def _add_densities(height: np.ndarray, out: np.ndarray, weight: float,
                   assign: bool = False) -> None:
    """out[..., :] (+)= weight × densities(height), without stacking temporaries."""
    parts = (np.exp(height * (-1.0 / D.RAYLEIGH_SCALE)),
             np.exp(height * (-1.0 / D.MIE_SCALE)),
             np.maximum(1.0 - np.abs(height - 25000.0) * (1.0 / 15000.0), 0.0))
    for i, part in enumerate(parts):
        if assign:
            out[..., i] = part if weight == 1.0 else weight * part
        else:
            out[..., i] += weight * part


def phases(mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayleigh and Mie phase functions at the cosine mu of the scattering angle."""
    g2 = D.MIE_G ** 2
    rayleigh = 3.0 / (16.0 * math.pi) * (1.0 + mu * mu)
    mie = (3.0 * (1.0 - g2) * (1.0 + mu * mu)) / (
        8.0 * math.pi * (2.0 + g2) * (1.0 + g2 - 2.0 * D.MIE_G * mu) ** 1.5)
    return rayleigh, mie


def _to_space(r2: np.ndarray, along: np.ndarray) -> np.ndarray:
    """Distance to the atmosphere's edge from a point at squared radius r2 along a unit
    direction whose dot product with the point is `along` (the ray-sphere root)."""
    return -along + np.sqrt(np.maximum(along * along - r2 + D.ATMOSPHERE_RADIUS ** 2, 0.0))


def _depth_to_space(r2: np.ndarray, along: np.ndarray) -> np.ndarray:
    """(…, 3) Rayleigh, Mie and ozone optical depths (unscaled) from a point at squared
    radius r2 to space, along a direction of dot product `along` with the point: the
    Gauss-Laguerre rule over the segment. Radii come from r2 + 2 t·along + t², so no
    vectors are formed."""
    length = _to_space(r2, along)
    depth = np.zeros(r2.shape + (3,))
    for node, weight in zip(D.QUADRATURE_NODES, D.QUADRATURE_WEIGHTS):
        t = node * length
        _add_densities(np.sqrt(r2 + t * (2 * along + t)) - D.EARTH_RADIUS, depth, weight)
    return depth * length[..., None]


def optical_depth(pos: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(…, 3) optical depths (unscaled) from points pos along unit directions d to space."""
    pos, d = np.broadcast_arrays(np.asarray(pos, np.float64), np.asarray(d, np.float64))
    return _depth_to_space(np.einsum("...i,...i->...", pos, pos),
                           np.einsum("...i,...i->...", pos, d))


def single_scattering_xyz(dirs: np.ndarray, sun: np.ndarray, altitude: float,
                          scale: np.ndarray) -> np.ndarray:
    """CIE XYZ radiance (n, 3) in-scattered towards a camera at `altitude` from unit
    directions dirs (n, 3); sun is the unit direction to the sun, scale (3,) = air, dust,
    ozone."""
    rc = D.EARTH_RADIUS + altitude                      # the camera is at (0, 0, rc)
    length = _to_space(np.full(len(dirs), rc * rc), rc * dirs[:, 2])
    seg = length / D.STEPS
    t = seg[:, None] * (np.arange(D.STEPS) + 0.5)                        # (n, S)
    r2 = rc * rc + t * (2 * rc * dirs[:, 2:3] + t)
    along_sun = rc * sun[2] + t * (dirs @ sun)[:, None]                  # point · sun
    dens = scale * densities(np.sqrt(r2) - D.EARTH_RADIUS)               # (n, S, 3)
    depth = np.cumsum(dens, axis=1) * seg[:, None, None]                 # view ray so far
    depth += scale * _depth_to_space(r2, along_sun)
    # Blender asks whether the sun's ray meets the ground only when the sun is below
    # the horizon (its z < 0): the root of the ray-sphere quadratic exists.
    lit = ~((sun[2] < 0) & (along_sun * along_sun - r2 + D.EARTH_RADIUS ** 2 >= 0))
    # float32 from here: 21 wavelengths a point are most of the work. A sun below the
    # horizon gives huge depths through the Earth, clipped so that the cast stays finite.
    attenuation = np.exp(-(np.minimum(depth, 1e30).astype(np.float32)
                           @ _EXTINCTION.astype(np.float32)))
    attenuation *= lit[..., None]                                        # (n, S, 21)
    rayleigh = np.einsum("ns,nsw->nw", dens[..., 0].astype(np.float32), attenuation)
    mie = np.einsum("ns,nsw->nw", dens[..., 1].astype(np.float32), attenuation)
    p_r, p_m = phases(dirs @ sun)
    spectrum = (D.RAYLEIGH_COEFF * p_r[:, None] * rayleigh
                + D.MIE_COEFF * p_m[:, None] * mie) * (D.IRRADIANCE * seg[:, None])
    return spectrum @ _TO_XYZ


def sky_lut(sun_elevation: float, altitude: float, air: float, dust: float, ozone: float,
            size: tuple[int, int] = LUT_SIZE) -> np.ndarray:
    """Blender's precomputed sky (rows, columns, 3) in XYZ: row 0 the horizon, the sun's
    meridian between the middle columns, the two halves mirrored."""
    rows, width = size
    half = width // 2
    lat = (math.pi / 2 + math.pi / 4 / rows) * (np.arange(rows) / rows) ** 2
    lon = 2 * math.pi / width * np.arange(half) - math.pi
    dirs = geographical_to_direction(lat[:, None], lon[None, :]).reshape(-1, 3)
    sun = geographical_to_direction(sun_elevation, 0.0)
    scale = np.array([air, dust, ozone], np.float64)
    xyz = np.concatenate([single_scattering_xyz(chunk, sun, altitude, scale)
                          for chunk in np.array_split(dirs, max(1, len(dirs) // 4096))])
    left = xyz.reshape(rows, half, 3)
    return np.concatenate([left, left[:, ::-1]], axis=1)


def sun_pixels(sun_elevation: float, sun_size: float, altitude: float, air: float,
               dust: float) -> tuple[np.ndarray, np.ndarray]:
    """XYZ radiance of the sun disc at its bottom and top edge (elevations clamped at the
    horizon): the irradiance through the atmosphere over the disc's solid angle (ozone
    is left out here, as Blender leaves it out)."""
    half = sun_size / 2
    solid_angle = 2 * math.pi * (1 - math.cos(half))
    camera = np.array([0.0, 0.0, D.EARTH_RADIUS + altitude])
    out = []
    for elevation in (max(sun_elevation - half, 0.0), max(sun_elevation + half, 0.0)):
        depth = optical_depth(camera, geographical_to_direction(elevation, 0.0))
        tau = D.RAYLEIGH_COEFF * depth[0] * air + D.MIE_EXTINCTION * D.MIE_COEFF * depth[1] * dust
        out.append((D.IRRADIANCE * np.exp(-tau) / solid_angle) @ _TO_XYZ)
    return out[0], out[1]
