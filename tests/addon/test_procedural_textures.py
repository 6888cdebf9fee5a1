"""Procedural textures against Cycles, pixel by pixel (issue 22, item 5): a diffuse plane
lit straight down by a sun, its colour fed by the texture, so that the picture is the
texture times one constant in both renderers. The issue's criterion: mean within 1 %, at
most 1 % of the pixels off by more than 0.016 after sRGB."""
import math

import pytest

from blender_helpers import add_camera, add_light, add_plane, assert_agrees_with_cycles, bpy
from test_shader_nodes import node, shader_material


def textured_plane(scene, build, coords="Object"):
    """A 4×4 plane filling a 64×64 frame, its diffuse colour build(tree, vector socket)."""
    def material(tree):
        vector = node(tree, "ShaderNodeTexCoord").outputs[coords] if coords else None
        return build(tree, vector)
    add_plane(4.0, material=shader_material("textured", material))
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    scene.render.resolution_x = scene.render.resolution_y = 64


def texture(kind, output, props=None, **inputs):
    def build(tree, vector):
        tex = tree.nodes.new(kind)
        for key, value in (props or {}).items():
            setattr(tex, key, value)
        for key, value in inputs.items():
            tex.inputs[key.replace("_", " ")].default_value = value
        if vector is not None:
            tree.links.new(vector, next(s for s in tex.inputs if s.identifier == "Vector"))
        return tex.outputs[output]
    return build


def agrees(scene, tmp_path, samples=16):
    """Cycles at 4× Whitted's samples: both integrate the pixel, and what differs is their
    sampling noise where the texture varies within a pixel."""
    return assert_agrees_with_cycles(scene, tmp_path, whitted_samples=samples,
                                     cycles_samples=4 * samples, mean_tol=0.01, pixel_tol=0.01)


NOISE = [
    ("3D", "FBM", "Fac", dict(Scale=3.0, Detail=2.0)),
    ("3D", "FBM", "Color", dict(Scale=2.0, Detail=3.5, Distortion=0.7)),
    ("2D", "FBM", "Fac", dict(Scale=4.0, Detail=1.0, Roughness=0.7, Lacunarity=2.5)),
    ("4D", "FBM", "Color", dict(Scale=2.0, Detail=2.0, W=0.6)),
    ("1D", "FBM", "Fac", dict(W=0.37, Detail=2.0)),
    ("3D", "MULTIFRACTAL", "Fac", dict(Scale=2.0, Detail=2.5, Roughness=0.4)),
    ("3D", "RIDGED_MULTIFRACTAL", "Fac", dict(Scale=2.0, Detail=3.0, Offset=1.0, Gain=1.5)),
    ("3D", "HYBRID_MULTIFRACTAL", "Fac", dict(Scale=2.0, Detail=2.5, Offset=0.4, Gain=1.2)),
    ("2D", "HETERO_TERRAIN", "Fac", dict(Scale=2.0, Detail=2.0, Offset=0.5)),
]
# Values up to 2 with detail finer than a pixel: more samples to tell formula from noise.
SAMPLES = {"HETERO_TERRAIN": 64}


@pytest.mark.parametrize("dims, kind, output, inputs", NOISE)
def test_noise_texture_matches_cycles(scene, tmp_path, dims, kind, output, inputs):
    textured_plane(scene, texture("ShaderNodeTexNoise", output,
                                  dict(noise_dimensions=dims, noise_type=kind), **inputs))
    agrees(scene, tmp_path, SAMPLES.get(kind, 16))


def test_noise_on_generated_coordinates_and_unnormalized(scene, tmp_path):
    """The Vector left unlinked (Generated coordinates); fBM not normalized, lifted into
    the visible range by a Math node."""
    def build(tree, vector):
        tex = node(tree, "ShaderNodeTexNoise", normalize=False, in_Scale=3.0)
        add = node(tree, "ShaderNodeMath", operation="ADD")
        add.inputs[1].default_value = 0.5
        tree.links.new(tex.outputs["Fac"], add.inputs[0])
        return add.outputs[0]
    textured_plane(scene, build, coords=None)
    agrees(scene, tmp_path)


def test_noise_is_not_reported_as_a_fallback(whitted):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    textured_plane(bpy.context.scene, texture("ShaderNodeTexNoise", "Fac"))
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    assert not [w for w in exported.warnings if "Noise" in w], exported.warnings


def cells(build):
    """The texture's Vector: floor(4 · Object), whose cells' edges fall on pixel edges
    (White Noise hashes float bits: only integers are the same in both renderers)."""
    def on_cells(tree, vector):
        scale = node(tree, "ShaderNodeVectorMath", operation="SCALE")
        scale.inputs[3].default_value = 4.0
        floor = node(tree, "ShaderNodeVectorMath", operation="FLOOR")
        tree.links.new(vector, scale.inputs[0])
        tree.links.new(scale.outputs[0], floor.inputs[0])
        return build(tree, floor.outputs[0])
    return on_cells


