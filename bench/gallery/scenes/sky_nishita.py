"""Gallery scene: a Nishita Sky Texture (Blender's default sky) and its sun as the only light."""
import math

import bpy

import demo

TITLE = "Lit by a Nishita sky and its sun"
CAPTION = ("Clay and mirror spheres on a checker floor under Blender's default Sky Texture, "
           "Nishita (sun 12° up, dust 2, strength 0.03), with no lamp: Whitted bakes the "
           "single-scattering sky as Blender precomputes it and Cycles looks it up; its sun "
           "disc is seen as Cycles draws it and lights as a sun light, so the floor gets "
           "the sun's 0.5° penumbra and the sky's soft shadow.")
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
    demo.look_at(camera, (0.0, 0.0, 0.6))
    camera.data.lens = 30.0
    sc.collection.objects.link(camera)
    sc.camera = camera
    world = bpy.data.worlds.new("nishita")
    world.use_nodes = True
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "NISHITA"
    sky.sun_elevation = math.radians(12.0)
    sky.sun_rotation = math.radians(215.0)
    sky.dust_density = 2.0
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = 0.03
    sc.world = world
    sc.whitted.samples = 16
