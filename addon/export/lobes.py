"""The Whitted coefficients a shader node becomes (`Lobes`), and the optics of the mapping:
F0 and IOR, Principled's Specular IOR Level.
addon/export/material.py walks the node tree and combines these."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...core import CheckerTexture, ImageTexture, Material
from ...core.nodes import ShaderProgram, scaled_program


@dataclass
class Lobes:
    diffuse: np.ndarray = field(default_factory=lambda: np.zeros(3))
    specular: np.ndarray = field(default_factory=lambda: np.zeros(3))
    shininess: float = 50.0
    reflect: np.ndarray = field(default_factory=lambda: np.zeros(3))
    transmit: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ior: float = 1.5
    emission: np.ndarray = field(default_factory=lambda: np.zeros(3))
    texture: object = None      # replaces `diffuse` where set, times texture_weight
    texture_weight: np.ndarray = field(default_factory=lambda: np.ones(3))
    fresnel_reflect: np.ndarray = field(default_factory=lambda: np.zeros(3))
    roughness: float = 0.0      # of reflect, fresnel_reflect and transmit
    multiscatter: np.ndarray | None = None   # Multiscatter GGX's mean Fresnel, or None

    def scaled(self, w: float) -> "Lobes":
        return Lobes(self.diffuse * w, self.specular * w, self.shininess, self.reflect * w,
                     self.transmit * w, self.ior, self.emission * w, self.texture,
                     self.texture_weight * w, self.fresnel_reflect * w, self.roughness,
                     self.multiscatter)

    @property
    def mirror_weight(self) -> float:
        return float(np.max(self.reflect + self.fresnel_reflect + self.transmit))

    def plus(self, other: "Lobes") -> "Lobes":
        # Exponent and IOR come from whichever side actually has that lobe; the core has one
        # roughness per material, so two mirror-like lobes share their weighted mean.
        shininess = other.shininess if other.specular.any() else self.shininess
        ior = other.ior if (other.transmit.any() or other.fresnel_reflect.any()) else self.ior
        textured = self if self.texture is not None else other
        weights = self.mirror_weight, other.mirror_weight
        roughness = (float(np.average([self.roughness, other.roughness], weights=weights))
                     if sum(weights) > 0 else max(self.roughness, other.roughness))
        return Lobes(self.diffuse + other.diffuse, self.specular + other.specular, shininess,
                     self.reflect + other.reflect, self.transmit + other.transmit, ior,
                     self.emission + other.emission, textured.texture, textured.texture_weight,
                     self.fresnel_reflect + other.fresnel_reflect, roughness,
                     _mean_multiscatter(self, other))

    def material(self, name: str) -> Material:
        clip = lambda c: tuple(float(v) for v in np.clip(c, 0.0, None))
        return Material(diffuse=clip(self.diffuse), specular=clip(self.specular),
                        shininess=self.shininess, reflect=clip(self.reflect),
                        transmit=clip(self.transmit), ior=self.ior, emission=clip(self.emission),
                        texture=weighted_texture(self.texture, self.texture_weight),
                        fresnel_reflect=clip(self.fresnel_reflect),
                        roughness=float(np.clip(self.roughness, 0.0, 1.0)),
                        multiscatter=(None if self.multiscatter is None
                                      else clip(np.minimum(self.multiscatter, 1.0))),
                        name=name)


def _mean_multiscatter(a: Lobes, b: Lobes):
    """The core has one rough lobe per material: a Multiscatter side lends it its mean
    Fresnel, two of them their mean weighted by what each reflects."""
    if a.multiscatter is None or b.multiscatter is None:
        return a.multiscatter if b.multiscatter is None else b.multiscatter
    wa, wb = a.mirror_weight, b.mirror_weight
    if wa + wb <= 0:
        return a.multiscatter
    return (wa * a.multiscatter + wb * b.multiscatter) / (wa + wb)


def weighted_texture(texture, weight: np.ndarray):
    """The texture times a per-channel weight (a Principled BSDF's diffuse share, a Mix
    factor), baked in: core textures replace the diffuse colour rather than scale it."""
    if texture is None or np.allclose(weight, 1.0):
        return texture
    if isinstance(texture, ShaderProgram):
        return scaled_program(texture, weight)
    if isinstance(texture, CheckerTexture):
        return CheckerTexture(color1=tuple(texture.color1 * weight),
                              color2=tuple(texture.color2 * weight), scale=texture.scale)
    # No path: the weighted pixels are no longer the file's.
    return ImageTexture(pixels=texture.pixels * weight.astype(np.float32), path=None,
                        colorspace=texture.colorspace)


def fresnel_f0(ior: float) -> float:
    return ((ior - 1.0) / (ior + 1.0)) ** 2


def ior_of_f0(f0: float, below_one: bool) -> float:
    """The IOR whose head-on reflectance is f0 (on the side of 1 the original was)."""
    root = math.sqrt(min(max(f0, 0.0), 1.0 - 1e-12))
    eta = (1.0 + root) / (1.0 - root)
    return 1.0 / eta if below_one else eta


def specular_ior(ior: float, level: float) -> float:
    """Principled's IOR after Specular IOR Level, as Cycles does it: the head-on
    reflectance F0(ior) is scaled by 2·level (0.5 leaves the IOR alone, 0 turns the
    reflection off, 1 doubles it) and turned back into an IOR."""
    if level == 0.5:
        return ior
    return ior_of_f0(fresnel_f0(ior) * 2.0 * level, ior < 1.0)
