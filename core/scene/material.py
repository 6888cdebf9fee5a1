"""Materials and textures: the seed's per-channel coefficients, plus what modulates them."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..checks import colour, flag, number, whole
from ..errors import SceneError, SceneWarning
from ..nodes import ShaderProgram
from .perturbation import PERTURBATION_TYPES, Perturbation
from .volume import Volume, checked_volume


@dataclass
class CheckerTexture:
    """Blender-like checker: `scale` squares per unit of texture coordinate."""
    color1: tuple = (0.8, 0.8, 0.8)
    color2: tuple = (0.2, 0.2, 0.2)
    scale: float = 1.0

    def __post_init__(self):
        self.color1 = colour(self.color1, "CheckerTexture.color1")
        self.color2 = colour(self.color2, "CheckerTexture.color2")
        self.scale = number(self.scale, "CheckerTexture.scale", low=0, low_open=True)

    def lookup(self, uv: np.ndarray) -> np.ndarray:
        # The tiny bias keeps integer coordinates (a plane at z=0, say) from flickering.
        cells = np.floor(uv * self.scale + 1e-6).astype(np.int64)
        odd = ((cells[:, 0] + cells[:, 1]) & 1).astype(bool)
        return np.where(odd[:, None], self.color2, self.color1)


@dataclass
class ImageTexture:
    """Linear RGB(A) pixels, row 0 at the top; uv (0, 0) is the bottom-left corner, repeating."""
    pixels: np.ndarray
    path: str | None = None        # kept so that save_scene can write a reference, not the pixels
    colorspace: str = "sRGB"       # how the file was decoded; pixels are linear whatever it says

    def __post_init__(self):
        px = np.asarray(self.pixels, dtype=np.float32)
        if px.ndim != 3 or px.shape[2] not in (1, 3, 4) or px.shape[0] < 1 or px.shape[1] < 1:
            raise SceneError(f"{self._name()}: pixels must be (H, W, 1|3|4), "
                             f"got shape {px.shape}")
        if px.shape[2] == 1:
            px = np.repeat(px, 3, axis=2)
        rgb = px[:, :, :3]                      # alpha is not used, so not checked either
        _check_finite(rgb, self._name())
        self.pixels = np.ascontiguousarray(_clamped_at_zero(rgb, self._name()))

    def _name(self) -> str:
        """How messages name it: its file (escaped, as repr does), or where it came from."""
        return (f"image texture {str(self.path)!r}" if self.path
                else "ImageTexture (pixels given in code)")

    @classmethod
    def from_file(cls, path: str, colorspace: str = "sRGB") -> "ImageTexture":
        from .image import read_image
        return cls(pixels=read_image(path, colorspace), path=str(path), colorspace=colorspace)

    def lookup(self, uv: np.ndarray) -> np.ndarray:
        """Bilinear filtering with wrap-around."""
        h, w, _ = self.pixels.shape
        x = (uv[:, 0] % 1.0) * w - 0.5
        y = (1.0 - uv[:, 1] % 1.0) * h - 0.5
        x0 = np.floor(x)
        y0 = np.floor(y)
        fx = (x - x0)[:, None]
        fy = (y - y0)[:, None]
        x0 = x0.astype(np.int64) % w
        y0 = y0.astype(np.int64) % h
        x1 = (x0 + 1) % w
        y1 = (y0 + 1) % h
        px = self.pixels
        top = px[y0, x0] * (1 - fx) + px[y0, x1] * fx
        bottom = px[y1, x0] * (1 - fx) + px[y1, x1] * fx
        return (top * (1 - fy) + bottom * fy).astype(np.float64)


def _pixels(count: int, one: str, more: str) -> str:
    return f"1 pixel {one}" if count == 1 else f"{count:,} pixels {more}"


def _check_finite(rgb: np.ndarray, name: str) -> None:
    """NaN or infinite colour has no nearest meaningful value: an error, naming a pixel."""
    bad = ~np.isfinite(rgb).all(axis=2)
    if bad.any():
        y, x = np.argwhere(bad)[0]
        raise SceneError(f"{name}: {_pixels(int(bad.sum()), 'is', 'are')} not finite (NaN or "
                         f"infinite), the first at (x, y) = ({x}, {y}) from the top left; "
                         f"pixels must be finite: fix or re-export the image")


def _clamped_at_zero(rgb: np.ndarray, name: str) -> np.ndarray:
    """Negative colour (an HDR image's ringing, say) lights nothing and blackened the
    whole render: it is clamped to 0, with a warning saying how much there was."""
    low = float(rgb.min())
    if low >= 0:
        return rgb
    count = int((rgb < 0).any(axis=2).sum())
    warnings.warn(f"{name}: {_pixels(count, 'has', 'have')} negative values (down to "
                  f"{low:.4g}), clamped to 0", SceneWarning, stacklevel=3)
    return np.maximum(rgb, 0)


Texture = CheckerTexture | ImageTexture | ShaderProgram
TEXTURE_TYPES = (CheckerTexture, ImageTexture, ShaderProgram)


@dataclass
class Material:
    """Whitted/Phong coefficients per RGB channel.

    diffuse   Lambert albedo ρ (BRDF ρ/π); a texture, when set, replaces it
    ambient   scales the world colour; None means "the diffuse albedo"
    specular  weight of a normalised Blinn-Phong lobe with exponent `shininess`: the seed's
              Phong highlight for hand-written scenes (Blender materials leave it black;
              their rough lobes' highlights are the GGX lobe itself, core/reference/microfacet.py)
    reflect   mirror reflectance, independent of angle (metals)
    fresnel_reflect  weight of an opaque dielectric layer's reflection, whose reflectance
              follows Fresnel at `ior` (a Principled BSDF's specular layer)
    transmit  dielectric transmission; its reflected share follows Fresnel at `ior`
    roughness GGX roughness of the reflection and refraction (alpha = roughness², as in
              Blender); 0 is one mirror ray, above 0 `glossy_samples` rays (core/reference/glossy.py)
    multiscatter  None: single-scatter GGX; else Multiscatter GGX's energy compensation,
              given as the lobe's mean Fresnel reflectance F_ss per channel (1 where its
              colour is a weight, as a Glossy BSDF's; about F0 + (1 − F0)/21 for a metal)
    emission  emitted radiance, added where the surface is seen
    normal    a Normal Map or Bump (core/reference/bump.py) perturbing the shading normal, or None
    volume    the homogeneous medium inside (core/scene/volume.py), or None; it matters only
              where rays get inside: a material that transmits
    surface   False: no surface at all, only the medium inside (a Blender material with
              nothing on Surface): rays and shadow rays cross its boundary unbent and
              unreflected, whatever medium holds it; it transmits everything, nothing else
    pass_index  Blender's material pass index: the Material Index pass of what it covers
    """
    diffuse: tuple = (0.8, 0.8, 0.8)
    specular: tuple = (0.0, 0.0, 0.0)
    shininess: float = 50.0
    reflect: tuple = (0.0, 0.0, 0.0)
    transmit: tuple = (0.0, 0.0, 0.0)
    ior: float = 1.5
    fresnel_reflect: tuple = (0.0, 0.0, 0.0)
    roughness: float = 0.0
    multiscatter: tuple | None = None
    emission: tuple = (0.0, 0.0, 0.0)
    ambient: tuple | None = None
    texture: Texture | None = None
    name: str = ""
    normal: Perturbation | None = None
    volume: Volume | None = None
    surface: bool = True
    pass_index: int = 0

    def __post_init__(self):
        where = f"material {self.name!r}" if self.name else "material"
        self.diffuse = colour(self.diffuse, f"{where}: diffuse")
        self.specular = colour(self.specular, f"{where}: specular")
        self.reflect = colour(self.reflect, f"{where}: reflect")
        self.transmit = colour(self.transmit, f"{where}: transmit")
        self.fresnel_reflect = colour(self.fresnel_reflect, f"{where}: fresnel_reflect")
        self.roughness = number(self.roughness, f"{where}: roughness", low=0, high=1)
        self.emission = colour(self.emission, f"{where}: emission")
        if self.multiscatter is not None:
            self.multiscatter = colour(self.multiscatter, f"{where}: multiscatter")
            if np.any(self.multiscatter > 1):
                raise SceneError(f"{where}: multiscatter is a mean Fresnel reflectance, "
                                 f"0 to 1 per channel, got {self.multiscatter.tolist()}")
        self.ambient = None if self.ambient is None else colour(self.ambient, f"{where}: ambient")
        self.shininess = number(self.shininess, f"{where}: shininess", low=0)
        self.ior = number(self.ior, f"{where}: ior", low=0, low_open=True)
        if self.texture is not None and not isinstance(self.texture, TEXTURE_TYPES):
            raise SceneError(f"{where}: texture must be a CheckerTexture, ImageTexture or "
                             f"ShaderProgram, "
                             f"got {type(self.texture).__name__}")
        if self.normal is not None and not isinstance(self.normal, PERTURBATION_TYPES):
            raise SceneError(f"{where}: normal must be a NormalMap or Bump, "
                             f"got {type(self.normal).__name__}")
        self.volume = checked_volume(self.volume, where)
        self.surface = flag(self.surface, f"{where}: surface")
        self.pass_index = whole(self.pass_index, f"{where}: pass_index", low=0, high=2**31 - 1)
        if not self.surface:        # a boundary of nothing
            self.transmit, self.ior = np.ones(3), 1.0
            for name in ("diffuse", "specular", "reflect", "fresnel_reflect", "emission"):
                setattr(self, name, np.zeros(3))

    @property
    def ambient_albedo(self) -> np.ndarray:
        return self.diffuse if self.ambient is None else self.ambient

    @property
    def is_specular(self) -> bool:
        """True when this material spawns reflection or refraction rays."""
        return bool(np.any(self.reflect > 0) or np.any(self.transmit > 0)
                    or np.any(self.fresnel_reflect > 0))

    @property
    def is_glossy(self) -> bool:
        """True when its reflection or refraction is rough (distribution ray traced)."""
        return self.is_specular and self.roughness > 0

    @property
    def has_rough_highlight(self) -> bool:
        """True when lights show in its rough reflection (the GGX lobe direct light adds)."""
        return bool(self.roughness > 0 and np.any(self.reflect + self.fresnel_reflect
                                                   + self.transmit > 0))
