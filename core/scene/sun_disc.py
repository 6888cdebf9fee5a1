"""The Nishita Sky Texture's sun disc as rays see it: its radiance evaluated per escaped
ray, as Cycles 4.5's kernel evaluates it (kernel/svm/sky.h), not baked, since a pixel of
the baked sky is coarser than the disc.

Inside the disc (within half its size of the sun's direction, above the horizon) the
radiance is the sun's bottom and top edge interpolated by elevation, then limb-darkened,
1 − 0.6 (1 − sqrt(1 − (angle / half size)²)); Cycles converts to RGB after interpolating
in XYZ, which is the same as interpolating the edges' unclamped RGB and clamping after,
so the edges are kept in RGB (× sun intensity × the Background's strength).

Camera, mirror and refraction rays that escape see it (as the world's visibility switches
allow); a rough lobe's rays do not, since the disc's sun light adds the lobe's highlight
(the same split as lamps, core/wavefront/seen_lights.py). core/kernels/sun_disc.py is the
compiled twin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import number, unit3, vec3

LIMB_DARKENING = 0.6


@dataclass
class SunDisc:
    direction: tuple            # unit direction towards the sun
    size: float                 # angular diameter (radians)
    elevation: float            # the sun's elevation (radians), as the node gives it
    bottom: tuple               # linear RGB radiance at the disc's bottom and top edge,
    top: tuple                  #   before clamping at 0

    def __post_init__(self):
        where = "sun disc"
        self.direction = unit3(self.direction, f"{where}: direction")
        self.size = number(self.size, f"{where}: size", low=0, high=math.pi, low_open=True)
        self.elevation = number(self.elevation, f"{where}: elevation")
        self.bottom = vec3(self.bottom, f"{where}: bottom")
        self.top = vec3(self.top, f"{where}: top")

    def document(self) -> dict:
        return {"direction": self.direction.tolist(), "size": self.size,
                "elevation": self.elevation, "bottom": self.bottom.tolist(),
                "top": self.top.tolist()}

    def radiance(self, d: np.ndarray) -> np.ndarray:
        """Linear RGB radiance (n, 3) towards unit directions d (n, 3); 0 off the disc."""
        half = self.size / 2
        angle = np.arccos(np.clip(d @ self.direction, -1.0, 1.0))
        inside = (d[:, 2] >= 0) & (angle < half) & (self.elevation + half > 0)
        elevation = math.pi / 2 - np.arccos(np.clip(d[:, 2], -1.0, 1.0))
        if self.elevation - half > 0:
            y = (elevation - self.elevation) / self.size + 0.5
        else:                           # the disc cut by the horizon: its visible part
            y = elevation / (self.elevation + half)
        rgb = np.maximum(self.bottom + y[:, None] * (self.top - self.bottom), 0.0)
        ratio = np.minimum(angle / half, 1.0)
        limb = 1 - LIMB_DARKENING * (1 - np.sqrt(1 - ratio * ratio))
        return np.where(inside[:, None], rgb * limb[:, None], 0.0)
