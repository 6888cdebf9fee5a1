"""Procedural textures against Cycles, pixel by pixel (issue 22, item 5): a diffuse plane
lit straight down by a sun, its colour fed by the texture, so that the picture is the
texture times one constant in both renderers. The issue's criterion: mean within 1 %, at
most 1 % of the pixels off by more than 0.016 after sRGB."""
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
