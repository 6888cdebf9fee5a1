"""Gallery scene: highlights of a point light and a sun on rough metal (issue 22, item 7)."""
import bpy

import demo

TITLE = "Highlights of lamps on rough metal"
ROUGHNESS = (0.2, 0.5, 0.8)
CAPTION = (f"Copper Principled spheres, metallic 1, roughness "
           f"{', '.join(f'{r:g}' for r in ROUGHNESS)} (left to right, Cycles' default "
           "Multiscatter GGX), on a grey floor, lit by a point light (upper left) and a sun "
           "(from the right), with no world. Rays cannot find a point light or a sun, so "
           "Whitted's direct light evaluates the rough reflection's own GGX lobe "
           "(D·G·F / 4 cos θo cos θi, the one its glossy rays sample) with Multiscatter GGX's "
           "energy compensation; it was a Blinn-Phong fit, 0.73× of Cycles on a rough metal "
           "floor. Mean Whitted / Cycles of such a floor now: 0.99 to 1.01 "
           "(tests/addon/test_highlights_cycles.py).")
CYCLES_SAMPLES = 256


def copper(roughness: float):
    mat = demo.principled(f"copper {roughness:g}", (0.95, 0.64, 0.54), metallic=1.0,
                          roughness=roughness)
    mat.node_tree.nodes["Principled BSDF"].distribution = "MULTI_GGX"
    return mat


def build(sc) -> None:
    for i, r in enumerate(ROUGHNESS):
        demo.sphere(f"copper{i}", (-1.5 + 1.5 * i, 0.0, 0.6), copper(r))
        bpy.context.object.scale = (0.6, 0.6, 0.6)
    bpy.ops.mesh.primitive_plane_add(size=40.0)
    bpy.context.object.data.materials.append(
        demo.bsdf("floor", "ShaderNodeBsdfDiffuse", Color=(0.3, 0.3, 0.3, 1.0)))
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", "POINT"))
    lamp.data.energy, lamp.data.shadow_soft_size = 400.0, 0.0
    lamp.location = (-3.0, -3.0, 4.0)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy, sun.data.angle = 2.0, 0.0
    sun.location = (6.0, 2.0, 3.0)
    demo.look_at(sun, (0.0, 0.0, 0.0))
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -6.0, 2.0)
    camera.data.lens = 45.0
    demo.look_at(camera, (0.0, 0.0, 0.55))
    for obj in (lamp, sun, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    sc.whitted.samples = 16
    sc.whitted.glossy_samples = 8
