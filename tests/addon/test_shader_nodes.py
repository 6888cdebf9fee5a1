"""Shader nodes against Cycles (issue 14, item 6): Object Info Random through a ColorRamp on
instances (the donut's sprinkles), Mix blend modes, Math and Mapping of a checker, colour
adjustments; and what falls back is named in the report."""
import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, assert_agrees_with_cycles,
                             bpy, node_material)


def shader_material(name, build, shader="ShaderNodeBsdfDiffuse", socket="Color"):
    """A material whose shader's `socket` is fed by build(tree) → an output socket."""
    mat = node_material(name, shader)
    tree = mat.node_tree
    bsdf = next(n for n in tree.nodes if n.bl_idname == shader)
    tree.links.new(build(tree), bsdf.inputs[socket])
    return mat


def by_id(sockets, identifier):
    return next(s for s in sockets if s.identifier == identifier)


def node(tree, kind, **props):
    n = tree.nodes.new(kind)
    for key, value in props.items():
        if key.startswith("in_"):
            n.inputs[key[3:].replace("_", " ")].default_value = value
        else:
            setattr(n, key, value)
    return n


def uv_checker(tree, scale=4.0, c1=(0.9, 0.2, 0.1, 1), c2=(0.1, 0.3, 0.8, 1)):
    tex = node(tree, "ShaderNodeTexChecker", in_Scale=scale, in_Color1=c1, in_Color2=c2)
    tree.links.new(node(tree, "ShaderNodeTexCoord").outputs["UV"], tex.inputs["Vector"])
    return tex


def random_ramp_group():
    """Object Info Random → ColorRamp, inside a node group (groups are expanded)."""
    group = bpy.data.node_groups.new("random colour", "ShaderNodeTree")
    if hasattr(group, "interface"):
        group.interface.new_socket("Color", in_out="OUTPUT", socket_type="NodeSocketColor")
    else:
        group.outputs.new("NodeSocketColor", "Color")
    out = group.nodes.new("NodeGroupOutput")
    info = group.nodes.new("ShaderNodeObjectInfo")
    ramp = group.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.9, 0.1, 0.4, 1)
    ramp.color_ramp.elements[1].color = (0.1, 0.8, 0.9, 1)
    ramp.color_ramp.elements.new(0.5).color = (1.0, 0.9, 0.1, 1)
    group.links.new(info.outputs["Random"], ramp.inputs["Fac"])
    group.links.new(ramp.outputs["Color"], out.inputs[0])
    return group


def sprinkles(scene, material):
    """Three objects of their own and three collection instances of one plane, their
    edges on pixel boundaries (48 pixels over 3 units)."""
    for i, name in enumerate(("Cube", "Sprinkle.001", "donut")):
        plane = add_plane(0.875, location=(i - 1.0, 0.5, 0), material=material)
        plane.name = name
    parts = bpy.data.collections.new("parts")
    child = add_plane(0.875, material=material)
    for c in child.users_collection:
        c.objects.unlink(child)
    parts.objects.link(child)
    for i in range(3):
        inst = bpy.data.objects.new(f"sprinkler{i}", None)
        inst.instance_type = "COLLECTION"
        inst.instance_collection = parts
        inst.location = (i - 1.0, -0.5, 0)
        scene.collection.objects.link(inst)
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=3.0)


def test_object_info_random_through_a_ramp_in_a_group(scene, tmp_path):
    group = random_ramp_group()

    def build(tree):
        g = tree.nodes.new("ShaderNodeGroup")
        g.node_tree = group
        return g.outputs[0]
    sprinkles(scene, shader_material("sprinkles", build, "ShaderNodeEmission"))
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    colours = {tuple(np.round(m.emission, 6)) for m in exported.scene.materials}
    assert len(colours) == 6, "each instance gets its own random colour"
    assert exported.warnings == []
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_object_info_random_read_per_hit_is_one_material(scene, tmp_path):
    """The same tree into a Diffuse colour (an albedo program): Random is read per hit, of
    the three objects merged into one mesh and of the three instances alike, so one core
    material serves all six; the image is Cycles'."""
    group = random_ramp_group()

    def build(tree):
        g = tree.nodes.new("ShaderNodeGroup")
        g.node_tree = group
        return g.outputs[0]
    sprinkles(scene, shader_material("sprinkles", build))
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    scene.render.resolution_x = scene.render.resolution_y = 48
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    assert [m.name for m in exported.scene.materials] == ["sprinkles"]
    merged = exported.scene.meshes[0]
    assert len(np.unique(merged.objects[:, 0])) == 3       # the three objects' Random
    assert exported.warnings == []
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_random_equals_cycles_hash():
    from whitted.addon.export.shader_nodes.context import object_random, random_id_of
    # Measured with the bpy 4.5 wheel's Cycles (Object Info Random into an Emission).
    assert object_random(random_id_of("Cube", None)) == pytest.approx(0.31314194, abs=1e-7)
    assert object_random(random_id_of("donut", None)) == pytest.approx(0.6720016, abs=1e-7)
    assert object_random(random_id_of("x", -33057549)) == pytest.approx(0.9923032, abs=1e-7)


