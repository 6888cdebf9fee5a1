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
    sky = sky_scene(sc, "sky", lens=35.0, target=(0.0, 0.0, 0.5))
    sky.sky_type = "PREETHAM"
    e, a = math.radians(25.0), math.radians(-60.0)
    sky.sun_direction = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    sky.turbidity = 3.0


def sky_scene(sc, world_name: str, lens: float, target: tuple):
    """Clay and mirror spheres on a checker floor, no lamp, a world whose Background is a
    Sky Texture: the node, for the caller to set its model."""
    materials = demo.agreeing_materials()
    demo.sphere("clay", (-0.6, 0.0, 0.5), materials["clay"])
    bpy.context.object.scale = (0.5, 0.5, 0.5)
    demo.sphere("mirror", (0.7, 0.4, 0.5), materials["mirror"])
    bpy.context.object.scale = (0.5, 0.5, 0.5)
    bpy.ops.mesh.primitive_plane_add(size=10.0)
    bpy.context.object.data.materials.append(materials["floor"])
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -4.2, 1.6)
    demo.look_at(camera, target)
    camera.data.lens = lens
    sc.collection.objects.link(camera)
    sc.camera = camera
    world = bpy.data.worlds.new(world_name)
    world.use_nodes = True
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    sc.world = world
    sc.whitted.samples = 16
    return sky
