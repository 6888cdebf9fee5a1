"""Issue 23 item 8: node graphs that link in a cycle give a report line naming the nodes
(they were "internal error (RecursionError)" and a traceback), and a Blender image over the
8192² texture limit is refused with a clear error before its pixels are copied."""
import pytest

from blender_helpers import add_camera, add_plane, bpy, node_material


def exported():
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


@pytest.fixture
def framed(scene):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    return scene


def test_two_mix_shaders_feeding_each_other_are_named(framed):
    mat = node_material("loop", "ShaderNodeMixShader")
    tree = mat.node_tree
    first = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeMixShader")
    second = tree.nodes.new("ShaderNodeMixShader")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(second.outputs[0], first.inputs[1])
    tree.links.new(first.outputs[0], second.inputs[1])
    tree.links.new(diffuse.outputs[0], first.inputs[2])
    add_plane(1.0, material=mat)
    result = exported()
    said = [w for w in result.warnings if "cycle" in w]
    assert said, result.warnings
    assert first.name in said[0] and second.name in said[0]
    assert "material 'loop'" in said[0]


def test_value_nodes_in_a_cycle_are_named(framed):
    mat = node_material("maths", "ShaderNodeBsdfDiffuse")
    tree = mat.node_tree
    bsdf = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfDiffuse")
    tex = tree.nodes.new("ShaderNodeTexChecker")
    a = tree.nodes.new("ShaderNodeMath")
    b = tree.nodes.new("ShaderNodeMath")
    tree.links.new(tree.nodes.new("ShaderNodeTexCoord").outputs["UV"], tex.inputs["Vector"])
    tree.links.new(tex.outputs["Fac"], a.inputs[0])
    tree.links.new(b.outputs[0], a.inputs[1])
    tree.links.new(a.outputs[0], b.inputs[0])
    tree.links.new(a.outputs[0], bsdf.inputs["Color"])
    add_plane(1.0, material=mat)
    result = exported()
    said = [w for w in result.warnings if "cycle" in w]
    assert said, result.warnings
    assert a.name in said[0] or b.name in said[0]


def test_an_image_over_the_texture_limit_is_refused(framed):
    from whitted.core import SceneError
    image = bpy.data.images.new("huge", 16384, 16384)       # generated: no file, no pixels yet
    mat = node_material("big", "ShaderNodeBsdfDiffuse")
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    bsdf = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfDiffuse")
    tree.links.new(tex.outputs["Color"], bsdf.inputs["Color"])
    add_plane(1.0, material=mat)
    with pytest.raises(SceneError, match=r"'huge': 16384x16384 = 268,435,456 pixels, more "
                                         r"than the limit of 67,108,864"):
        exported()
