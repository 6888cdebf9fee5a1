"""The demo scene, built with bpy: three spheres (clay, mirror, glass) on a checker floor.

Two ways to run it:
  python scenes/demo.py out/demo.png            (the bpy wheel: builds, renders, saves)
  blender -b --factory-startup --python scenes/demo.py -E WHITTED -o //out/demo_ -f 1
                                                 (a Blender binary: builds; Blender renders)
Either way the add-on is loaded from this checkout, as the package `whitted`.
"""
import math
import os
import sys
from pathlib import Path

import bpy
from mathutils import Vector

ROOT = Path(__file__).resolve().parents[1]


def load_addon():
    """Make this checkout importable as `whitted` (its name as an extension) and register."""
    if "whitted" not in sys.modules:
        link_dir = ROOT / "out" / "addon_path"
        link_dir.mkdir(parents=True, exist_ok=True)
        link = link_dir / "whitted"
        if not link.exists():
            link.symlink_to(ROOT, target_is_directory=True)
        sys.path.insert(0, str(link_dir))
    import whitted
    if not hasattr(bpy.types.Scene, "whitted"):
        whitted.register()
    return whitted


def principled(name, color, metallic=0.0, roughness=0.5, transmission=0.0):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Metallic"].default_value = metallic
    bsdf.inputs["Roughness"].default_value = roughness
    key = "Transmission Weight" if "Transmission Weight" in bsdf.inputs else "Transmission"
    bsdf.inputs[key].default_value = transmission
    return mat


def checker(name, color1, color2, scale):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = 1.0
    tex = nodes.new("ShaderNodeTexChecker")
    tex.inputs["Color1"].default_value = (*color1, 1.0)
    tex.inputs["Color2"].default_value = (*color2, 1.0)
    tex.inputs["Scale"].default_value = scale
    coords = nodes.new("ShaderNodeTexCoord")
    links.new(coords.outputs["UV"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def bsdf(name, node_type, **inputs):
    """A material of one BSDF node (Diffuse, Glossy, Glass) feeding the output."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    node = nodes.new(node_type)
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    mat.node_tree.links.new(node.outputs[0], nodes["Material Output"].inputs["Surface"])
    return mat


def agreeing_materials():
    """The demo's materials as BSDFs that Whitted and Cycles (in the Whitted domain) model
    alike: Lambert clay, an ideal mirror without Fresnel, smooth glass, a Lambert checker.
    build(agree=True) also turns off what the two light differently: the world's light and
    the sun's angular size, and casts Whitted's glass shadows opaque, as Cycles without
    caustics casts them (Filtered ones let tinted light through: RMSE 0.05 apart)."""
    floor = checker("floor", (0.8, 0.8, 0.8), (0.1, 0.1, 0.1), 40.0)
    nodes, links = floor.node_tree.nodes, floor.node_tree.links
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    links.new(nodes["Checker Texture"].outputs["Color"], diffuse.inputs["Color"])
    links.new(diffuse.outputs[0], nodes["Material Output"].inputs["Surface"])
    return {"clay": bsdf("clay", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.25, 0.2, 1.0)),
            "mirror": bsdf("mirror", "ShaderNodeBsdfGlossy", Color=(0.9, 0.9, 0.9, 1.0),
                           Roughness=0.0),
            "glass": bsdf("glass", "ShaderNodeBsdfGlass", Color=(1.0, 1.0, 1.0, 1.0),
                          Roughness=0.0, IOR=1.5),
            "floor": floor}


def demo_materials():
    return {"clay": principled("clay", (0.8, 0.25, 0.2), roughness=0.4),
            "mirror": principled("mirror", (0.9, 0.9, 0.9), metallic=1.0, roughness=0.0),
            "glass": principled("glass", (1.0, 1.0, 1.0), roughness=0.0, transmission=1.0),
            "floor": checker("floor", (0.8, 0.8, 0.8), (0.1, 0.1, 0.1), 40.0)}


def sphere(name, location, material):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.0,
                                         location=location)
    obj = bpy.context.object
    obj.name = name
    for poly in obj.data.polygons:
        poly.use_smooth = True
    obj.data.materials.append(material)
    return obj


def look_at(obj, target):
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def build(width=960, height=540, agree=False):
    """The demo scene; `agree`: with agreeing_materials() instead of Principled ones."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    materials = agreeing_materials() if agree else demo_materials()
    sphere("clay", (2.3, 0.6, 1.0), materials["clay"])
    sphere("mirror", (-2.3, 0.6, 1.0), materials["mirror"])
    sphere("glass", (0.0, -0.4, 1.0), materials["glass"])
    bpy.ops.mesh.primitive_plane_add(size=40.0)
    floor = bpy.context.object
    floor.name = "floor"
    floor.data.materials.append(materials["floor"])

    key = bpy.data.objects.new("key", bpy.data.lights.new("key", "POINT"))
    key.data.energy = 1500.0
    key.data.shadow_soft_size = 0.0
    key.location = (4.0, -4.0, 6.0)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 1.5
    sun.data.color = (1.0, 0.95, 0.85)
    sun.rotation_euler = Vector((1.0, -1.5, 2.0)).to_track_quat("Z", "Y").to_euler()
    if agree:
        sun.data.angle = 0.0        # Whitted's sun is a direction; Cycles' a disk in mirrors
        scene.whitted.transmissive_shadows = "OPAQUE"     # as Cycles without caustics
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -8.0, 2.6)
    look_at(camera, (0.0, 0.0, 0.9))
    camera.data.sensor_fit = "VERTICAL"
    camera.data.angle_y = math.radians(38.0)
    for obj in (key, sun, camera):
        scene.collection.objects.link(obj)
    scene.camera = camera

    world = bpy.data.worlds.new("world")
    # Whitted lights with the world colour as unshadowed ambient; Cycles shadows it (the
    # clay's underside, the floor at contact): the agreeing scene has no world light.
    world.color = (0.0, 0.0, 0.0) if agree else (0.05, 0.06, 0.09)
    scene.world = world
    scene.render.engine = "WHITTED"
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    # Whitted's own PNGs are plain sRGB; show the demo the same way, not through AgX/Filmic.
    scene.view_settings.view_transform = "Standard"
    scene.whitted.samples = 4
    scene.whitted.max_depth = 8
    return scene


def inside_blender_binary() -> bool:
    """True under `blender … --python demo.py`, False under the bpy wheel's Python."""
    return "--python" in sys.argv


def script_args(argv: list) -> list:
    """This script's own arguments: after `--` (Blender keeps its flags in sys.argv)."""
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    return [] if inside_blender_binary() else argv[1:]


def main(argv):
    whitted = load_addon()
    scene = build()
    if inside_blender_binary() and not argv:
        return          # `blender -b … --python demo.py -E WHITTED -f 1`: Blender renders
    out = Path(argv[0] if argv else ROOT / "out" / "demo.png").resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    scene.render.filepath = str(out)
    try:
        bpy.ops.render.render(write_still=True)
    finally:
        whitted.unregister()     # bpy 4.5 hangs at exit while an engine is registered
    print(f"wrote {out}")


if __name__ == "__main__":
    main(script_args(sys.argv))
