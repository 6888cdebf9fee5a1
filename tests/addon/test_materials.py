"""Shader nodes → Whitted coefficients, as docs/blender-mapping.md states them."""
import numpy as np
import pytest

from blender_helpers import bpy, node_material, set_use_nodes, volume_only


def export(mat):
    from whitted.addon.export.material import export_material
    from whitted.addon.export.report import ExportReport
    report = ExportReport()
    return export_material(mat, report), report.warnings


def principled(**inputs):
    return node_material("p", "ShaderNodeBsdfPrincipled", **inputs)


def test_polished_metal_is_a_mirror_of_its_colour(whitted):
    m, warnings = export(principled(**{"Base Color": (0.9, 0.6, 0.3, 1), "Metallic": 1.0,
                                       "Roughness": 0.0}))
    assert np.allclose(m.reflect, (0.9, 0.6, 0.3)) and np.allclose(m.diffuse, 0)
    assert np.allclose(m.specular, 0) and warnings == []


def test_rough_metal_is_a_rough_mirror_whose_lobe_shows_lights(whitted):
    m, warnings = export(principled(**{"Base Color": (0.9, 0.6, 0.3, 1), "Metallic": 1.0,
                                       "Roughness": 0.5}))
    assert np.allclose(m.reflect, (0.9, 0.6, 0.3)) and m.roughness == pytest.approx(0.5)
    # Lights show through the GGX lobe itself, not a Phong highlight.
    assert np.allclose(m.specular, 0) and m.has_rough_highlight and warnings == []
    # Principled's default Multiscatter GGX: Cycles' metal's mean Fresnel F0 + (1 − F0)/21.
    base = np.array([0.9, 0.6, 0.3])
    assert np.allclose(m.multiscatter, base + (1 - base) / 21)


def test_default_dielectric_is_diffuse_under_a_fresnel_layer(whitted):
    m, _ = export(principled(**{"Base Color": (0.5, 0.5, 0.5, 1), "IOR": 1.5,
                                "Roughness": 0.5}))
    f0 = 0.04   # ((1.5 - 1) / (1.5 + 1))², times 2 · the default level 0.5
    assert np.allclose(m.diffuse, 0.5 * (1 - f0)) and np.allclose(m.specular, 0)
    assert np.allclose(m.fresnel_reflect, 1) and np.allclose(m.reflect, 0)
    assert m.ior == pytest.approx(1.5) and m.roughness == pytest.approx(0.5)


def test_specular_ior_level_scales_f0_as_cycles_does(whitted):
    m, _ = export(principled(**{"IOR": 1.5, "Specular IOR Level": 1.0}))
    assert ((m.ior - 1) / (m.ior + 1)) ** 2 == pytest.approx(0.08)
    off, _ = export(principled(**{"IOR": 1.5, "Specular IOR Level": 0.0}))
    assert off.ior == pytest.approx(1.0)        # no reflection at all


def test_ior_0_is_a_white_mirror_layer_not_black(whitted):
    m, warnings = export(principled(**{"Base Color": (0.2, 0.2, 0.2, 1), "IOR": 0.0,
                                       "Roughness": 0.5}))
    assert m.ior == pytest.approx(1e-3) and np.allclose(m.fresnel_reflect, 1)
    assert np.allclose(m.diffuse, 0, atol=1e-2)     # F0 ≈ 1 leaves nothing to diffuse
    assert any("IOR 0" in w for w in warnings)


def test_ior_below_1_on_glass_warns_of_inward_normals(whitted):
    _, warnings = export(node_material("g", "ShaderNodeBsdfGlass", IOR=0.7, Roughness=0.0))
    assert any("normals may point inward" in w for w in warnings)
    _, fine = export(node_material("g2", "ShaderNodeBsdfGlass", IOR=1.45, Roughness=0.0))
    assert fine == []


def test_rough_glass_is_simulated_without_a_warning(whitted):
    glass = node_material("frosted", "ShaderNodeBsdfGlass", IOR=1.45, Roughness=0.3)
    glass.node_tree.nodes["Glass BSDF"].distribution = "GGX"
    m, warnings = export(glass)
    assert m.roughness == pytest.approx(0.3) and np.allclose(m.transmit, 1)
    assert warnings == []
    p, warnings = export(principled(**{"Transmission Weight": 1.0, "Roughness": 0.3}))
    assert p.roughness == pytest.approx(0.3) and warnings == []


