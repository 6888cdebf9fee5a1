"""Blender materials → core.Material, by walking the shader nodes that feed the output.

Every supported BSDF becomes a set of Whitted coefficients (`Lobes`); Mix and Add Shader
combine them linearly, as they combine closures in Cycles. What cannot be mapped falls
back to something close and is named in the render report, once per material.
docs/blender-mapping.md is the user-facing version of this file.
"""
from __future__ import annotations

import numpy as np

from ...core import ImageTexture, Material, SceneError
from ...core.limits import MAX_TEXTURE_PIXELS
from ...core.nodes import ShaderProgram
from ...core.reference.glossy import single_scatter_albedo
from ...core.reference.microfacet import mean_fresnel
from ...core.scene.image import srgb_to_linear
from .lobes import Lobes, fresnel_f0, specular_ior
from .nodes import node_tree_of, surface_source
from .shader_nodes import NodeCompiler, ObjectContext
from .shader_nodes.normal import normal_key, perturbation_of
from .report import ExportReport
from .volume import export_volume

FALLBACK_GREY = (0.8, 0.8, 0.8)
# Below 1 an IOR says the medium is less dense than air: usually a mesh made inside out.
INWARD_IOR = 1.0
# Cycles' Multiscatter GGX keeps the energy that single-scatter GGX loses. Whitted gives it
# back to reflection (core/reference/microfacet.py), not to rough refraction: a loss above
# this share of the light (head-on; a white lobe loses it from roughness 0.36 on) in a
# transmitting lobe is worth a report line.
MULTISCATTER_NOTE_LOSS = 0.02
IOR_FLOOR = 1e-3     # an IOR of 0 (F0 = 1, a white metal) as the core can take it


def material_key(m: Material) -> tuple:
    """What tells two exported materials apart: equal keys render the same."""
    values = tuple(tuple(np.round(getattr(m, k), 12)) for k in
                   ("diffuse", "specular", "reflect", "transmit", "emission",
                    "fresnel_reflect"))
    texture = m.texture
    if isinstance(texture, ShaderProgram):
        texture = (texture.code.tobytes(), texture.consts.tobytes(),
                   tuple(id(t) for t in texture.images))
    elif texture is not None:
        texture = id(texture)
    ambient = None if m.ambient is None else tuple(np.round(m.ambient, 12))
    multiscatter = None if m.multiscatter is None else tuple(np.round(m.multiscatter, 12))
    volume = None if m.volume is None else tuple(
        tuple(np.round(getattr(m.volume, k), 12)) for k in
        ("absorption", "scattering", "emission")) + (m.volume.anisotropy,)
    return values + (m.shininess, m.ior, m.roughness, multiscatter, ambient, texture,
                     normal_key(m.normal), volume, m.pass_index)



class ObjectValuesFolded(Exception):
    """Object Info (read per hit under `object_inputs`) reaches a value Whitted holds
    constant per material (a roughness, a Mix factor, an emission colour): the material
    must be exported again with it folded, once per object."""


def export_material(mat, report: ExportReport, context: ObjectContext | None = None,
                    images=None, attributes: list | None = None,
                    baked: dict | None = None, object_inputs: bool = False) -> Material:
    """The material as core sees it, with its pass index (the Material Index pass)."""
    material = _export_material(mat, report, context, images, attributes, baked,
                                object_inputs)
    if mat is not None:
        material.pass_index = int(getattr(mat, "pass_index", 0))
    return material


