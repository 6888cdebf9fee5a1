"""Volumes from Blender: Volume Absorption, Volume Scatter, Principled Volume, Emission in
the Volume socket and the World's volume as core media (addon/export/volume.py); what
cannot be mapped is named in the report; and Whitted against Cycles (restricted to the
Whitted domain, tests/support/cycles_domain.py) on an absorbing glass and a fog lit by a
spot."""
import math

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere,
                             assert_agrees_with_cycles, bpy, node_material)


def export(mat):
    from whitted.addon.export.material import export_material
    from whitted.addon.export.report import ExportReport
    report = ExportReport()
    return export_material(mat, report), report.warnings


def with_volume(mat, kind, **inputs):
    """`kind` on the material's (or world's) output Volume socket, with `inputs` set."""
    tree = mat.node_tree
    out = next(n for n in tree.nodes if n.bl_idname in ("ShaderNodeOutputMaterial",
                                                         "ShaderNodeOutputWorld"))
    node = tree.nodes.new(kind)
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    tree.links.new(node.outputs[0], out.inputs["Volume"])
    return node


def glass(name="glass"):
    return node_material(name, "ShaderNodeBsdfGlass", Color=(1, 1, 1, 1), Roughness=0.0,
                         IOR=1.5)


def test_volume_absorption_in_glass_is_density_times_one_minus_colour(whitted):
    mat = glass()
    with_volume(mat, "ShaderNodeVolumeAbsorption", Color=(0.2, 0.5, 0.8, 1), Density=2.0)
    m, warnings = export(mat)
    assert m.volume.absorption == pytest.approx([1.6, 1.0, 0.4])
    assert np.all(m.volume.scattering == 0) and warnings == []


def test_principled_volume_as_cycles_computes_it(whitted):
    mat = glass()
    with_volume(mat, "ShaderNodeVolumePrincipled", Color=(0.6, 0.5, 0.2, 1), Density=0.5,
                Anisotropy=0.4, **{"Absorption Color": (0.25, 0.0, 1.0, 1),
                                   "Emission Strength": 3.0,
                                   "Emission Color": (1.0, 0.5, 0.0, 1)})
    m, warnings = export(mat)
    v = m.volume
    assert v.scattering == pytest.approx(0.5 * np.array([0.6, 0.5, 0.2]))
    # σa = density · (1 − colour) · (1 − √absorption colour)
    assert v.absorption == pytest.approx(0.5 * np.array([0.4 * 0.5, 0.5 * 1.0, 0.8 * 0.0]))
    assert v.emission == pytest.approx([3.0, 1.5, 0.0])
    assert v.anisotropy == pytest.approx(0.4) and warnings == []


def test_emission_plus_absorption_adds_up(whitted):
    mat = glass()
    tree = mat.node_tree
    add = tree.nodes.new("ShaderNodeAddShader")
    absorb = tree.nodes.new("ShaderNodeVolumeAbsorption")
    absorb.inputs["Density"].default_value = 1.0
    absorb.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1)
    glow = tree.nodes.new("ShaderNodeEmission")
    glow.inputs["Strength"].default_value = 2.0
    glow.inputs["Color"].default_value = (1.0, 0.2, 0.1, 1)
    tree.links.new(absorb.outputs[0], add.inputs[0])
    tree.links.new(glow.outputs[0], add.inputs[1])
    tree.links.new(add.outputs[0], tree.nodes["Material Output"].inputs["Volume"])
    m, warnings = export(mat)
    assert m.volume.absorption == pytest.approx([0.5] * 3)
    assert m.volume.emission == pytest.approx([2.0, 0.4, 0.2]) and warnings == []


def test_a_textured_density_is_named_and_its_unlinked_value_used(whitted):
    mat = glass("smoky")
    node = with_volume(mat, "ShaderNodeVolumeScatter", Density=0.3)
    noise = mat.node_tree.nodes.new("ShaderNodeTexNoise")
    mat.node_tree.links.new(noise.outputs["Fac"], node.inputs["Density"])
    m, warnings = export(mat)
    assert m.volume.scattering == pytest.approx(0.3 * 0.8 * np.ones(3))
    assert len(warnings) == 1 and "heterogeneous medium" in warnings[0]
    assert warnings[0].startswith("material 'smoky': 'Volume Scatter': its Density")