def test_multiscatter_reflection_is_compensated_and_rough_refraction_is_reported(whitted):
    mat = principled(**{"Metallic": 1.0, "Roughness": 0.8})
    mat.node_tree.nodes["Principled BSDF"].distribution = "MULTI_GGX"
    m, warnings = export(mat)
    assert m.multiscatter is not None and warnings == []
    single = principled(**{"Metallic": 1.0, "Roughness": 0.8})
    single.node_tree.nodes["Principled BSDF"].distribution = "GGX"
    assert export(single)[0].multiscatter is None
    glossy = node_material("g", "ShaderNodeBsdfGlossy", Roughness=0.8)
    glossy.node_tree.nodes["Glossy BSDF"].distribution = "MULTI_GGX"
    g, warnings = export(glossy)
    assert np.allclose(g.multiscatter, 1) and warnings == []    # its colour is a weight
    glass = node_material("f", "ShaderNodeBsdfGlass", Roughness=0.8)
    glass.node_tree.nodes["Glass BSDF"].distribution = "MULTI_GGX"
    f, warnings = export(glass)
    assert f.multiscatter is None
    assert len(warnings) == 1 and "Multiscatter GGX's rough refraction" in warnings[0]


def test_a_volume_only_material_is_an_invisible_boundary_holding_its_medium(whitted):
    fog = bpy.data.materials.new("fog")
    volume_only(fog)        # Principled Volume's defaults: colour 0.5, density 1
    m, warnings = export(fog)
    assert np.allclose(m.transmit, 1) and not m.surface and np.allclose(m.diffuse, 0)
    assert np.allclose(m.volume.scattering, 0.5) and np.allclose(m.volume.absorption, 0.5)
    assert warnings == []


def test_a_volume_only_world_is_a_medium_with_a_black_background(whitted):
    from whitted.addon.export.report import ExportReport
    from whitted.addon.export.world import export_world
    world = bpy.data.worlds.new("misty")
    node = volume_only(world, "ShaderNodeOutputWorld", "ShaderNodeVolumeScatter")
    node.inputs["Density"].default_value = 0.2
    report = ExportReport()
    exported = export_world(world, report)
    assert np.allclose(exported.color, 0)
    assert np.allclose(exported.volume.scattering, 0.2 * 0.8)     # colour 0.8 by default
    assert report.warnings == []


def test_principled_glass(whitted):
    key = "Transmission Weight"
    m, _ = export(principled(**{"Base Color": (1, 1, 1, 1), key: 1.0, "Roughness": 0.0,
                                "IOR": 1.33}))
    assert np.allclose(m.transmit, 1) and m.ior == pytest.approx(1.33)
    assert np.allclose(m.diffuse, 0)


def test_alpha_becomes_ior_1_transmission(whitted):
    m, _ = export(principled(**{"Base Color": (0.8, 0.8, 0.8, 1), "Alpha": 0.25,
                                "Roughness": 0.5}))
    assert np.allclose(m.transmit, 0.75) and m.ior == pytest.approx(1.0)
    assert np.allclose(m.diffuse, 0.25 * 0.8 * 0.96)


def test_simple_bsdfs(whitted):
    glass, _ = export(node_material("g", "ShaderNodeBsdfGlass", Color=(0.9, 1, 1, 1),
                                    IOR=1.45, Roughness=0.0))
    assert np.allclose(glass.transmit, (0.9, 1, 1)) and glass.ior == pytest.approx(1.45)
    mirror, _ = export(node_material("m", "ShaderNodeBsdfGlossy", Color=(0.7, 0.7, 0.7, 1),
                                     Roughness=0.05))
    assert np.allclose(mirror.reflect, 0.7) and mirror.roughness == pytest.approx(0.05)
    lamp, _ = export(node_material("e", "ShaderNodeEmission", Color=(1, 0.5, 0, 1),
                                   Strength=4.0))
    assert np.allclose(lamp.emission, (4, 2, 0)) and np.allclose(lamp.diffuse, 0)
    clear, _ = export(node_material("t", "ShaderNodeBsdfTransparent", Color=(1, 1, 1, 1)))
    assert np.allclose(clear.transmit, 1) and clear.ior == 1.0