@pytest.mark.parametrize("dims, output", [("2D", "Color"), ("3D", "Value"), ("4D", "Color")])
def test_white_noise_matches_cycles(scene, tmp_path, dims, output):
    w = dict(W=0.3) if dims == "4D" else {}
    textured_plane(scene, cells(texture("ShaderNodeTexWhiteNoise", output,
                                        dict(noise_dimensions=dims), **w)))
    agrees(scene, tmp_path, samples=4)


@pytest.mark.parametrize("kind", ["LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "SPHERICAL",
                                  "QUADRATIC_SPHERE", "RADIAL"])
def test_gradient_matches_cycles(scene, tmp_path, kind):
    textured_plane(scene, texture("ShaderNodeTexGradient", "Fac", dict(gradient_type=kind)))
    agrees(scene, tmp_path)


WAVES = [
    (dict(wave_type="BANDS", bands_direction="X", wave_profile="SIN"), dict(Scale=0.5)),
    (dict(wave_type="BANDS", bands_direction="DIAGONAL", wave_profile="TRI"),
     dict(Scale=0.3, Distortion=4.0, Detail=3.0, Detail_Scale=0.5)),
    (dict(wave_type="RINGS", rings_direction="SPHERICAL", wave_profile="SIN"),
     dict(Scale=0.3, Distortion=2.0, Detail=1.5, Phase_Offset=1.0)),
    (dict(wave_type="RINGS", rings_direction="Y", wave_profile="TRI"), dict(Scale=0.4)),
    # A saw jumps: a period of one unit (16 pixels) puts every jump on a pixel edge.
    (dict(wave_type="BANDS", bands_direction="X", wave_profile="SAW"), dict(Scale=math.pi / 10)),
]


@pytest.mark.parametrize("props, inputs", WAVES)
def test_wave_matches_cycles(scene, tmp_path, props, inputs):
    textured_plane(scene, texture("ShaderNodeTexWave", "Fac", props, **inputs))
    agrees(scene, tmp_path)


@pytest.mark.parametrize("depth, output, inputs", [
    (2, "Color", dict(Scale=0.6, Distortion=1.0)), (4, "Fac", dict(Scale=0.4, Distortion=2.0))])
def test_magic_matches_cycles(scene, tmp_path, depth, output, inputs):
    textured_plane(scene, texture("ShaderNodeTexMagic", output,
                                  dict(turbulence_depth=depth), **inputs))
    agrees(scene, tmp_path)


def test_unmapped_texture_and_legacy_mapping_are_named(whitted):
    """Gabor still falls back with docs/blender-mapping.md's line; a Noise's hidden 2.7x
    texture mapping, which Cycles applies, is named too."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    textured_plane(sc, texture("ShaderNodeTexGabor", "Value"))
    plane = next(o for o in sc.objects if o.type == "MESH")
    plane.active_material.name = "cells"
    mapped = texture("ShaderNodeTexNoise", "Fac")

    def moved(tree, vector):
        out = mapped(tree, vector)
        out.node.texture_mapping.scale = (2.0, 1.0, 1.0)
        return out
    from whitted.addon.export import export_scene
    textured_plane(sc, moved)
    warnings = export_scene(bpy.context.evaluated_depsgraph_get()).warnings
    assert ("material 'cells': shader node ShaderNodeTexGabor ('Gabor Texture') feeding "
            "'Diffuse BSDF' Color is not supported; the unlinked value of Color is used"
            in warnings), warnings
    assert any("Noise Texture 'Noise Texture': its legacy texture mapping is ignored" in w
               for w in warnings), warnings


@pytest.mark.parametrize("props, inputs", [
    # Scale 1 on Object coordinates (16 pixels a unit): bricks of 1 × 0.5 with mortar
    # 1/16, every edge on a pixel edge; then a squashed, offset, smoothed and tinted wall.
    ({}, dict(Scale=1.0, Brick_Width=1.0, Row_Height=0.5, Mortar_Size=0.0625,
              Mortar_Smooth=0.0)),
    (dict(offset=0.25, offset_frequency=3, squash=0.5, squash_frequency=2),
     dict(Scale=1.0, Brick_Width=1.0, Row_Height=0.5, Mortar_Size=0.25, Mortar_Smooth=1.0,
          Bias=0.2, Color1=(0.9, 0.3, 0.1, 1))),
])
@pytest.mark.parametrize("output", ["Color", "Fac"])
def test_brick_matches_cycles(scene, tmp_path, props, inputs, output):
    textured_plane(scene, texture("ShaderNodeTexBrick", output, props, **inputs))
    agrees(scene, tmp_path)
