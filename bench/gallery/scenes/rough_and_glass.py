"""Gallery scene: a roughness sweep of gold spheres, and a glass ball casting a shadow."""
import bpy

import demo

TITLE = "Rough reflection and glass shadows"
ROUGHNESS = (0.0, 0.05, 0.2, 0.35, 0.6)
CAPTION = (f"Gold GGX spheres of roughness {', '.join(f'{r:g}' for r in ROUGHNESS)} (left "
           "to right) in front of a glowing red and blue wall on a checker floor, and a glass "
           "ball in front. Whitted traces 8 stratified rays through each rough lobe; the "
           "reflection blurs continuously, with no cliff at 0.2. Whitted's glass shadow is "
           "filtered (its default, closer to Cycles with caustics on; "
           "tests/addon/test_surfaces_cycles.py); Cycles here, in the Whitted domain, traces "
           "no caustics, so its glass shadow is black. Point-light highlights on the rough "
           "spheres are each sphere's GGX lobe itself, as in Cycles (they were a Blinn-Phong "
           "fit of it); the glowing walls light the floor in both.")
CYCLES_SAMPLES = 512


def gold(roughness: float):
    mat = demo.bsdf(f"gold {roughness:g}", "ShaderNodeBsdfGlossy", Color=(0.95, 0.7, 0.3, 1.0),
                    Roughness=roughness)
    mat.node_tree.nodes["Glossy BSDF"].distribution = "GGX"
    return mat


def build(sc) -> None:
    for i, r in enumerate(ROUGHNESS):
        demo.sphere(f"gold{i}", (-2.4 + 1.2 * i, 0.8, 0.5), gold(r))
        bpy.context.object.scale = (0.5, 0.5, 0.5)
    glass = demo.bsdf("glass", "ShaderNodeBsdfGlass", Color=(1.0, 1.0, 1.0, 1.0),
                      Roughness=0.0, IOR=1.5)
    demo.sphere("glass", (0.6, -0.9, 0.45), glass)
    bpy.context.object.scale = (0.45, 0.45, 0.45)
    floor = demo.agreeing_materials()["floor"]
    bpy.ops.mesh.primitive_plane_add(size=40.0)
    bpy.context.object.data.materials.append(floor)
    for x, colour in ((-3.0, (1.0, 0.25, 0.1, 1.0)), (3.0, (0.1, 0.35, 1.0, 1.0))):
        bpy.ops.mesh.primitive_plane_add(size=6.0, location=(x, 3.5, 3.0),
                                         rotation=(1.5708, 0.0, 0.0))
        bpy.context.object.data.materials.append(
            demo.bsdf(f"wall {x:g}", "ShaderNodeEmission", Color=colour, Strength=1.5))
    key = bpy.data.objects.new("key", bpy.data.lights.new("key", "POINT"))
    key.data.energy, key.data.shadow_soft_size = 900.0, 0.0
    key.location = (2.0, -3.0, 5.0)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -6.0, 2.2)
    camera.data.lens = 40.0
    demo.look_at(camera, (0.0, 0.3, 0.5))
    for obj in (key, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    sc.whitted.samples = 16
    sc.whitted.glossy_samples = 8
