"""The world as a light: a constant world colour, or an equirectangular environment
texture, sampled at shading points with shadow rays (as Cycles' background light).

Like every light it answers `incident`, with the shading normal as well: wi, an infinite
distance and E = L(wi) / pdf(wi), so that a Lambert surface's ρ/π · E · cosθ averaged over
the samples estimates ρ/π ∫ L cosθ dω.

- A constant colour L is sampled cosine-weighted about the shading normal: pdf = cosθ/π,
  E = π L / cosθ, and an unoccluded point gets exactly ρ L, whatever the sample count.
- An environment texture is sampled by its luminance: a pixel is picked from the marginal
  CDF over rows and the conditional CDF over the picked row's columns, weighted by sin θ
  (the solid angle of an equirectangular pixel), then a point uniformly within it; the
  solid-angle pdf is p_pixel · w·h / (2π² sin θ). The weights are each pixel's largest
  neighbouring luminance, since the bilinear lookup spreads a pixel into its neighbours:
  a pdf of zero where the lookup is not would lose light.
- A Mapping node's linear part M maps the sampled texture direction v back to d ∝ M⁻¹v,
  with the Jacobian |det M| / |M d|³; with an offset (a POINT mapping's location) the map
  from directions to the texture is not one of directions, and the sphere is sampled
  uniformly instead (unbiased, noisier).

core/kernels/light.py compiles the same sampling (the `world` tuple of WorldLightArrays).
"""
from __future__ import annotations

import math

import numpy as np

from .environment import EnvironmentTexture

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])     # Rec. 709, as Cycles' scene linear


def _pick(cdf: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the first CDF entry above u, and u stretched back to [0, 1) within it."""
    i = np.minimum(np.searchsorted(cdf, u, side="right"), len(cdf) - 1)
    low = np.where(i > 0, cdf[np.maximum(i - 1, 0)], 0.0)
    width = cdf[i] - low
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(width > 0, (u - low) / width, 0.0)
    return i, np.clip(v, 0.0, np.nextafter(1.0, 0.0))


def _cosine_directions(n: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """Cosine-weighted unit directions about the unit normals n (Malley: a disk lifted)."""
    from .lights import _disk_point, _orthonormal_basis
    t, s = _orthonormal_basis(n)
    dx, dy = _disk_point(u1, u2)
    dz = np.sqrt(np.maximum(1.0 - dx * dx - dy * dy, 0.0))
    return dx[:, None] * t + dy[:, None] * s + dz[:, None] * n


def map_weights(pixels: np.ndarray) -> np.ndarray:
    """(h, w) sampling weights: the largest luminance among each pixel and its neighbours
    (wrapping in u, clamped at the poles), times sin θ at the row's centre."""
    lum = np.maximum(pixels[:, :, :3] @ LUMINANCE, 0.0)
    wide = np.maximum(lum, np.maximum(np.roll(lum, 1, axis=1), np.roll(lum, -1, axis=1)))
    tall = wide.copy()
    tall[1:] = np.maximum(tall[1:], wide[:-1])
    tall[:-1] = np.maximum(tall[:-1], wide[1:])
    h = len(pixels)
    sin_theta = np.sin(math.pi * (np.arange(h) + 0.5) / h)
    return tall * sin_theta[:, None]


class WorldLight:
    """What the world delivers to shading points (core/scene/scene.py World, lighting
    "light"); built for a render by core/scene/emitters.py scene_lights."""

    has_extent = True
    cast_shadow = True
    needs_normal = True       # incident() takes the shading normal too
    name = "world"

    def __init__(self, color, texture: EnvironmentTexture | None):
        self.color = np.asarray(color, dtype=np.float64)
        self.texture = texture
        self.uniform = False
        if texture is not None:
            self._build_cdf(texture)

    @property
    def is_black(self) -> bool:
        if self.texture is None:
            return not np.any(self.color > 0)
        return self.texture.strength == 0 or not np.any(self.texture.image.pixels[..., :3] > 0)

    def _build_cdf(self, texture: EnvironmentTexture) -> None:
        weights = map_weights(texture.image.pixels)
        rows = weights.sum(axis=1)
        total = rows.sum()
        self.h, self.w = weights.shape
        safe_rows = np.where(rows > 0, rows, 1.0)
        self.col_cdf = np.cumsum(weights, axis=1) / safe_rows[:, None]
        self.col_cdf[rows == 0] = (np.arange(self.w) + 1.0) / self.w
        self.col_cdf[:, -1] = 1.0
        self.row_cdf = np.cumsum(rows) / (total if total > 0 else 1.0)
        self.row_cdf[-1] = 1.0
        # The probability of each pixel (a zero total makes the light black anyway).
        self.pixel_p = weights / (total if total > 0 else 1.0)
        det = float(np.linalg.det(texture.matrix))
        self.uniform = bool(np.any(texture.offset != 0) or abs(det) < 1e-12)
        self.det = abs(det)
        self.inverse = np.linalg.inv(texture.matrix) if not self.uniform else np.eye(3)

    def incident(self, p, u1, u2, ns):
        n = len(p)
        dist = np.full(n, np.inf)
        if self.texture is None:
            wi = _cosine_directions(ns, u1, u2)
            cos = np.maximum(np.einsum("ij,ij->i", wi, ns), 1e-12)
            return wi, dist, (math.pi / cos)[:, None] * self.color
        if self.uniform:
            z = 1.0 - 2.0 * u1
            r = np.sqrt(np.maximum(1.0 - z * z, 0.0))
            phi = 2 * math.pi * u2
            wi = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
            return wi, dist, 4 * math.pi * self.texture.radiance(wi)
        wi, pdf = self._sample_map(u1, u2)
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(pdf > 0, 1.0 / pdf, 0.0)
        return wi, dist, scale[:, None] * self.texture.radiance(wi)

    def _sample_map(self, u1, u2):
        """Directions by the map's CDF and their solid-angle pdf."""
        row, fy = _pick(self.row_cdf, u1)
        col = np.empty(len(u1), np.int64)
        fx = np.empty(len(u1))
        for r in np.unique(row):        # few distinct rows per batch
            sel = row == r
            col[sel], fx[sel] = _pick(self.col_cdf[r], u2[sel])
        theta = math.pi * (row + fy) / self.h
        phi = math.pi - 2 * math.pi * (col + fx) / self.w
        sin_theta = np.sin(theta)
        v = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), np.cos(theta)], axis=1)
        d = v @ self.inverse.T
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        d = d / length[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            pdf_v = np.where(sin_theta > 0, self.pixel_p[row, col] * self.w * self.h
                             / (2 * math.pi ** 2 * sin_theta), 0.0)
        # |M d| for the unit d is 1/length: the Jacobian |det M| / |M d|³.
        return d, pdf_v * self.det * length ** 3
