"""A homogeneous participating medium: what fills a closed mesh, a glass, or the world.

Coefficients are per unit of scene length (Blender's density × colour, per metre), per RGB
channel: absorption σa, scattering σs (extinction σt = σa + σs), emission (radiance per
unit length), and the Henyey–Greenstein anisotropy g of the scattering.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import colour, number
from ..errors import SceneError

MAX_ANISOTROPY = 0.99     # |g| → 1 is a delta lobe no finite number of steps resolves


@dataclass
class Volume:
    absorption: tuple = (0.0, 0.0, 0.0)
    scattering: tuple = (0.0, 0.0, 0.0)
    emission: tuple = (0.0, 0.0, 0.0)
    anisotropy: float = 0.0

    def __post_init__(self):
        self.check("volume")

    def check(self, where: str) -> "Volume":
        """Convert and check every field, naming `where` (the material or the world)."""
        self.absorption = colour(self.absorption, f"{where}: volume absorption")
        self.scattering = colour(self.scattering, f"{where}: volume scattering")
        self.emission = colour(self.emission, f"{where}: volume emission")
        self.anisotropy = number(self.anisotropy, f"{where}: volume anisotropy",
                                 low=-MAX_ANISOTROPY, high=MAX_ANISOTROPY)
        return self

    @property
    def extinction(self) -> np.ndarray:
        return self.absorption + self.scattering

    @property
    def scatters(self) -> bool:
        return bool(np.any(self.scattering > 0))

    @property
    def is_empty(self) -> bool:
        return not (np.any(self.extinction > 0) or np.any(self.emission > 0))


def checked_volume(volume, where: str) -> Volume | None:
    """A Volume (or None), checked; anything else is a SceneError naming `where`."""
    if volume is None:
        return None
    if not isinstance(volume, Volume):
        raise SceneError(f"{where}: volume must be a core.Volume, got {type(volume).__name__}")
    return volume.check(where)
