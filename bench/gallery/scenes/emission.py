"""Gallery scene: emission that lights, and an area light seen in a mirror sphere.

A warm emissive panel (a mesh with an Emission shader, no light object) lights a floor, a
cube and a mirror sphere; a cool rectangular area light off to the side shows as a
rectangle in the sphere, as Cycles shows it (light objects are seen by glossy rays, not by
the camera, by default). bench/gallery/gallery.py renders it with Whitted and Cycles side by side
(`--only emission`).
"""
import math

import bpy
from mathutils import Vector

TITLE = "Emission lights the scene; an area light in a mirror"
CAPTION = ("The only light on the left is an emissive panel (Emission shader, strength 12): "
           "Whitted samples emissive meshes as lights. The rectangle in the chrome sphere is "
           "an area light, seen by reflection rays as in Cycles.")


def _material(name, shader, **inputs):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    node = tree.nodes.new(shader)
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    tree.links.new(node.outputs[0], out.inputs["Surface"])
    return mat


def _add(obj, material):
    obj.data.materials.append(material)
    return obj


def build(sc) -> None:
    bpy.ops.mesh.primitive_plane_add(size=10.0)
    _add(bpy.context.object, _material("floor", "ShaderNodeBsdfDiffuse",
                                       Color=(0.7, 0.7, 0.7, 1)))
    bpy.ops.mesh.primitive_cube_add(size=0.7, location=(-0.9, 0.2, 0.35))
    _add(bpy.context.object, _material("blue", "ShaderNodeBsdfDiffuse",
                                       Color=(0.2, 0.35, 0.8, 1)))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0.7, 0.0, 0.6), segments=64,
                                         ring_count=32)
    sphere = bpy.context.object
    for poly in sphere.data.polygons:
        poly.use_smooth = True
    _add(sphere, _material("chrome", "ShaderNodeBsdfGlossy", Color=(0.9, 0.9, 0.9, 1),
                           Roughness=0.0))
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(-1.3, 0.9, 1.7),
                                     rotation=(math.radians(-60), 0, 0))
    panel = bpy.context.object
    panel.scale = (1.6, 0.4, 1.0)
    _add(panel, _material("panel", "ShaderNodeEmission", Color=(1.0, 0.8, 0.55, 1),
                          Strength=12.0))
    light = bpy.data.lights.new("area", "AREA")
    light.shape, light.size, light.size_y = "RECTANGLE", 1.0, 0.5
    light.energy, light.color = 60.0, (0.7, 0.85, 1.0)
    lamp = bpy.data.objects.new("area", light)
    lamp.location = (2.6, -2.2, 1.6)
    lamp.rotation_euler = (Vector((0.7, 0, 0.6)) - lamp.location).to_track_quat(
        "-Z", "Y").to_euler()
    sc.collection.objects.link(lamp)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.lens = 40
    cam.location = (0.0, -5.0, 1.7)
    cam.rotation_euler = (Vector((0, 0, 0.55)) - cam.location).to_track_quat(
        "-Z", "Y").to_euler()
    sc.collection.objects.link(cam)
    sc.camera = cam

