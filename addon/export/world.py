"""World → core.World: the background colour times its strength, or an Environment
Texture (equirectangular, through a Mapping node or none), seen by escaped rays and a
light on surfaces (core/scene/world_light.py, lighting "light"), with the world's Ray
Visibility. The world lights the diffuse lobe with shadow rays, as Cycles' background
light does; glossy surfaces see it through their escaping rays.
"""
from __future__ import annotations

import numpy as np

from ...core import EnvironmentTexture, World
from ...core.errors import SceneError
from ...core.scene.hosek import hosek_texture
from ...core.scene.nishita import NishitaParameters, nishita_sky
from ...core.scene.sky import preetham_texture
from .material import has_volume, image_to_texture, volume_name, volume_node
from .nodes import node_tree_of, surface_source
from .report import ExportReport
from .volume import export_volume

BLACK = (0.0, 0.0, 0.0)
LIGHT_NOTE = ("the world lights surfaces directly only (World Samples shadow rays per "
              "point); light it sends that bounces off diffuse surfaces is not traced")
VISIBILITY = {"camera": "visible_camera", "diffuse": "visible_diffuse",
              "glossy": "visible_glossy", "transmission": "visible_transmission"}


def export_world(world, report: ExportReport, lights: list | None = None) -> World:
    """The core World; lights the world brings (the Nishita sun disc) go into `lights`."""
    if world is None:
        return World(color=BLACK)
    found = []
    made = _export_world(world, report, found)
    _mist(world, made)
    for blender_name, name in VISIBILITY.items():
        setattr(made, name, bool(getattr(world.cycles_visibility, blender_name)))
    if lights is not None and made.visible_diffuse:     # the sun lights what the world does
        lights.extend(found)
    if not world.cycles_visibility.shadow and made.lighting == "light":
        report.warn(f"world {world.name!r}", "its Shadow ray visibility off is not "
                    "simulated; objects still shadow the world's light")
    if made.lighting == "light" and made.visible_diffuse and not _black(made):
        report.warn(f"world {world.name!r}", LIGHT_NOTE)
    return made


def _mist(world, made: World) -> None:
    """World → Mist Pass and the AO distance: what the Mist and AO passes use (they change
    nothing else)."""
    mist = getattr(world, "mist_settings", None)
    if mist is None:
        return
    made.mist_start = max(float(mist.start), 0.0)
    made.mist_depth = max(float(mist.depth), 0.0)
    made.mist_falloff = str(mist.falloff).lower()
    light = getattr(world, "light_settings", None)
    if light is not None:        # World → Ambient Occlusion → Distance: the AO pass's reach
        made.ao_distance = max(float(light.distance), 0.0)


def _black(world: World) -> bool:
    if world.texture is None:
        return not max(world.color) > 0
    return world.texture.strength == 0


def _export_world(world, report: ExportReport, lights: list) -> World:
    tree = node_tree_of(world)
    owner = f"world {world.name!r}"
    if tree is None:
        return _colour_world(tuple(world.color), owner, report)
    world_out = _background(tree, world, owner, report, lights)
    volume = volume_node(tree)
    if volume is not None:
        world_out.volume = export_volume(volume, owner, report)
        if world_out.volume is None:
            report.warn(owner, f"volume not simulated ({volume_name(volume)} on the World "
                        f"Output maps to no homogeneous medium); only the background is "
                        f"rendered")
    elif has_volume(tree):
        report.warn(owner, "volume not simulated (its link is muted or leads nowhere)")
    return world_out