def test_blackbody_emission_is_named(whitted):
    mat = glass("fire")
    with_volume(mat, "ShaderNodeVolumePrincipled", **{"Blackbody Intensity": 1.0})
    _, warnings = export(mat)
    assert len(warnings) == 1 and "blackbody emission" in warnings[0]


def test_a_volume_object_is_named(scene):
    from whitted.addon.export import export_scene
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    add_light(scene, "SUN", (0, 0, 5), 3.0)
    obj = bpy.data.objects.new("smoke", bpy.data.volumes.new("smoke"))
    scene.collection.objects.link(obj)
    warnings = export_scene(bpy.context.evaluated_depsgraph_get()).warnings
    assert [w for w in warnings if w.startswith("object 'smoke'")] == [
        "object 'smoke': volume objects (OpenVDB grids, heterogeneous density) are not "
        "simulated; not rendered"]


# -- against Cycles -------------------------------------------------------------------------
def absorbing_glass(sc):
    """A glass ball of amber absorption over a floor, a point light; opaque glass shadows
    (Cycles without caustics lets no light through glass to the floor)."""
    mat = glass("amber")
    with_volume(mat, "ShaderNodeVolumeAbsorption", Color=(0.9, 0.5, 0.1, 1), Density=1.5)
    add_plane(12.0, material=node_material("floor", Color=(0.7, 0.7, 0.7, 1.0)))
    add_sphere((0, 0, 1.0), 1.0, mat)
    add_light(sc, "POINT", (2.5, -3, 5), 1500.0, shadow_soft_size=0.0)
    add_camera(sc, (0, -6, 2.5), (0, 0, 0.9), lens=45)
    sc.whitted.transmissive_shadows = "OPAQUE"


def test_absorbing_glass_agrees_with_cycles(scene, tmp_path):
    absorbing_glass(scene)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=64, cycles_samples=2048)


def fog_with_a_spot(sc, density=0.15):
    """World fog (Volume Scatter) over a large floor that every camera ray hits, lit by a
    spot from above: the beam and its pool on the floor."""
    world = bpy.data.worlds.new("fog")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    with_volume(world, "ShaderNodeVolumeScatter", Density=density,
                Color=(1.0, 1.0, 1.0, 1.0), Anisotropy=0.3)
    sc.world = world
    add_plane(60.0, material=node_material("floor", Color=(0.6, 0.6, 0.6, 1.0)))
    add_light(sc, "SPOT", (0, 0, 4), 3000.0, target=(0, 0, 0), spot_size=math.radians(40),
              spot_blend=0.3, shadow_soft_size=0.0)
    add_camera(sc, (0, -7, 2.2), (0, 0, 1.2), lens=32)


def test_fog_lit_by_a_spot_agrees_with_cycles(scene, tmp_path):
    fog_with_a_spot(scene)
    scene.whitted.volume_steps = 16
    # Cycles' own noise at 1024 samples bounds what a test can ask here: measured mean
    # 1.019× Cycles and 1.5 % of pixels off by more than 0.016 (docs/blender-mapping.md);
    # at 96×72 and 2048 Cycles samples 0.995× and 1.2 %.
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16, cycles_samples=1024,
                              mean_tol=0.03, pixel_tol=0.03)


def test_a_scattering_cube_under_a_sun_agrees_with_cycles(scene, tmp_path):
    """A Volume-only cube (Principled Volume) on a floor: the medium bounded by a mesh,
    its shadow rays leaving through the cube's faces, and its shadow on the floor."""
    add_plane(60.0, material=node_material("floor", Color=(0.7, 0.7, 0.7, 1)))
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0, 0, 1.0))
    fog = bpy.data.materials.new("fog")
    node = with_volume_only(fog)
    node.inputs["Density"].default_value = 1.5
    node.inputs["Color"].default_value = (0.9, 0.6, 0.3, 1)
    bpy.context.object.data.materials.append(fog)
    add_light(scene, "SUN", (0, 0, 3), 3.0, target=(0.5, 0.3, 0), angle=0.0)
    add_camera(scene, (0, -3, 2.5), (0, 0, 0.8), lens=35)
    scene.whitted.volume_steps = 16
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16, cycles_samples=1024,
                              mean_tol=0.02, pixel_tol=0.02)


def with_volume_only(mat):
    from blender_helpers import volume_only
    return volume_only(mat)
