"""Light sources in Blender's units, and what each delivers to a set of shading points.

Every light answers `incident(p, u1, u2)`: for shading points p (N,3) and one sample per
point (uniform numbers u1, u2 for lights with an extent) it returns the direction towards
the light `wi`, the distance to the sampled point `dist` (inf for the sun) and the
irradiance at normal incidence `E` (N,3) in W/m². A Lambert surface then reflects
L = ρ/π · E · cosθ, which is what Cycles gives for the same light (DESIGN.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import colour, flag, number, unit3, vec3
from ..errors import SceneError

FOUR_PI = 4.0 * math.pi


def _label(light) -> str:
    kind = type(light).__name__
    return f"{kind} {light.name!r}" if light.name else kind


def _safe_normalize(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    length = np.sqrt(np.einsum("ij,ij->i", v, v))
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = v / np.where(length > 0, length, 1.0)[:, None]
    return unit, length


def _orthonormal_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to each unit vector in n (Duff et al. 2017)."""
    sign = np.where(n[:, 2] >= 0, 1.0, -1.0)
    a = -1.0 / (sign + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    t = np.stack([1 + sign * n[:, 0] ** 2 * a, sign * b, -sign * n[:, 0]], axis=1)
    s = np.stack([b, sign + n[:, 1] ** 2 * a, -n[:, 1]], axis=1)
    return t, s


def _disk_point(u1: np.ndarray, u2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Concentric map of the unit square onto the unit disk (Shirley & Chiu)."""
    a = 2 * u1 - 1
    b = 2 * u2 - 1
    use_a = np.abs(a) > np.abs(b)
    safe_a = np.where(a == 0, 1.0, a)
    safe_b = np.where(b == 0, 1.0, b)
    r = np.where(use_a, a, b)
    phi = np.where(use_a, (math.pi / 4) * (b / safe_a), math.pi / 2 - (math.pi / 4) * (a / safe_b))
    zero = (a == 0) & (b == 0)
    r = np.where(zero, 0.0, r)
    return r * np.cos(phi), r * np.sin(phi)


VISIBILITY = ("visible_camera", "visible_glossy", "visible_transmission")


def _check_visibility(light, where: str) -> None:
    for name in VISIBILITY:
        setattr(light, name, flag(getattr(light, name), f"{where}: {name}"))


@dataclass
class PointLight:
    """Blender point light: power P [W] gives E = P/(4π d²). radius > 0 gives soft shadows."""
    position: tuple = (0.0, 0.0, 5.0)
    color: tuple = (1.0, 1.0, 1.0)
    power: float = 1000.0
    radius: float = 0.0
    cast_shadow: bool = True
    name: str = ""
    # Which rays see the light itself (Blender's object Ray Visibility; Cycles' defaults).
    visible_camera: bool = False
    visible_glossy: bool = True
    visible_transmission: bool = True

    def __post_init__(self):
        where = _label(self)
        self.position = vec3(self.position, f"{where}: position")
        self.color = colour(self.color, f"{where}: color")
        self.power = number(self.power, f"{where}: power", low=0)
        self.radius = number(self.radius, f"{where}: radius", low=0)
        self.cast_shadow = flag(self.cast_shadow, f"{where}: cast_shadow")
        _check_visibility(self, where)

    @property
    def has_extent(self) -> bool:
        return self.radius > 0

    @property
    def is_black(self) -> bool:
        return self.power == 0 or not np.any(self.color > 0)

    def _sampled_position(self, p, u1, u2):
        if not self.has_extent:
            return np.broadcast_to(self.position, p.shape)
        # A disk of the light's radius facing the shading point: its silhouette.
        axis, _ = _safe_normalize(p - self.position)
        t, s = _orthonormal_basis(axis)
        dx, dy = _disk_point(u1, u2)
        return self.position + self.radius * (dx[:, None] * t + dy[:, None] * s)

    def incident(self, p, u1, u2):
        wi, dist = _safe_normalize(self._sampled_position(p, u1, u2) - p)
        with np.errstate(divide="ignore"):
            falloff = np.where(dist > 0, 1.0 / (dist * dist), 0.0)
        scale = self.power / FOUR_PI * falloff * self.attenuation(-wi)
        return wi, dist, scale[:, None] * self.color

    def attenuation(self, direction_from_light: np.ndarray) -> np.ndarray:
        return np.ones(len(direction_from_light))


@dataclass
class SpotLight(PointLight):
    """Blender spot: a point light masked to a cone of full angle `spot_size` (radians).

    `blend` softens the edge the way Cycles does: smoothstep over the outer
    blend·(1 − cos(spot_size/2)) of the cone's cosine range.
    """
    direction: tuple = (0.0, 0.0, -1.0)
    spot_size: float = math.radians(45.0)
    blend: float = 0.15

    def __post_init__(self):
        super().__post_init__()
        where = _label(self)
        self.direction = unit3(self.direction, f"{where}: direction")
        self.spot_size = number(self.spot_size, f"{where}: spot_size", low=0, low_open=True,
                                high=math.pi)
        self.blend = number(self.blend, f"{where}: blend", low=0, high=1)

    def attenuation(self, direction_from_light):
        cos_half = math.cos(self.spot_size / 2)
        cos_a = direction_from_light @ self.direction
        if self.blend == 0:
            return (cos_a > cos_half).astype(np.float64)
        x = np.clip((cos_a - cos_half) / (self.blend * (1 - cos_half)), 0.0, 1.0)
        return x * x * (3 - 2 * x)


@dataclass
class SunLight:
    """Blender sun: strength S [W/m²] arriving from -direction; E = S, no falloff.

    `angle` > 0 (the sun's angular diameter, radians) gives soft shadows: each sample comes
    from a direction uniform in the cone of half that angle about the sun, carrying E = S
    (the irradiance of a small disc, whose directions differ from its centre's by less
    than the angle: a cosine error under angle²/8)."""
    direction: tuple = (0.0, 0.0, -1.0)
    color: tuple = (1.0, 1.0, 1.0)
    strength: float = 1.0
    cast_shadow: bool = True
    name: str = ""
    angle: float = 0.0

    def __post_init__(self):
        where = _label(self)
        self.direction = unit3(self.direction, f"{where}: direction")
        self.color = colour(self.color, f"{where}: color")
        self.strength = number(self.strength, f"{where}: strength", low=0)
        self.cast_shadow = flag(self.cast_shadow, f"{where}: cast_shadow")
        self.angle = number(self.angle, f"{where}: angle", low=0, high=math.pi)

    @property
    def has_extent(self) -> bool:
        return self.angle > 0

    @property
    def is_black(self) -> bool:
        return self.strength == 0 or not np.any(self.color > 0)

    def incident(self, p, u1, u2):
        n = len(p)
        E = np.broadcast_to(self.strength * self.color, (n, 3))
        if self.angle == 0:
            return np.broadcast_to(-self.direction, (n, 3)), np.full(n, np.inf), E
        return cone_directions(-self.direction, self.angle / 2, u1, u2), np.full(n, np.inf), E


def cone_directions(axis: np.ndarray, half: float, u1: np.ndarray, u2: np.ndarray):
    """Directions uniform in solid angle within `half` of the unit axis (n, 3)."""
    cos_t = 1.0 - u1 * (1.0 - math.cos(half))
    sin_t = np.sqrt(np.maximum(1.0 - cos_t * cos_t, 0.0))
    phi = 2 * math.pi * u2
    t, s = _orthonormal_basis(np.asarray(axis, np.float64).reshape(1, 3))
    return ((sin_t * np.cos(phi))[:, None] * t + (sin_t * np.sin(phi))[:, None] * s
            + cos_t[:, None] * axis)


AREA_SHAPES = ("SQUARE", "RECTANGLE", "DISK", "ELLIPSE")


@dataclass
class AreaLight:
    """Blender area light: one-sided Lambert emitter of power P [W] over area A.

    Its radiance is P/(π A); it faces `direction` (Blender's local -Z), with `size_x`
    along `axis_u`. Sampled with `RenderSettings.area_samples` stratified points.
    """
    position: tuple = (0.0, 0.0, 5.0)
    direction: tuple = (0.0, 0.0, -1.0)
    axis_u: tuple = (1.0, 0.0, 0.0)
    size_x: float = 1.0
    size_y: float = 1.0
    shape: str = "SQUARE"
    color: tuple = (1.0, 1.0, 1.0)
    power: float = 1000.0
    cast_shadow: bool = True
    name: str = ""
    # Which rays see the light itself (Blender's object Ray Visibility; Cycles' defaults).
    visible_camera: bool = False
    visible_glossy: bool = True
    visible_transmission: bool = True

    def __post_init__(self):
        where = _label(self)
        _check_visibility(self, where)
        self.position = vec3(self.position, f"{where}: position")
        self.direction = unit3(self.direction, f"{where}: direction")
        u = vec3(self.axis_u, f"{where}: axis_u")
        u = u - (u @ self.direction) * self.direction
        self.axis_u = unit3(u, f"{where}: axis_u (perpendicular part)")
        self.axis_v = np.cross(self.direction, self.axis_u)
        self.shape = str(self.shape).upper()
        if self.shape not in AREA_SHAPES:
            raise SceneError(f"{where}: shape must be one of {', '.join(AREA_SHAPES)}, "
                             f"got {self.shape!r}")
        self.size_x = number(self.size_x, f"{where}: size_x", low=0, low_open=True)
        self.size_y = number(self.size_y if self.shape in ("RECTANGLE", "ELLIPSE") else self.size_x,
                             f"{where}: size_y", low=0, low_open=True)
        self.color = colour(self.color, f"{where}: color")
        self.power = number(self.power, f"{where}: power", low=0)
        self.cast_shadow = flag(self.cast_shadow, f"{where}: cast_shadow")

    has_extent = True

    @property
    def area(self) -> float:
        rect = self.size_x * self.size_y
        return rect * math.pi / 4 if self.shape in ("DISK", "ELLIPSE") else rect

    @property
    def is_black(self) -> bool:
        return self.power == 0 or not np.any(self.color > 0)

    def incident(self, p, u1, u2):
        if self.shape in ("DISK", "ELLIPSE"):
            dx, dy = _disk_point(u1, u2)
            dx, dy = dx * 0.5, dy * 0.5
        else:
            dx, dy = u1 - 0.5, u2 - 0.5
        q = (self.position + (dx * self.size_x)[:, None] * self.axis_u
             + (dy * self.size_y)[:, None] * self.axis_v)
        wi, dist = _safe_normalize(q - p)
        cos_light = np.maximum(-(wi @ self.direction), 0.0)
        with np.errstate(divide="ignore"):
            falloff = np.where(dist > 0, 1.0 / (dist * dist), 0.0)
        # Radiance P/(πA) times the solid angle A·cos/d² of this sample's share of the light.
        scale = self.power / math.pi * cos_light * falloff
        return wi, dist, scale[:, None] * self.color


Light = PointLight | SpotLight | SunLight | AreaLight