def _export_material(mat, report: ExportReport, context: ObjectContext | None = None,
                     images=None, attributes: list | None = None,
                     baked: dict | None = None, object_inputs: bool = False) -> Material:
    """The material as core sees it. `context` is the object it shades: a tree that reads
    it (object coordinates, object attributes, and Object Info unless `object_inputs`)
    sets context.used, and is then exported once per object. With `object_inputs`, Object
    Info becomes per-hit program inputs (one material for all objects), and
    ObjectValuesFolded is raised where that cannot be. `images` maps a Blender image to its
    core texture (a cache the caller keeps); the names of colour attributes the tree reads
    are added to `attributes`; `baked` keeps baked ramps and curves across calls."""
    if mat is None:
        return Material(diffuse=FALLBACK_GREY, name="(no material)")
    owner = f"material {mat.name!r}"
    tree = node_tree_of(mat)
    if tree is None:
        # Cycles renders a node-less material as a Diffuse BSDF of its viewport colour.
        return Material(diffuse=tuple(mat.diffuse_color[:3]), name=mat.name)
    source = surface_source(tree)
    node = volume_node(tree)
    medium = export_volume(node, owner, report) if node is not None else None
    if source is None and has_volume(tree):
        if medium is None:
            report.warn(owner, "volume not simulated (nothing in it maps to a homogeneous "
                        "medium); object rendered transparent")
        # A boundary of nothing (Material.surface False): invisible itself, unbent
        # whatever holds it, holding the medium.
        return Material(surface=False, name=mat.name, volume=medium)
    if source is None:
        return Material(diffuse=(0.0, 0.0, 0.0), name=mat.name)   # Cycles shows black
    walker = _Walker(owner, report, context, images, attributes, baked, object_inputs)
    material = walker.shader(source).material(mat.name)
    material.normal = walker.normal
    if medium is not None and not medium.is_empty and not np.any(material.transmit > 0):
        report.warn(owner, f"volume not rendered ({volume_name(node)}): its surface lets "
                    f"no ray in (Whitted enters only a transmissive surface, such as glass)")
    elif medium is not None:
        material.volume = medium
    return material


def _multiscatter(node) -> bool:
    return getattr(node, "distribution", "") == "MULTI_GGX"


def has_volume(tree) -> bool:
    """True when something feeds the render output's Volume socket."""
    output = tree.get_output_node("CYCLES") or tree.get_output_node("ALL")
    volume = output.inputs.get("Volume") if output is not None else None
    return volume is not None and volume.is_linked


def volume_node(tree):
    """The node whose volume the render output takes (reroutes followed), or None when
    nothing feeds its Volume socket through a link that is not muted."""
    if not has_volume(tree):
        return None
    output = tree.get_output_node("CYCLES") or tree.get_output_node("ALL")
    link = output.inputs["Volume"].links[0]
    while not link.is_muted and link.from_node.bl_idname == "NodeReroute":
        if not link.from_node.inputs[0].is_linked:
            return None
        link = link.from_node.inputs[0].links[0]
    return None if link.is_muted else link.from_node


def invalid_link_note(link) -> str:
    """The report line of a link Blender marks invalid: one that closes a cycle."""
    return (f"the link from {link.from_node.name!r} to {link.to_node.name!r} "
            f"{link.to_socket.name} is invalid (it closes a cycle of shader nodes, which "
            f"Blender draws red) and is left out, as Cycles leaves it out: remove it")


def volume_name(node) -> str:
    """How the report names a volume node: its label or name, and its kind."""
    title = node.label or node.name
    kind = node.bl_label if hasattr(node, "bl_label") else node.bl_idname
    return repr(title) if title == kind else f"{title!r} ({kind})"