def _background(tree, world, owner: str, report: ExportReport, lights: list) -> World:
    """The World from what feeds the output's Surface socket."""
    node = surface_source(tree)
    if node is None:
        return World(color=BLACK)     # what Cycles shows for an unconnected world output
    if node.bl_idname != "ShaderNodeBackground":
        report.warn(owner, f"{node.bl_idname} is not supported (only Background); the "
                    f"world's viewport colour is used")
        return _colour_world(tuple(world.color), owner, report)
    color, strength = node.inputs["Color"], node.inputs["Strength"]
    if strength.is_linked:
        report.warn(owner, "a node feeding the Background's Strength is not supported; its "
                    "unlinked value is used")
    source = color.links[0].from_node if color.is_linked else None
    if source is not None and source.bl_idname == "ShaderNodeTexEnvironment":
        texture = _environment(source, float(strength.default_value), owner, report)
        if texture is not None:
            return World(color=BLACK, texture=texture, lighting="light")
    elif source is not None and _is_preetham(source):
        return World(color=BLACK, texture=_preetham(source, float(strength.default_value),
                                                    owner, report), lighting="light")
    elif source is not None and _is_sky(source, "HOSEK_WILKIE"):
        return World(color=BLACK, texture=_hosek(source, float(strength.default_value), owner,
                                                 report), lighting="light")
    elif source is not None and _is_nishita(source):
        sky = _nishita(source, float(strength.default_value), owner, report, lights)
        if sky is not None:
            return World(color=BLACK, texture=sky.texture, lighting="light",
                         sun_disc=sky.disc)
    elif source is not None:
        what = (f"the Sky Texture's {_sky_type_name(source.sky_type)} model"
                if source.bl_idname == "ShaderNodeTexSky"
                else f"{source.bl_idname} feeding the Background")
        report.warn(owner, f"{what} is not supported; the Background's unlinked colour "
                    f"and strength are used")
    rgb = tuple(float(c) * float(strength.default_value) for c in color.default_value[:3])
    return _colour_world(rgb, owner, report)


def _sky_type_name(sky_type: str) -> str:
    """As Blender's menu names it: 'Hosek / Wilkie', 'Single Scattering' (Blender 5)."""
    return sky_type.replace("_", " ").title().replace("Hosek Wilkie", "Hosek/Wilkie")


def _colour_world(rgb, owner: str, report: ExportReport) -> World:
    """A world of one colour, a light on surfaces as in Cycles."""
    return World(color=tuple(float(c) for c in rgb[:3]), lighting="light")


def _is_preetham(node) -> bool:
    return node.bl_idname == "ShaderNodeTexSky" and node.sky_type == "PREETHAM"


def _preetham(node, strength: float, owner: str, report: ExportReport):
    """The Preetham Sky Texture, baked (core/scene/sky.py); its vector is the direction."""
    if node.inputs["Vector"].is_linked:
        report.warn(owner, "a node feeding the Sky Texture's vector is not supported; the "
                    "ray direction is used")
    return preetham_texture(tuple(node.sun_direction), float(node.turbidity), strength)


def _is_sky(node, sky_type: str) -> bool:
    return node.bl_idname == "ShaderNodeTexSky" and node.sky_type == sky_type


def _vector_fed(node, owner: str, report: ExportReport) -> None:
    if any(socket.is_linked for socket in node.inputs if socket.name == "Vector"):
        report.warn(owner, "a node feeding the Sky Texture's vector is not supported; the "
                    "ray direction is used")


def _hosek(node, strength: float, owner: str, report: ExportReport):
    """The Hosek/Wilkie Sky Texture, baked (core/scene/hosek.py)."""
    _vector_fed(node, owner, report)
    return hosek_texture(tuple(node.sun_direction), float(node.turbidity),
                         float(node.ground_albedo), strength)


def _is_nishita(node) -> bool:
    return node.bl_idname == "ShaderNodeTexSky" and node.sky_type == "NISHITA"


NISHITA_SETTINGS = ("sun_elevation", "sun_rotation", "sun_size", "sun_intensity", "sun_disc",
                    "altitude", "air_density", "dust_density", "ozone_density")


