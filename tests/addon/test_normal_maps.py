"""Normal Map (tangent space, from an image) and Bump on a plane under a sun, against Cycles
(issue 14, item 6), and what is not mapped is named in the report."""
import math

import numpy as np
import pytest

from blender_helpers import add_camera, add_light, add_plane, assert_agrees_with_cycles, bpy
from test_shader_nodes import node, shader_material


def tilt_image(size=32):
    """A Non-Color tangent-space normal map: normals tilted up to 35° along u, smoothly."""
    image = bpy.data.images.new("tilts", size, size, float_buffer=True)
    image.colorspace_settings.name = "Non-Color"
    u = (np.arange(size) + 0.5) / size
    angle = np.radians(35.0) * np.sin(2 * np.pi * u)[None, :].repeat(size, 0)
    pixels = np.ones((size, size, 4))
    pixels[..., 0] = 0.5 + 0.5 * np.sin(angle)
    pixels[..., 1] = 0.5
    pixels[..., 2] = 0.5 + 0.5 * np.cos(angle)
    image.pixels.foreach_set(pixels.ravel().astype(np.float32))
    image.pack()
    return image


def normal_map_material(image, strength=1.0, space="TANGENT"):
    def build(tree):
        tex = node(tree, "ShaderNodeTexImage", image=image)
        nm = node(tree, "ShaderNodeNormalMap", space=space, in_Strength=strength)
        tree.links.new(node(tree, "ShaderNodeTexCoord").outputs["UV"], tex.inputs["Vector"])
        tree.links.new(tex.outputs["Color"], nm.inputs["Color"])
        return nm.outputs["Normal"]
    return shader_material("normal mapped", build, socket="Normal")


def ramp_bump_material(slope, distance):
    """Bump of height = slope · u (UV x through Separate XYZ and Math)."""
    def build(tree):
        sep = node(tree, "ShaderNodeSeparateXYZ")
        tree.links.new(node(tree, "ShaderNodeTexCoord").outputs["UV"], sep.inputs[0])
        times = node(tree, "ShaderNodeMath", operation="MULTIPLY")
        times.inputs[1].default_value = slope
        tree.links.new(sep.outputs["X"], times.inputs[0])
        bump = node(tree, "ShaderNodeBump", in_Distance=distance, in_Strength=1.0)
        tree.links.new(times.outputs[0], bump.inputs["Height"])
        return bump.outputs["Normal"]
    return shader_material("ramp bump", build, socket="Normal")


def sunlit(scene, material, sun=(0, 0, 3)):
    add_plane(2.0, material=material)
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=2.0)
    add_light(scene, "SUN", sun, 3.0, angle=0.0, target=(0, 0, 0))
    scene.render.resolution_x = scene.render.resolution_y = 32


def exported_material(scene):
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    return exported, exported.scene.materials[0]


def test_image_normal_map_agrees_with_cycles(scene, tmp_path):
    sunlit(scene, normal_map_material(tilt_image()), sun=(1.5, 0.5, 3))
    exported, material = exported_material(scene)
    assert type(material.normal).__name__ == "NormalMap", exported.warnings
    assert not any("normal" in w for w in exported.warnings), exported.warnings
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_bump_of_a_linear_ramp_has_the_analytic_tilt_and_agrees_with_cycles(scene, tmp_path):
    """h = 0.6·u on a 2-unit plane rises 0.3 per unit; with distance 1 the normal tilts by
    atan(0.3), so a sun from straight above lights it by cos(atan(0.3))."""
    sunlit(scene, ramp_bump_material(0.6, 1.0))
    _, material = exported_material(scene)
    assert type(material.normal).__name__ == "Bump"
    ours, theirs = assert_agrees_with_cycles(scene, tmp_path, whitted_samples=1,
                                             cycles_samples=16)
    flat_radiance = 0.8 / math.pi * 3.0          # the Diffuse BSDF's default colour
    expected = flat_radiance * math.cos(math.atan(0.3))
    assert ours[..., :3].mean() == pytest.approx(expected, rel=1e-4)


def test_normal_map_in_object_space_is_reported(scene):
    sunlit(scene, normal_map_material(tilt_image(), space="OBJECT"))
    exported, material = exported_material(scene)
    assert material.normal is None
    assert any("Object space is not supported" in w for w in exported.warnings), \
        exported.warnings
