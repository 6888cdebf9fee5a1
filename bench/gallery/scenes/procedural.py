"""Gallery scene: procedural textures computed with Cycles' formulas, six tiles.

Noise (fBM with distortion, its Color output), Ridged Multifractal noise through a
ColorRamp, White Noise per cell, Wave rings with distortion, Magic, and a radial
Gradient; each tile a Diffuse BSDF lit by a sun. bench/gallery/gallery.py renders it with
Whitted and Cycles side by side (`--only procedural`).
"""
import math

import bpy

TITLE = "Procedural textures: Noise, White Noise, Wave, Magic, Gradient"
CAPTION = ("Top row: Noise (fBM, detail 4, distortion 0.6, its Color output), Ridged "
           "Multifractal noise through a ColorRamp, White Noise on floor(4 · Object) cells. "
           "Bottom row: Wave rings distorted by fBM, Magic at depth 3, a radial Gradient. "
           "Each texture is computed per hit with Cycles' formulas (lookup3 hashes, Perlin "
           "gradients and fades), in both back ends.")
CYCLES_SAMPLES = 128


def _tile(location, build):
    mat = bpy.data.materials.new("tile")
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    bsdf = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(bsdf.outputs[0], out.inputs["Surface"])
    coords = tree.nodes.new("ShaderNodeTexCoord").outputs["Object"]
    tree.links.new(build(tree, coords), bsdf.inputs["Color"])
    bpy.ops.mesh.primitive_plane_add(size=1.9, location=location)
    bpy.context.object.data.materials.append(mat)


def _texture(tree, kind, vector, props=None, **inputs):
    tex = tree.nodes.new(kind)
    for key, value in (props or {}).items():
        setattr(tex, key, value)
    for key, value in inputs.items():
        tex.inputs[key.replace("_", " ")].default_value = value
    socket = next(s for s in tex.inputs if s.identifier == "Vector")
    tree.links.new(vector, socket)
    return tex


def _ramp(tree, fac, colours):
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    for element, (position, colour) in zip(ramp.color_ramp.elements, colours):
        element.position, element.color = position, (*colour, 1)
    tree.links.new(fac, ramp.inputs["Fac"])
    return ramp.outputs["Color"]


def _noise(tree, v):
    return _texture(tree, "ShaderNodeTexNoise", v, Scale=2.5, Detail=4.0,
                    Distortion=0.6).outputs["Color"]


def _ridged(tree, v):
    tex = _texture(tree, "ShaderNodeTexNoise", v, dict(noise_type="RIDGED_MULTIFRACTAL"),
                   Scale=1.5, Detail=5.0, Offset=0.9, Gain=1.0)
    return _ramp(tree, tex.outputs["Fac"], ((0.2, (0.05, 0.1, 0.3)), (1.0, (0.9, 0.8, 0.5))))


def _cells(tree, v):
    scale = tree.nodes.new("ShaderNodeVectorMath")
    scale.operation = "SCALE"
    scale.inputs[3].default_value = 4.0
    floor = tree.nodes.new("ShaderNodeVectorMath")
    floor.operation = "FLOOR"
    tree.links.new(v, scale.inputs[0])
    tree.links.new(scale.outputs[0], floor.inputs[0])
    return _texture(tree, "ShaderNodeTexWhiteNoise", floor.outputs[0]).outputs["Color"]


def _wave(tree, v):
    tex = _texture(tree, "ShaderNodeTexWave", v, dict(wave_type="RINGS"), Scale=0.8,
                   Distortion=4.0, Detail=3.0, Detail_Scale=1.5)
    return _ramp(tree, tex.outputs["Fac"], ((0.0, (0.35, 0.15, 0.05)), (1.0, (0.9, 0.7, 0.4))))


def _magic(tree, v):
    return _texture(tree, "ShaderNodeTexMagic", v, dict(turbulence_depth=3), Scale=1.2,
                    Distortion=1.5).outputs["Color"]


def _gradient(tree, v):
    tex = _texture(tree, "ShaderNodeTexGradient", v, dict(gradient_type="RADIAL"))
    return _ramp(tree, tex.outputs["Fac"], ((0.0, (0.1, 0.5, 0.3)), (1.0, (0.9, 0.9, 0.2))))


def build(sc) -> None:
    for i, make in enumerate((_noise, _ridged, _cells, _wave, _magic, _gradient)):
        _tile(((i % 3 - 1) * 2.0, (0.5 - i // 3) * 2.0, 0.0), make)
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy, sun.angle = 3.0, 0.0
    lamp = bpy.data.objects.new("sun", sun)
    lamp.rotation_euler = (math.radians(20), 0, math.radians(20))
    sc.collection.objects.link(lamp)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 6.2
    cam.location = (0.0, 0.0, 5.0)
    sc.collection.objects.link(cam)
    sc.camera = cam
