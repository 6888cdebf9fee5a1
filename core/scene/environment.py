"""An environment texture: an equirectangular image around the scene, seen by the rays
that escape (camera, reflection and refraction rays), mapped as Blender's Environment
Texture node maps it.

The node looks up the image with the escaped ray's direction, after an optional Mapping
node (an affine map: vector = matrix · direction + offset). Cycles' equirectangular
convention: u = (π − atan2(y, x)) / 2π, v = 1 − acos(z / |v|) / π, so the middle of the
image faces +X, its left edge −X, +Y a quarter in, and its top row the zenith.

The environment lights nothing else: Whitted lights surfaces with explicit lights only
(and the ambient term with the world colour), so a diffuse surface does not see it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import number
from ..errors import SceneError
from .material import ImageTexture


@dataclass
class EnvironmentTexture:
    image: ImageTexture
    strength: float = 1.0
    matrix: np.ndarray = field(default_factory=lambda: np.eye(3))
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        if not isinstance(self.image, ImageTexture):
            raise SceneError(f"environment texture: image must be a core.ImageTexture, got "
                             f"{type(self.image).__name__}")
        self.strength = number(self.strength, "environment texture: strength", low=0)
        self.matrix = _finite(self.matrix, (3, 3), "matrix")
        self.offset = _finite(self.offset, (3,), "offset")

    def radiance(self, d: np.ndarray) -> np.ndarray:
        """Radiance (n, 3) arriving from the unit directions d (n, 3)."""
        return self.strength * equirectangular_lookup(self.image.pixels,
                                                      equirectangular_uv(self.vector(d)))

    def vector(self, d: np.ndarray) -> np.ndarray:
        return d @ self.matrix.T + self.offset


def _finite(value, shape: tuple, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError(f"environment texture: {name} must be numbers") from None
    if arr.shape != shape:
        raise SceneError(f"environment texture: {name} must have shape {shape}, got "
                         f"{arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SceneError(f"environment texture: {name} must be finite, got {arr.tolist()}")
    return np.ascontiguousarray(arr)


def equirectangular_uv(v: np.ndarray) -> np.ndarray:
    """Cycles' direction_to_equirectangular; the zero vector maps to (0, 0) as there."""
    length = np.sqrt(np.einsum("ij,ij->i", v, v))
    zero = length == 0
    u = (math.pi - np.arctan2(v[:, 1], v[:, 0])) / (2 * math.pi)
    cos_theta = np.clip(v[:, 2] / np.where(zero, 1.0, length), -1.0, 1.0)
    w = 1 - np.arccos(cos_theta) / math.pi
    return np.stack([np.where(zero, 0.0, u), np.where(zero, 0.0, w)], axis=1)


def equirectangular_lookup(pixels: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear, wrapping around in u and clamped at the poles in v (row 0 is the top)."""
    h, w, _ = pixels.shape
    x = (uv[:, 0] % 1.0) * w - 0.5
    y = np.clip((1.0 - uv[:, 1]) * h - 0.5, 0.0, h - 1.0)
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0 = x0.astype(np.int64) % w
    y0 = y0.astype(np.int64)
    x1, y1 = (x0 + 1) % w, np.minimum(y0 + 1, h - 1)
    top = pixels[y0, x0] * (1 - fx) + pixels[y0, x1] * fx
    bottom = pixels[y1, x0] * (1 - fx) + pixels[y1, x1] * fx
    return (top * (1 - fy) + bottom * fy).astype(np.float64)
