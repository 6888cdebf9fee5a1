"""Blender materials → core.Material, by walking the shader nodes that feed the output.

Every supported BSDF becomes a set of Whitted coefficients (`Lobes`); Mix and Add Shader
combine them linearly, as they combine closures in Cycles. What cannot be mapped falls
back to something close and is named in the render report, once per material.
docs/blender-mapping.md is the user-facing version of this file.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...core import CheckerTexture, ImageTexture, Material
from ...core.nodes import ShaderProgram, scaled_program
from ...core.image import srgb_to_linear
from .nodes import node_tree_of, surface_source
from .shader_nodes import NodeCompiler, ObjectContext
from .report import ExportReport

# Below this roughness a specular lobe is a perfect mirror; above it a highlight.
SHARP_ROUGHNESS = 0.2
FALLBACK_GREY = (0.8, 0.8, 0.8)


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

    def scaled(self, w: float) -> "Lobes":
        return Lobes(self.diffuse * w, self.specular * w, self.shininess, self.reflect * w,
                     self.transmit * w, self.ior, self.emission * w, self.texture,
                     self.texture_weight * w)

    def plus(self, other: "Lobes") -> "Lobes":
        # Exponent and IOR come from whichever side actually has that lobe.
        shininess = other.shininess if other.specular.any() else self.shininess
        ior = other.ior if other.transmit.any() else self.ior
        textured = self if self.texture is not None else other
        return Lobes(self.diffuse + other.diffuse, self.specular + other.specular, shininess,
                     self.reflect + other.reflect, self.transmit + other.transmit, ior,
                     self.emission + other.emission, textured.texture, textured.texture_weight)

    def material(self, name: str) -> Material:
        clip = lambda c: tuple(float(v) for v in np.clip(c, 0.0, None))
        return Material(diffuse=clip(self.diffuse), specular=clip(self.specular),
                        shininess=self.shininess, reflect=clip(self.reflect),
                        transmit=clip(self.transmit), ior=self.ior, emission=clip(self.emission),
                        texture=weighted_texture(self.texture, self.texture_weight), name=name)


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


def material_key(m: Material) -> tuple:
    """What tells two exported materials apart: equal keys render the same."""
    values = tuple(tuple(np.round(getattr(m, k), 12)) for k in
                   ("diffuse", "specular", "reflect", "transmit", "emission"))
    texture = m.texture
    if isinstance(texture, ShaderProgram):
        texture = (texture.code.tobytes(), texture.consts.tobytes(),
                   tuple(id(t) for t in texture.images))
    elif texture is not None:
        texture = id(texture)
    ambient = None if m.ambient is None else tuple(np.round(m.ambient, 12))
    return values + (m.shininess, m.ior, ambient, texture)


def roughness_to_shininess(roughness: float) -> float:
    """Blinn-Phong exponent with the spread of a GGX lobe of alpha = roughness²."""
    alpha = max(roughness, 1e-3) ** 2
    return float(np.clip(2.0 / alpha ** 2 - 2.0, 1.0, 1.0e4))


def fresnel_f0(ior: float) -> float:
    return ((ior - 1.0) / (ior + 1.0)) ** 2


def export_material(mat, report: ExportReport, context: ObjectContext | None = None,
                    images=None, attributes: list | None = None,
                    baked: dict | None = None) -> Material:
    """The material as core sees it. `context` is the object it shades: a tree that reads
    it (Object Info, object coordinates) sets context.used, and is then exported once per
    object. `images` maps a Blender image to its core texture (a cache the caller keeps);
    the names of colour attributes the tree reads are added to `attributes`; `baked`
    keeps baked ramps and curves across calls."""
    if mat is None:
        return Material(diffuse=FALLBACK_GREY, name="(no material)")
    owner = f"material {mat.name!r}"
    tree = node_tree_of(mat)
    if tree is None:
        # Cycles renders a node-less material as a Diffuse BSDF of its viewport colour.
        return Material(diffuse=tuple(mat.diffuse_color[:3]), name=mat.name)
    source = surface_source(tree)
    if source is None:
        return Material(diffuse=(0.0, 0.0, 0.0), name=mat.name)   # Cycles shows black
    walker = _Walker(owner, report, context, images, attributes, baked)
    return walker.shader(source).material(mat.name)


class _Walker:
    def __init__(self, owner: str, report: ExportReport, context=None, images=None,
                 attributes=None, baked=None):
        self.owner = owner
        self.report = report
        if images is None:
            images = lambda image: image_to_texture(image, self.warn)
        self.nodes = NodeCompiler(self.warn, context, images,
                                  attributes if attributes is not None else [], baked)

    def warn(self, message: str) -> None:
        self.report.warn(self.owner, message)

    # -- shader nodes ----------------------------------------------------------------------
    def shader(self, node) -> Lobes:
        while node.bl_idname == "NodeReroute":
            node = node.inputs[0].links[0].from_node if node.inputs[0].is_linked else None
            if node is None:
                return Lobes()
        handler = SHADERS.get(node.bl_idname)
        if handler is None:
            self.warn(f"{node.bl_idname} ({node.name!r}) is not supported; it is rendered "
                      f"as a grey diffuse surface")
            return Lobes(diffuse=np.array(FALLBACK_GREY))
        normal = node.inputs.get("Normal")
        if normal is not None and normal.is_linked:     # Bump, Normal Map: every BSDF
            self.warn("normal and bump maps are not supported; the mesh normals are used")
        return handler(self, node)

    def linked_shader(self, socket) -> Lobes:
        return self.shader(socket.links[0].from_node) if socket.is_linked else Lobes()

    def principled(self, node) -> Lobes:
        base, texture = self.color(node, "Base Color")
        metallic = self.value(node, "Metallic")
        roughness = self.value(node, "Roughness")
        ior = self.value(node, "IOR")
        transmission = self.value(node, "Transmission Weight", "Transmission")
        level = self.value(node, "Specular IOR Level", "Specular", default=0.5)
        dielectric = (1.0 - metallic) * (1.0 - transmission)
        f0 = min(1.0, fresnel_f0(ior) * 2.0 * level)
        diffuse_share = dielectric * (1.0 - f0)
        lobes = Lobes(diffuse=base * diffuse_share, texture=texture,
                      texture_weight=np.full(3, diffuse_share),
                      transmit=base * (1.0 - metallic) * transmission, ior=max(ior, 1e-3))
        self._specular_lobe(lobes, metallic * base + dielectric * f0, roughness)
        self._coat(node, lobes)
        lobes.emission = self.emission(node, "Emission Color", "Emission")
        self._unsupported_inputs(node)
        alpha = self.value(node, "Alpha", default=1.0)
        if alpha < 1.0:
            return lobes.scaled(alpha).plus(_transparent(1.0 - alpha))
        return lobes

    def _specular_lobe(self, lobes: Lobes, color, roughness: float) -> None:
        if roughness < SHARP_ROUGHNESS:
            lobes.reflect = lobes.reflect + color
        else:
            lobes.specular = lobes.specular + color
            lobes.shininess = roughness_to_shininess(roughness)

    def _coat(self, node, lobes: Lobes) -> None:
        weight = self.value(node, "Coat Weight", "Clearcoat", default=0.0)
        if weight <= 0.0:
            return
        coat_f0 = fresnel_f0(self.value(node, "Coat IOR", default=1.5)) * weight
        under = 1.0 - coat_f0
        for name in ("diffuse", "specular", "reflect", "transmit", "texture_weight"):
            setattr(lobes, name, getattr(lobes, name) * under)
        self._specular_lobe(lobes, np.full(3, coat_f0),
                            self.value(node, "Coat Roughness", "Clearcoat Roughness"))

    def _unsupported_inputs(self, node) -> None:
        for name in ("Subsurface Weight", "Subsurface", "Sheen Weight", "Sheen",
                     "Anisotropic", "Thin Film Thickness"):
            sock = node.inputs.get(name)
            if sock is not None and (sock.is_linked or float(sock.default_value) > 0.0):
                self.warn(f"Principled BSDF {name} is not supported; it is left out")
        normal = node.inputs.get("Normal")
        if normal is not None and normal.is_linked:
            self.warn("normal and bump maps are not supported; the mesh normals are used")

    def diffuse(self, node) -> Lobes:
        color, texture = self.color(node, "Color")
        return Lobes(diffuse=color, texture=texture)

    def glossy(self, node) -> Lobes:
        color, _ = self.color(node, "Color", texture_ok=False)
        lobes = Lobes()
        self._specular_lobe(lobes, color, self.value(node, "Roughness"))
        return lobes

    def glass(self, node) -> Lobes:
        color, _ = self.color(node, "Color", texture_ok=False)
        if self.value(node, "Roughness") >= SHARP_ROUGHNESS:
            self.warn("rough glass is rendered as smooth glass")
        return Lobes(transmit=color, ior=max(self.value(node, "IOR"), 1e-3))

    def emission_node(self, node) -> Lobes:
        return Lobes(emission=self.emission(node, "Color", None))

    def transparent(self, node) -> Lobes:
        color, _ = self.color(node, "Color", texture_ok=False)
        return _transparent(1.0, color)

    def mix(self, node) -> Lobes:
        fac = self.value(node, "Fac")
        a = self.linked_shader(node.inputs[1])
        b = self.linked_shader(node.inputs[2])
        return a.scaled(1.0 - fac).plus(b.scaled(fac))

    def add(self, node) -> Lobes:
        return self.linked_shader(node.inputs[0]).plus(self.linked_shader(node.inputs[1]))

    # -- inputs ----------------------------------------------------------------------------
    def _socket(self, node, *names):
        for name in names:
            if name and name in node.inputs:
                return node.inputs[name]
        return None

    def value(self, node, *names, default: float = 0.0) -> float:
        sock = self._socket(node, *names)
        if sock is None:
            return default
        folded = self.nodes.constant_of(self.nodes.socket(sock))
        if folded is None:
            self.warn(f"{node.name!r} {sock.name} varies over the surface, which Whitted "
                      f"supports for colours only; its unlinked value "
                      f"{float(sock.default_value):g} is used")
            return float(sock.default_value)
        return float(folded[0])

    def emission(self, node, color_name: str, old_name: str | None) -> np.ndarray:
        sock = self._socket(node, color_name, old_name)
        if sock is None:
            return np.zeros(3)
        color, _ = self.color(node, sock.name, texture_ok=False)
        return color * self.value(node, "Emission Strength", "Strength", default=1.0)

    def color(self, node, name: str, texture_ok: bool = True):
        """The socket's colour and, where it varies over the surface, the shader program
        that computes it per hit (core evaluates it in place of the diffuse colour)."""
        sock = node.inputs[name]
        value = self.nodes.socket(sock)
        folded = self.nodes.constant_of(value)
        if folded is not None:
            return folded, None
        if texture_ok:
            return np.ones(3) * 0.8, self.nodes.program(value, f"{self.owner} {name}")
        self.warn(f"{node.name!r} {name} varies over the surface, which Whitted supports "
                  f"for diffuse colours only; the unlinked colour is used")
        return np.array(sock.default_value[:3], dtype=np.float64), None


def _transparent(weight: float, color=None) -> Lobes:
    color = np.ones(3) if color is None else color
    return Lobes(transmit=color * weight, ior=1.0)


LINEAR_SPACES = {"Non-Color", "Linear", "Linear Rec.709", "Linear CIE-XYZ E", "Raw",
                 "Linear CIE-XYZ D65", "Linear Rec.2020", "ACEScg"}


def image_to_texture(image, warn) -> ImageTexture:
    """Blender image → linear core texture, rows flipped to put row 0 at the top."""
    width, height = image.size
    if width == 0 or height == 0:
        warn(f"image {image.name!r} could not be loaded; grey is used")
        return ImageTexture(pixels=np.full((1, 1, 3), 0.8, np.float32))
    flat = np.empty(width * height * image.channels, dtype=np.float32)
    image.pixels.foreach_get(flat)
    pixels = flat.reshape(height, width, image.channels)[::-1, :, :min(3, image.channels)]
    space = image.colorspace_settings.name
    # Byte images hand back their stored (encoded) values; float images are already linear.
    if not image.is_float and space == "sRGB":
        pixels = srgb_to_linear(pixels)
    elif space not in LINEAR_SPACES and space != "sRGB":
        warn(f"image {image.name!r}: colour space {space!r} is read as linear")
    return ImageTexture(pixels=np.ascontiguousarray(pixels), path=image.filepath or None,
                        colorspace=space)


SHADERS = {
    "ShaderNodeBsdfPrincipled": _Walker.principled,
    "ShaderNodeBsdfDiffuse": _Walker.diffuse,
    "ShaderNodeBsdfGlossy": _Walker.glossy,
    "ShaderNodeBsdfAnisotropic": _Walker.glossy,
    "ShaderNodeBsdfGlass": _Walker.glass,
    "ShaderNodeEmission": _Walker.emission_node,
    "ShaderNodeBsdfTransparent": _Walker.transparent,
    "ShaderNodeMixShader": _Walker.mix,
    "ShaderNodeAddShader": _Walker.add,
}
