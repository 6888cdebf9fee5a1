"""What perturbs a material's shading normal: Blender's Normal Map (tangent space) and Bump
nodes, as scene data (core/reference/bump.py and core/kernels/bump.py apply them)."""
from __future__ import annotations

from dataclasses import dataclass

from ..checks import colour, number
from ..errors import SceneError
from ..nodes import ShaderProgram


@dataclass
class NormalMap:
    """Tangent-space Normal Map: `color` (Non-Color, 0.5 0.5 1 is no change) is a constant
    RGB or a shader program; `strength` blends between the shading normal and the map's."""
    color: ShaderProgram | tuple = (0.5, 0.5, 1.0)
    strength: float = 1.0

    def __post_init__(self):
        if not isinstance(self.color, ShaderProgram):
            self.color = colour(self.color, "NormalMap.color")
        self.strength = number(self.strength, "NormalMap.strength", low=0)


@dataclass
class Bump:
    """Bump: the shading normal tilted by the surface gradient of `height` (a shader program
    whose channel 0 is the height) times `distance`, blended in by `strength`."""
    height: ShaderProgram
    strength: float = 1.0
    distance: float = 1.0
    invert: bool = False

    def __post_init__(self):
        if not isinstance(self.height, ShaderProgram):
            raise SceneError(f"Bump.height must be a ShaderProgram, got "
                             f"{type(self.height).__name__}")
        self.strength = number(self.strength, "Bump.strength", low=0, high=1)
        self.distance = number(self.distance, "Bump.distance")
        self.invert = bool(self.invert)

    @property
    def signed_distance(self) -> float:
        return -self.distance if self.invert else self.distance


Perturbation = NormalMap | Bump
PERTURBATION_TYPES = (NormalMap, Bump)