def _nishita(node, strength: float, owner: str, report: ExportReport, lights: list):
    """The Nishita Sky Texture baked (core/scene/nishita.py: the sky, the disc rays see),
    its sun disc a sun light appended to `lights`; None (reported) where its settings are
    unusable."""
    _vector_fed(node, owner, report)
    try:
        params = NishitaParameters(**{name: getattr(node, name) for name in NISHITA_SETTINGS})
        sky = nishita_sky(params, strength)
    except SceneError as error:
        report.warn(owner, f"the Sky Texture's Nishita settings cannot be used ({error}); "
                    f"the Background's unlinked colour and strength are used")
        return None
    if sky.sun is not None:
        lights.append(sky.sun)
        report.warn(owner, "the Sky Texture's sun disc lights the scene as a sun light of "
                    "its size, uniformly bright (its limb darkening is seen, not cast)")
    return sky


def _environment(node, strength: float, owner: str, report: ExportReport):
    """The Environment Texture node as a core texture, or None (reported) if unusable."""
    if node.image is None:
        report.warn(owner, "the Environment Texture has no image; the Background's unlinked "
                    "colour is used")
        return None
    if node.projection != "EQUIRECTANGULAR":
        report.warn(owner, f"{node.projection.lower().replace('_', ' ')} projection is not "
                    f"supported; the image is mapped as equirectangular")
    if node.interpolation not in ("Linear", "Smart"):
        report.warn(owner, f"{node.interpolation} interpolation of the environment is not "
                    f"supported; linear is used")
    matrix, offset = _mapping(node.inputs["Vector"], owner, report)
    image = image_to_texture(node.image, lambda message: report.warn(owner, message))
    return EnvironmentTexture(image, strength=strength, matrix=matrix, offset=offset)


def _mapping(vector, owner: str, report: ExportReport):
    """What feeds the Vector input, as matrix · direction + offset. Unlinked, and Texture
    Coordinate's Generated or Normal output (in a world: the ray's direction), are the
    direction itself; a Mapping node on one of those is its affine map."""
    identity = (np.eye(3), np.zeros(3))
    if not vector.is_linked:
        return identity
    node = vector.links[0].from_node
    if node.bl_idname == "ShaderNodeMapping":
        inner = node.inputs["Vector"]
        if inner.is_linked and _is_direction(inner.links[0]):
            return _mapping_matrix(node, owner, report)
    elif _is_direction(vector.links[0]):
        return identity
    report.warn(owner, f"{node.bl_idname} feeding the Environment Texture's vector is not "
                f"supported; the ray direction is used")
    return identity


def _is_direction(link) -> bool:
    return (link.from_node.bl_idname == "ShaderNodeTexCoord"
            and link.from_socket.name in ("Generated", "Normal"))


def _mapping_matrix(node, owner: str, report: ExportReport):
    """Blender's Mapping node: POINT = R·S·v + T, VECTOR = R·S·v, TEXTURE = (R·S)⁻¹·(v − T),
    NORMAL = R·S⁻¹·v (normalised afterwards, which the lookup does anyway)."""
    from mathutils import Euler
    inputs = node.inputs
    kind = node.vector_type
    if any(s.is_linked for s in (inputs.get("Location"), inputs.get("Rotation"),
                                 inputs.get("Scale")) if s is not None):
        report.warn(owner, "nodes feeding the Mapping node's location, rotation or scale are "
                    "not supported; their unlinked values are used")
    rotation = np.array(Euler(inputs["Rotation"].default_value, "XYZ").to_matrix())
    scale = np.array(inputs["Scale"].default_value, dtype=np.float64)
    location = (np.array(inputs["Location"].default_value, dtype=np.float64)
                if "Location" in inputs else np.zeros(3))
    if kind == "TEXTURE":
        forward = rotation @ np.diag(scale)
        if abs(np.linalg.det(forward)) < 1e-12:
            report.warn(owner, "the Mapping node's scale is zero; it is ignored")
            return np.eye(3), np.zeros(3)
        inverse = np.linalg.inv(forward)
        return inverse, -inverse @ location
    if kind == "NORMAL":
        safe = np.where(scale == 0, 1.0, scale)
        return rotation @ np.diag(1.0 / safe), np.zeros(3)
    return rotation @ np.diag(scale), (location if kind == "POINT" else np.zeros(3))
