"""Gallery scene: World fog lit by a spot, a ball casting a shadow through the beam."""
import math

import bpy

import demo

TITLE = "Volumes: fog lit by a spot"
CAPTION = ("A World Volume Scatter (density 0.12, anisotropy 0.3) fills the scene; a spot "
           "from above lights a cone of it and a pool on the floor, and a ball in the beam "
           "casts a shadow through the fog. Whitted marches each camera ray's segment with "
           "16 stratified distances (Volume Steps), equiangular towards the lamp, a shadow "
           "ray at each, weighted by Henyey–Greenstein: single scattering, as Cycles' "
           "Volume Bounces 0 computes it.")
CYCLES_SAMPLES = 1024


def build(sc) -> None:
    world = bpy.data.worlds.new("fog")
    world.use_nodes = True
    nodes = world.node_tree.nodes
    nodes["Background"].inputs["Strength"].default_value = 0.0
    scatter = nodes.new("ShaderNodeVolumeScatter")
    scatter.inputs["Density"].default_value = 0.12
    scatter.inputs["Anisotropy"].default_value = 0.3
    world.node_tree.links.new(scatter.outputs[0], nodes["World Output"].inputs["Volume"])
    sc.world = world
    floor = demo.bsdf("floor", "ShaderNodeBsdfDiffuse", Color=(0.6, 0.6, 0.6, 1.0))
    bpy.ops.mesh.primitive_plane_add(size=60.0)
    bpy.context.object.data.materials.append(floor)
    clay = demo.bsdf("clay", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.25, 0.2, 1.0))
    demo.sphere("ball", (0.3, 0.2, 1.6), clay).scale = (0.45, 0.45, 0.45)
    spot = bpy.data.objects.new("spot", bpy.data.lights.new("spot", "SPOT"))
    spot.data.energy, spot.data.shadow_soft_size = 4000.0, 0.0
    spot.data.spot_size, spot.data.spot_blend = math.radians(45), 0.3
    spot.location = (0.0, 0.0, 4.5)
    demo.look_at(spot, (0.0, 0.0, 0.0))
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -8.0, 2.2)
    camera.data.lens = 30.0
    demo.look_at(camera, (0.0, 0.0, 1.6))
    for obj in (spot, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.whitted.samples = 16
    sc.whitted.volume_steps = 16
