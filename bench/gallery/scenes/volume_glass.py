"""Gallery scene: absorbing glass, and a glowing coloured core inside a glass ball."""
import bpy

import demo

TITLE = "Volumes: absorbing glass and a glowing core"
CAPTION = ("Left, a glass ball holding Volume Absorption (colour (0.9, 0.5, 0.1), density "
           "1.5): Beer–Lambert along every refracted ray inside it. Right, a clear glass "
           "ball holding a smaller ball of Principled Volume (orange emission, strength 2, "
           "density 0.6): the glow is emission along each segment through the core, "
           "attenuated by its absorption and scattering, and the core scatters the key "
           "light. Glass shadows opaque, as Cycles casts them without caustics.")
CYCLES_SAMPLES = 512


def _volume(mat, kind, **inputs):
    nodes = mat.node_tree.nodes
    node = nodes.new(kind)
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    mat.node_tree.links.new(node.outputs[0], nodes["Material Output"].inputs["Volume"])
    return node


def _glass(name):
    return demo.bsdf(name, "ShaderNodeBsdfGlass", Color=(1.0, 1.0, 1.0, 1.0), Roughness=0.0,
                     IOR=1.5)


def build(sc) -> None:
    amber = _glass("amber")
    _volume(amber, "ShaderNodeVolumeAbsorption", Color=(0.9, 0.5, 0.1, 1.0), Density=1.5)
    demo.sphere("amber", (-1.2, 0.0, 0.9), amber).scale = (0.9, 0.9, 0.9)
    demo.sphere("shell", (1.2, 0.0, 0.9), _glass("clear")).scale = (0.9, 0.9, 0.9)
    core = bpy.data.materials.new("core")
    core.use_nodes = True
    core.node_tree.nodes.remove(core.node_tree.nodes["Principled BSDF"])
    _volume(core, "ShaderNodeVolumePrincipled", Color=(0.8, 0.4, 0.2, 1.0), Density=0.6,
            **{"Emission Strength": 2.0, "Emission Color": (1.0, 0.45, 0.1, 1.0)})
    demo.sphere("core", (1.2, 0.0, 0.9), core).scale = (0.45, 0.45, 0.45)
    floor = demo.agreeing_materials()["floor"]
    bpy.ops.mesh.primitive_plane_add(size=40.0)
    bpy.context.object.data.materials.append(floor)
    key = bpy.data.objects.new("key", bpy.data.lights.new("key", "POINT"))
    key.data.energy, key.data.shadow_soft_size = 1200.0, 0.0
    key.location = (2.5, -3.0, 5.0)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -6.0, 2.4)
    camera.data.lens = 40.0
    demo.look_at(camera, (0.0, 0.0, 0.8))
    for obj in (key, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    sc.whitted.samples = 16
    sc.whitted.transmissive_shadows = "OPAQUE"
