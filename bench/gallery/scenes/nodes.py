"""Gallery scene: the common shader nodes — the donut's sprinkles and textured planes.

Thirty instances of one sprinkle (collection instances) take their colour from Object
Info → Random → ColorRamp, each the colour Cycles gives it; the floor mixes two checkers
(one through Mapping, rotated) with an Overlay Mix and a Hue/Saturation node; the back
wall is an image-free procedural stripe from Math nodes on object coordinates.
bench/gallery/gallery.py renders it with Whitted and Cycles side by side (`--only nodes`).
"""
import math

import bpy
from mathutils import Vector

TITLE = "Shader nodes: Object Info Random per instance, Mix, Mapping, Math"
CAPTION = ("Every sprinkle is an instance of one object; Object Info Random → ColorRamp gives "
           "each the colour Cycles gives it. The floor is two checkers (one rotated by a "
           "Mapping node) blended by an Overlay Mix and shifted by Hue/Saturation; the wall's "
           "stripes are Math nodes on object coordinates, evaluated per hit.")


def _by_id(sockets, identifier):
    return next(s for s in sockets if s.identifier == identifier)


def _material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.inputs["Roughness"].default_value = 0.5
    tree.links.new(bsdf.outputs[0], out.inputs["Surface"])
    return mat, tree, bsdf


def _sprinkle_material():
    mat, tree, bsdf = _material("sprinkles")
    info = tree.nodes.new("ShaderNodeObjectInfo")
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.interpolation = "CONSTANT"
    colours = ((0.0, (0.9, 0.15, 0.3)), (0.25, (1.0, 0.85, 0.1)), (0.5, (0.2, 0.6, 1.0)),
               (0.75, (0.95, 0.95, 0.9)))
    ramp.color_ramp.elements[0].color = (*colours[0][1], 1)
    ramp.color_ramp.elements[1].position = colours[1][0]
    ramp.color_ramp.elements[1].color = (*colours[1][1], 1)
    for position, colour in colours[2:]:
        ramp.color_ramp.elements.new(position).color = (*colour, 1)
    tree.links.new(info.outputs["Random"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def _checker(tree, vector, scale, color1, color2):
    tex = tree.nodes.new("ShaderNodeTexChecker")
    tex.inputs["Scale"].default_value = scale
    tex.inputs["Color1"].default_value = (*color1, 1)
    tex.inputs["Color2"].default_value = (*color2, 1)
    tree.links.new(vector, tex.inputs["Vector"])
    return tex


def _floor_material():
    mat, tree, bsdf = _material("mixed checker")
    coords = tree.nodes.new("ShaderNodeTexCoord")
    plain = _checker(tree, coords.outputs["UV"], 6.0, (0.8, 0.75, 0.6), (0.25, 0.2, 0.15))
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0, 0, math.radians(30))
    mapping.inputs["Scale"].default_value = (2.5, 2.5, 1)
    tree.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    turned = _checker(tree, mapping.outputs["Vector"], 2.0, (0.9, 0.4, 0.2), (0.2, 0.5, 0.7))
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type, mix.blend_type = "RGBA", "OVERLAY"
    _by_id(mix.inputs, "Factor_Float").default_value = 0.6
    tree.links.new(plain.outputs["Color"], _by_id(mix.inputs, "A_Color"))
    tree.links.new(turned.outputs["Color"], _by_id(mix.inputs, "B_Color"))
    hsv = tree.nodes.new("ShaderNodeHueSaturation")
    hsv.inputs["Hue"].default_value = 0.55
    hsv.inputs["Saturation"].default_value = 1.2
    tree.links.new(_by_id(mix.outputs, "Result_Color"), hsv.inputs["Color"])
    tree.links.new(hsv.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def _wall_material():
    mat, tree, bsdf = _material("stripes")
    coords = tree.nodes.new("ShaderNodeTexCoord")
    xyz = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(coords.outputs["Object"], xyz.inputs[0])
    wave = tree.nodes.new("ShaderNodeMath")
    wave.operation = "PINGPONG"
    wave.inputs[1].default_value = 0.25
    tree.links.new(xyz.outputs["X"], wave.inputs[0])
    ranged = tree.nodes.new("ShaderNodeMapRange")
    ranged.interpolation_type = "SMOOTHSTEP"
    ranged.inputs["From Max"].default_value = 0.25
    tree.links.new(wave.outputs[0], ranged.inputs["Value"])
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    _by_id(mix.inputs, "A_Color").default_value = (0.15, 0.3, 0.35, 1)
    _by_id(mix.inputs, "B_Color").default_value = (0.85, 0.8, 0.7, 1)
    tree.links.new(ranged.outputs[0], _by_id(mix.inputs, "Factor_Float"))
    tree.links.new(_by_id(mix.outputs, "Result_Color"), bsdf.inputs["Base Color"])
    return mat


def _sprinkles(sc, material):
    """Thirty collection instances of one capsule-like sprinkle on a ring."""
    parts = bpy.data.collections.new("sprinkle parts")
    bpy.ops.mesh.primitive_cylinder_add(radius=0.05, depth=0.3, vertices=12)
    piece = bpy.context.object
    piece.data.materials.append(material)
    for poly in piece.data.polygons:
        poly.use_smooth = True
    for c in piece.users_collection:
        c.objects.unlink(piece)
    parts.objects.link(piece)
    for i in range(30):
        angle = i * 2.0 * math.pi / 30
        radius = 0.9 + 0.25 * math.sin(i * 2.3)
        inst = bpy.data.objects.new(f"sprinkle{i:02d}", None)
        inst.instance_type, inst.instance_collection = "COLLECTION", parts
        inst.location = (radius * math.cos(angle), radius * math.sin(angle), 0.06)
        inst.rotation_euler = (math.pi / 2, 0, angle * 3.7)
        sc.collection.objects.link(inst)


def build(sc) -> None:
    bpy.ops.mesh.primitive_plane_add(size=6.0)
    bpy.context.object.data.materials.append(_floor_material())
    bpy.ops.mesh.primitive_plane_add(size=6.0, location=(0, 2.0, 1.5),
                                     rotation=(math.pi / 2, 0, 0))
    bpy.context.object.data.materials.append(_wall_material())
    _sprinkles(sc, _sprinkle_material())
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy, sun.angle = 3.0, 0.0
    lamp = bpy.data.objects.new("sun", sun)
    lamp.rotation_euler = (math.radians(40), 0, math.radians(30))
    sc.collection.objects.link(lamp)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.05, 0.06, 1)
    sc.world = world
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.lens = 35
    cam.location = (0.0, -3.6, 2.4)
    cam.rotation_euler = (Vector((0, 0.2, 0.2)) - cam.location).to_track_quat(
        "-Z", "Y").to_euler()
    sc.collection.objects.link(cam)
    sc.camera = cam