class _Walker:
    def __init__(self, owner: str, report: ExportReport, context=None, images=None,
                 attributes=None, baked=None, object_inputs=False):
        self.owner = owner
        self.report = report
        if images is None:
            images = lambda image: image_to_texture(image, self.warn)
        self.nodes = NodeCompiler(self.warn, context, images,
                                  attributes if attributes is not None else [], baked,
                                  object_inputs)
        self.normal = None           # the Normal Map or Bump of the material's BSDFs
        self._walking: list = []     # the shader nodes being walked, outermost first
        self._normal_socket = None

    def warn(self, message: str) -> None:
        self.report.warn(self.owner, message)

    # -- shader nodes ----------------------------------------------------------------------
    def shader(self, node) -> Lobes:
        while node.bl_idname == "NodeReroute":
            node = node.inputs[0].links[0].from_node if node.inputs[0].is_linked else None
            if node is None:
                return Lobes()
        walking = self._walking
        if any(n == node for n in walking):     # two Mix Shaders feeding each other, say
            loop = walking[next(i for i, n in enumerate(walking) if n == node):] + [node]
            self.warn(f"shader nodes link in a cycle ({' -> '.join(repr(n.name) for n in loop)}"
                      f"); the link that closes it is left out: remove one of those links")
            return Lobes()
        walking.append(node)
        try:
            return self._shader(node)
        finally:
            walking.pop()

    def _shader(self, node) -> Lobes:
        handler = SHADERS.get(node.bl_idname)
        if handler is None:
            self.warn(f"{node.bl_idname} ({node.name!r}) is not supported; it is rendered "
                      f"as a grey diffuse surface")
            return Lobes(diffuse=np.array(FALLBACK_GREY))
        normal = node.inputs.get("Normal")
        if normal is not None and normal.is_linked:     # Bump, Normal Map: every BSDF
            self._perturbation(normal)
        return handler(self, node)

    def _perturbation(self, socket) -> None:
        """The first BSDF's Normal Map or Bump is the material's (core has one per
        material); another BSDF fed from elsewhere is reported."""
        source = socket.links[0].from_socket
        if self._normal_socket is None:
            self._normal_socket = source
            n = self.nodes
            fresh = lambda: NodeCompiler(self.warn, n.context, n.images, n.attributes, n.baked,
                                         n.object_inputs)
            self.normal = perturbation_of(socket, fresh, self.warn)
        elif source != self._normal_socket:
            self.warn("BSDFs with different Normal inputs: Whitted perturbs the normal once "
                      "per material; the first BSDF's is used")

    def linked_shader(self, socket) -> Lobes:
        if not socket.is_linked:
            return Lobes()
        link = socket.links[0]
        if not link.is_valid:           # Blender's mark of a link in a cycle (drawn red)
            self.warn(invalid_link_note(link))
            return Lobes()
        return self.shader(link.from_node)

    def principled(self, node) -> Lobes:
        base, texture = self.color(node, "Base Color")
        metallic = self.value(node, "Metallic")
        roughness = self.value(node, "Roughness")
        ior = self.value(node, "IOR")
        transmission = self.value(node, "Transmission Weight", "Transmission")
        if (metallic > 0 or transmission > 0) and self.nodes.object_inputs and \
                isinstance(texture, ShaderProgram) and texture.reads_object:
            raise ObjectValuesFolded()    # a metal's or glass's colour is a constant
        level = self.value(node, "Specular IOR Level", "Specular", default=0.5)
        dielectric = (1.0 - metallic) * (1.0 - transmission)
        eta = max(specular_ior(ior, level), IOR_FLOOR)
        f0 = fresnel_f0(eta)
        diffuse_share = dielectric * (1.0 - f0)
        tint = self.tint(node)
        lobes = Lobes(diffuse=base * diffuse_share, texture=texture,
                      texture_weight=np.full(3, diffuse_share),
                      transmit=base * (1.0 - metallic) * transmission, ior=eta,
                      # Metals reflect their colour at every angle, the dielectric layer by
                      # Fresnel at the IOR (Cycles' Principled; F82 tint is left out).
                      reflect=metallic * base, fresnel_reflect=dielectric * tint,
                      roughness=roughness)
        if _multiscatter(node):
            # The mean Fresnel of Cycles' metal (Schlick from F0 = base: F0 + (1 − F0)/21)
            # and of its dielectric layer, in the metallic blend.
            lobes.multiscatter = (metallic * (base + (1.0 - base) / 21.0)
                                  + (1.0 - metallic) * mean_fresnel(eta))
        self._ior_checks(node, ior, transmission)
        self._multiscatter_note(node, roughness, lobes.transmit)
        self._coat(node, lobes)
        lobes.emission = self.emission(node, "Emission Color", "Emission")
        self._unsupported_inputs(node)
        alpha = self.value(node, "Alpha", default=1.0)
        if alpha < 1.0:
            return lobes.scaled(alpha).plus(_transparent(1.0 - alpha))
        return lobes

    def tint(self, node) -> np.ndarray:
        sock = node.inputs.get("Specular Tint")
        if sock is None or not hasattr(sock.default_value, "__len__"):
            return np.ones(3)       # Blender 3.x: a float that blends towards the base colour
        return self.color(node, "Specular Tint", texture_ok=False)[0]

    def _ior_checks(self, node, ior: float, transmission: float) -> None:
        if transmission > 0 and ior < INWARD_IOR:
            self.warn(f"{node.name!r} has IOR {ior:g}, below 1: the mesh's normals may point "
                      f"inward (Whitted follows the IOR, not the normals)")
        if ior < IOR_FLOOR:
            self.warn(f"{node.name!r} has IOR {ior:g}: rendered as IOR {IOR_FLOOR:g}, which "
                      f"reflects everything as Cycles' F0 = 1 does")

    def _multiscatter_note(self, node, roughness: float, weight) -> None:
        """`weight`: what a rough refraction lobe carries head-on, of which single scatter
        loses a share."""
        if not _multiscatter(node) or roughness <= 0.3:
            return
        loss = 1.0 - single_scatter_albedo(roughness ** 2)
        if loss * float(np.max(weight)) > MULTISCATTER_NOTE_LOSS:
            self.warn(f"{node.name!r}: Multiscatter GGX's rough refraction is rendered as "
                      f"single-scatter GGX; at roughness {roughness:g} a white lobe is "
                      f"{100 * loss:.0f} % darker head-on")

    def _coat(self, node, lobes: Lobes) -> None:
        weight = self.value(node, "Coat Weight", "Clearcoat", default=0.0)
        if weight <= 0.0:
            return
        coat_f0 = fresnel_f0(self.value(node, "Coat IOR", default=1.5)) * weight
        under = 1.0 - coat_f0
        for name in ("diffuse", "specular", "reflect", "transmit", "texture_weight",
                     "fresnel_reflect"):
            setattr(lobes, name, getattr(lobes, name) * under)
        # The coat's reflection joins the base's lobes, at their mean roughness.
        coat = Lobes(reflect=np.full(3, coat_f0),
                     roughness=self.value(node, "Coat Roughness", "Clearcoat Roughness"))
        merged = lobes.plus(coat)
        lobes.reflect, lobes.roughness = merged.reflect, merged.roughness
        lobes.multiscatter = merged.multiscatter

    def _folded_object_values(self, value) -> None:
        if self.nodes.reads_object_inputs(value):
            raise ObjectValuesFolded()

    def _unsupported_inputs(self, node) -> None:
        for name in ("Subsurface Weight", "Subsurface", "Sheen Weight", "Sheen",
                     "Anisotropic", "Thin Film Thickness"):
            sock = node.inputs.get(name)
            if sock is not None and (sock.is_linked or float(sock.default_value) > 0.0):
                self.warn(f"Principled BSDF {name} is not supported; it is left out")

    def diffuse(self, node) -> Lobes:
        color, texture = self.color(node, "Color")
        return Lobes(diffuse=color, texture=texture)

    def glossy(self, node) -> Lobes:
        color, _ = self.color(node, "Color", texture_ok=False)
        roughness = self.value(node, "Roughness")
        lobes = Lobes(reflect=color, roughness=roughness)
        if _multiscatter(node):
            lobes.multiscatter = np.ones(3)     # no Fresnel: the colour is a weight
        self._distribution_note(node, roughness, np.zeros(3))
        return lobes

    def glass(self, node) -> Lobes:
        color, _ = self.color(node, "Color", texture_ok=False)
        roughness = self.value(node, "Roughness")
        ior = self.value(node, "IOR")
        lobes = Lobes(transmit=color, ior=max(ior, IOR_FLOOR), roughness=roughness)
        self._ior_checks(node, ior, 1.0)
        self._distribution_note(node, roughness, color)
        return lobes

    def _distribution_note(self, node, roughness: float, weight) -> None:
        kind = getattr(node, "distribution", "GGX")
        if kind in ("BECKMANN", "ASHIKHMIN_SHIRLEY") and roughness > 0:
            self.warn(f"{node.name!r}: the {kind.title()} distribution is rendered as GGX")
        self._multiscatter_note(node, roughness, weight)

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
        value = self.nodes.socket(sock)
        folded = self.nodes.constant_of(value)
        if folded is None:
            self._folded_object_values(value)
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
        self._folded_object_values(value)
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
    if width * height > MAX_TEXTURE_PIXELS:     # before 4 bytes x channels of each is copied
        raise SceneError(f"image {image.name!r}: {width}x{height} = {width * height:,} "
                         f"pixels, more than the limit of {MAX_TEXTURE_PIXELS:,} (8192²) a "
                         f"texture may have; scale it down (Image > Resize) or use a "
                         f"smaller copy")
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
