"""Gallery scene: lit by the sky alone, a Preetham Sky Texture as the world light."""
import math

import bpy

import demo

TITLE = "Lit by the sky"
CAPTION = ("Clay and mirror spheres on a checker floor with no lamp at all: a Preetham Sky "
           "Texture (sun 25° up, turbidity 3) is the only light. Whitted samples it with 16 "
           "shadow rays per point (World Samples), so the floor gets the soft sky shadows "
           "Cycles' direct light gives; the mirror shows the sky itself.")
CYCLES_SAMPLES = 256


def build(sc) -> None:
    materials = demo.agreeing_materials()
    demo.sphere("clay", (-0.6, 0.0, 0.5), materials["clay"])
    bpy.context.object.scale = (0.5, 0.5, 0.5)
    demo.sphere("mirror", (0.7, 0.4, 0.5), materials["mirror"])
    bpy.context.object.scale = (0.5, 0.5, 0.5)
    bpy.ops.mesh.primitive_plane_add(size=10.0)
    bpy.context.object.data.materials.append(materials["floor"])
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -4.2, 1.6)
    demo.look_at(camera, (0.0, 0.0, 0.5))
    camera.data.lens = 35.0
    sc.collection.objects.link(camera)
    sc.camera = camera
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "PREETHAM"
    e, a = math.radians(25.0), math.radians(-60.0)
    sky.sun_direction = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    sky.turbidity = 3.0
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    sc.world = world
    sc.whitted.samples = 16