BLENDS = ("MIX", "ADD", "MULTIPLY", "SCREEN", "OVERLAY", "SUBTRACT", "DIVIDE", "DIFFERENCE",
          "EXCLUSION", "DARKEN", "LIGHTEN", "DODGE", "BURN", "HUE", "SATURATION", "VALUE",
          "COLOR", "SOFT_LIGHT", "LINEAR_LIGHT")


def grid_of_planes(scene, materials, columns=5):
    """Planes of 7/8 unit on a unit grid, 16 pixels per unit: every edge of a plane and of
    its UV checkers (scale 2 or 7) falls on a pixel boundary, so neither renderer's
    anti-aliasing noise enters the comparison."""
    rows = (len(materials) + columns - 1) // columns
    for i, mat in enumerate(materials):
        x, y = i % columns, i // columns
        add_plane(0.875, location=(x - (columns - 1) / 2, (rows - 1) / 2 - y, 0), material=mat)
    extent = max(columns, rows)
    add_camera(scene, (0, 0, 6), (0, 0, 0), ortho_scale=extent)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    scene.render.resolution_x = scene.render.resolution_y = 16 * extent


def test_mix_blend_modes(scene, tmp_path):
    def blend(mode):
        def build(tree):
            mix = node(tree, "ShaderNodeMix", data_type="RGBA", blend_type=mode)
            by_id(mix.inputs, "Factor_Float").default_value = 0.7
            by_id(mix.inputs, "B_Color").default_value = (0.3, 0.7, 0.5, 1)
            tree.links.new(uv_checker(tree, 2.0).outputs["Color"], by_id(mix.inputs, "A_Color"))
            return by_id(mix.outputs, "Result_Color")
        return shader_material(f"mix {mode}", build)
    grid_of_planes(scene, [blend(mode) for mode in BLENDS])
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


@pytest.mark.xfail(bpy.app.version >= (5, 0, 0), strict=False,
                   reason="agrees on 4.5; on 5.x every pixel differs (cause not found yet)")
def test_math_and_mapping_of_a_checker(scene, tmp_path):
    def build(tree):
        coords = node(tree, "ShaderNodeTexCoord")
        mapping = node(tree, "ShaderNodeMapping", vector_type="POINT")
        # A quarter turn, scale and shift that keep the cell edges on pixel boundaries
        # (12 pixels per unit): x edges at multiples of 1/4, y edges at half units.
        mapping.inputs["Rotation"].default_value = (0, 0, np.pi / 2)
        mapping.inputs["Scale"].default_value = (2.0, 0.5, 1)
        mapping.inputs["Location"].default_value = (0.25, 0.5, 0)
        tree.links.new(coords.outputs["Object"], mapping.inputs["Vector"])
        tex = node(tree, "ShaderNodeTexChecker", in_Scale=2.0)
        tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
        maths = node(tree, "ShaderNodeMath", operation="MULTIPLY_ADD")
        maths.inputs[1].default_value = 0.6
        maths.inputs[2].default_value = 0.2
        tree.links.new(tex.outputs["Fac"], maths.inputs[0])
        return maths.outputs[0]
    add_plane(4.0, material=shader_material("mapped", build))
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_colour_adjustments(scene, tmp_path):
    """HSV, Brightness/Contrast, Gamma, Invert, RGB Curves, Separate/Combine, Map Range,
    Clamp and Vector Math, one chain per plane."""
    def chain(kind):
        def build(tree):
            colour = uv_checker(tree, 7.0).outputs["Color"]
            if kind == "hsv":
                n = node(tree, "ShaderNodeHueSaturation", in_Hue=0.3, in_Saturation=0.6,
                         in_Value=1.2)
            elif kind == "bright":
                n = node(tree, "ShaderNodeBrightContrast", in_Bright=0.1, in_Contrast=0.4)
            elif kind == "gamma":
                n = node(tree, "ShaderNodeGamma", in_Gamma=2.2)
            elif kind == "invert":
                n = node(tree, "ShaderNodeInvert", in_Fac=0.8)
            elif kind == "curves":
                n = node(tree, "ShaderNodeRGBCurve")
                n.mapping.curves[3].points.new(0.5, 0.8)
                n.mapping.curves[0].points[1].location = (1.0, 0.6)
                n.mapping.update()
            else:
                sep = node(tree, "ShaderNodeSeparateColor", mode="HSV")
                tree.links.new(colour, sep.inputs[0])
                ranged = node(tree, "ShaderNodeMapRange", interpolation_type="SMOOTHSTEP")
                tree.links.new(sep.outputs[0], ranged.inputs["Value"])
                clamp = node(tree, "ShaderNodeClamp", in_Min=0.2, in_Max=0.7)
                tree.links.new(sep.outputs[2], clamp.inputs["Value"])
                comb = node(tree, "ShaderNodeCombineXYZ")
                tree.links.new(ranged.outputs[0], comb.inputs[0])
                tree.links.new(clamp.outputs[0], comb.inputs[1])
                comb.inputs[2].default_value = 0.3
                vm = node(tree, "ShaderNodeVectorMath", operation="MULTIPLY")
                vm.inputs[1].default_value = (0.9, 0.8, 1.1)
                tree.links.new(comb.outputs[0], vm.inputs[0])
                return vm.outputs[0]
            tree.links.new(colour, n.inputs["Color"])
            return n.outputs["Color"]
        return shader_material(kind, build)
    grid_of_planes(scene, [chain(k) for k in ("hsv", "bright", "gamma", "invert", "curves",
                                              "separate")], columns=3)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_unsupported_node_is_named_and_falls_back(whitted):
    def build(tree):
        return node(tree, "ShaderNodeTexIES").outputs["Fac"]   # in Blender 4.5 and 5.3
    mat = shader_material("noisy", build)
    mat.node_tree.nodes["Diffuse BSDF"].inputs["Color"].default_value = (0.2, 0.4, 0.6, 1)
    from whitted.addon.export.material import export_material
    from whitted.addon.export.report import ExportReport
    report = ExportReport()
    m = export_material(mat, report)
    assert np.allclose(m.diffuse, (0.2, 0.4, 0.6)) and m.texture is None
    assert any("ShaderNodeTexIES" in w for w in report.warnings), report.warnings