def test_mix_and_add_shaders_blend_linearly(whitted):
    mat = node_material("mix", "ShaderNodeMixShader", Fac=0.25)
    tree = mat.node_tree
    mix = tree.nodes["Mix Shader"]
    red = tree.nodes.new("ShaderNodeBsdfDiffuse")
    red.inputs["Color"].default_value = (1, 0, 0, 1)
    mirror = tree.nodes.new("ShaderNodeBsdfGlossy")
    mirror.inputs["Roughness"].default_value = 0.0
    mirror.inputs["Color"].default_value = (1, 1, 1, 1)
    tree.links.new(red.outputs[0], mix.inputs[1])
    tree.links.new(mirror.outputs[0], mix.inputs[2])
    m, _ = export(mat)
    assert np.allclose(m.diffuse, (0.75, 0, 0)) and np.allclose(m.reflect, 0.25)

    add = node_material("add", "ShaderNodeAddShader")
    tree = add.node_tree
    glow = tree.nodes.new("ShaderNodeEmission")
    glow.inputs["Strength"].default_value = 2.0
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(glow.outputs[0], tree.nodes["Add Shader"].inputs[0])
    tree.links.new(diffuse.outputs[0], tree.nodes["Add Shader"].inputs[1])
    m, _ = export(add)
    assert np.allclose(m.emission, 2.0) and np.allclose(m.diffuse, 0.8)


def image_material(colorspace, float_buffer=False):
    image = bpy.data.images.new("tex", 2, 2, float_buffer=float_buffer)
    image.colorspace_settings.name = colorspace      # first: changing it regenerates pixels
    # Blender rows run bottom-up: the first pixel is the bottom-left one.
    image.pixels.foreach_set(np.array([0.5, 0.5, 0.5, 1, 1, 0, 0, 1,
                                       0, 1, 0, 1, 0, 0, 1, 1], np.float32))
    mat = node_material("img", Color=(1, 1, 1, 1))
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Diffuse BSDF"].inputs["Color"])
    return mat


def test_image_texture_is_decoded_to_linear_with_row_0_at_the_top(whitted):
    m, warnings = export(image_material("sRGB"))
    px = m.texture.pixels
    assert px.shape == (2, 2, 3) and warnings == []
    assert np.allclose(px[1, 0], 0.2140, atol=2e-3)      # sRGB 0.5 (8-bit) → linear
    assert np.allclose(px[0, 0], (0, 1, 0)) and np.allclose(px[1, 1], (1, 0, 0))
    raw, _ = export(image_material("Non-Color"))
    assert np.allclose(raw.texture.pixels[1, 0], 0.5, atol=3e-3)
    hdr, _ = export(image_material("sRGB", float_buffer=True))
    assert np.allclose(hdr.texture.pixels[1, 0], 0.5)      # float buffers are linear already


def test_textured_principled_keeps_its_diffuse_share(whitted):
    mat = principled(**{"Metallic": 0.5, "Roughness": 0.5})
    tree = mat.node_tree
    tree.nodes["Principled BSDF"].distribution = "GGX"
    checker = tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Color1"].default_value = (1, 1, 1, 1)
    checker.inputs["Color2"].default_value = (0, 0, 0, 1)
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["UV"], checker.inputs["Vector"])
    tree.links.new(checker.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
    m, warnings = export(mat)
    assert warnings == []
    # Blender's colour 1 (white) is core's colour 2; both times (1 - m)(1 - F0).
    assert np.allclose(m.texture.color2, 0.5 * 0.96) and np.allclose(m.texture.color1, 0)


def test_unsupported_and_linked_inputs_are_named_once(whitted):
    toon, warnings = export(node_material("cartoon", "ShaderNodeBsdfToon"))
    assert np.allclose(toon.diffuse, 0.8)
    assert len(warnings) == 1 and "material 'cartoon'" in warnings[0]
    mat = principled()
    noise = mat.node_tree.nodes.new("ShaderNodeTexNoise")
    mat.node_tree.links.new(noise.outputs["Fac"], mat.node_tree.nodes["Principled BSDF"].inputs["Roughness"])
    _, warnings = export(mat)
    assert len(warnings) == 1 and "Roughness" in warnings[0]


def test_material_without_nodes_uses_its_viewport_colour(whitted):
    mat = bpy.data.materials.new("plain")
    mat.diffuse_color = (0.1, 0.2, 0.3, 1)
    if set_use_nodes(mat, False):
        pytest.skip("this Blender has no node-less materials")
    m, _ = export(mat)
    assert np.allclose(m.diffuse, (0.1, 0.2, 0.3))


def test_no_material_is_grey(whitted):
    m, _ = export(None)
    assert np.allclose(m.diffuse, 0.8)