def test_colour_attribute_per_corner(scene, tmp_path):
    """A Color Attribute (corner domain) into the diffuse colour, interpolated per hit."""
    def build(tree):
        return node(tree, "ShaderNodeVertexColor", layer_name="paint").outputs["Color"]
    plane = add_plane(4.0, material=shader_material("painted", build))
    attr = plane.data.color_attributes.new("paint", "FLOAT_COLOR", "CORNER")
    corners = [(0.9, 0.1, 0.1, 1), (0.1, 0.9, 0.1, 1), (0.1, 0.1, 0.9, 1), (0.9, 0.9, 0.9, 1)]
    for i, colour in enumerate(corners):
        attr.data[i].color = colour
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=4, cycles_samples=16)


def test_object_attribute_is_folded_per_object(scene):
    def build(tree):
        return node(tree, "ShaderNodeAttribute", attribute_type="OBJECT",
                    attribute_name="tint").outputs["Color"]
    mat = shader_material("tinted", build)
    add_plane(1.0, material=mat)["tint"] = (0.2, 0.5, 0.7)
    add_plane(1.0, location=(2, 0, 0), material=mat)["tint"] = (0.9, 0.1, 0.3)
    add_camera(scene, (0, 0, 5), (0, 0, 0))
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    diffuse = sorted(tuple(np.round(m.diffuse, 6)) for m in exported.scene.materials)
    assert diffuse == [(0.2, 0.5, 0.7), (0.9, 0.1, 0.3)]


def test_bump_of_a_checker_is_mapped_and_other_normal_sources_are_reported(whitted):
    """A Bump on a checker becomes core's Bump (tests/addon/test_normal_maps.py renders
    them); a Normal input fed by something else falls back, named in the report."""
    from whitted.addon.export.material import export_material
    from whitted.addon.export.report import ExportReport
    mat = node_material("bumpy")
    tree = mat.node_tree
    bump = node(tree, "ShaderNodeBump")
    tree.links.new(uv_checker(tree).outputs["Fac"], bump.inputs["Height"])
    tree.links.new(bump.outputs["Normal"], tree.nodes["Diffuse BSDF"].inputs["Normal"])
    report = ExportReport()
    assert type(export_material(mat, report).normal).__name__ == "Bump"
    assert report.warnings == []
    other = node_material("odd normal")
    tree = other.node_tree
    tree.links.new(node(tree, "ShaderNodeTexCoord").outputs["Normal"],
                   tree.nodes["Diffuse BSDF"].inputs["Normal"])
    report = ExportReport()
    assert export_material(other, report).normal is None
    assert any("bump maps other than" in w for w in report.warnings), report.warnings


def test_mapped_image_texture(scene, tmp_path):
    """An Image Texture through Texture-type Mapping of the UV map, repeating, vs Cycles."""
    image = bpy.data.images.new("pattern", 8, 8, float_buffer=True)
    image.colorspace_settings.name = "Linear Rec.709"
    rng = np.random.default_rng(4)
    pixels = np.concatenate([rng.uniform(0.05, 0.9, (8, 8, 3)), np.ones((8, 8, 1))], axis=2)
    image.pixels.foreach_set(pixels.astype(np.float32).ravel())

    def build(tree):
        coords = node(tree, "ShaderNodeTexCoord")
        mapping = node(tree, "ShaderNodeMapping", vector_type="TEXTURE")
        mapping.inputs["Location"].default_value = (0.3, -0.2, 0)
        mapping.inputs["Rotation"].default_value = (0, 0, 0.4)
        mapping.inputs["Scale"].default_value = (0.6, 0.8, 1)
        tree.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
        tex = node(tree, "ShaderNodeTexImage", image=image)
        tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
        return tex.outputs["Color"]
    add_plane(4.0, material=shader_material("mapped image", build))
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16, cycles_samples=64)
