"""Whitted and Cycles (restricted to the Whitted domain) agree where both model the light."""
import math

import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere, assert_agrees_with_cycles,
                      bpy, node_material)


def diffuse_plane(sc):
    add_plane(4.0, material=node_material("grey", Color=(0.8, 0.8, 0.8, 1.0)))
    add_camera(sc, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)


def test_point_light_on_a_diffuse_plane(scene, tmp_path):
    diffuse_plane(scene)
    add_light(scene, "POINT", (0.5, 0.3, 1.5), 300.0, shadow_soft_size=0.0)
    assert_agrees_with_cycles(scene, tmp_path, cycles_samples=64)


def test_sun_on_a_diffuse_plane(scene, tmp_path):
    diffuse_plane(scene)
    add_light(scene, "SUN", (0, 0, 3), 2.0, target=(1, 0.5, 0), angle=0.0)
    assert_agrees_with_cycles(scene, tmp_path, cycles_samples=16)


def test_spot_light_on_a_diffuse_plane(scene, tmp_path):
    diffuse_plane(scene)
    add_light(scene, "SPOT", (0.2, 0, 2.0), 500.0, target=(0.2, 0, 0),
              spot_size=math.radians(60), spot_blend=0.6, shadow_soft_size=0.0)
    assert_agrees_with_cycles(scene, tmp_path, cycles_samples=64)


@pytest.mark.parametrize("shape", ["SQUARE", "RECTANGLE", "DISK"])
def test_area_light_on_a_diffuse_plane(scene, tmp_path, shape):
    diffuse_plane(scene)
    add_light(scene, "AREA", (0, 0, 1.2), 200.0, target=(0.3, 0, 0), shape=shape, size=1.0,
              size_y=0.5)
    scene.whitted.area_samples = 64
    assert_agrees_with_cycles(scene, tmp_path, cycles_samples=1024)


def spheres_over_floor(sc, material):
    add_plane(12.0, material=node_material("floor", Color=(0.7, 0.7, 0.7, 1.0)))
    add_sphere((0, 0, 1.0), 1.0, material)
    add_light(sc, "POINT", (2.5, -3, 5), 1500.0, shadow_soft_size=0.0)
    add_camera(sc, (0, -6, 2.5), (0, 0, 0.9), lens=45)


def test_mirror_sphere_over_a_diffuse_floor(scene, tmp_path):
    mirror = node_material("mirror", "ShaderNodeBsdfGlossy", Color=(0.9, 0.9, 0.9, 1.0),
                           Roughness=0.0)
    spheres_over_floor(scene, mirror)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=64, cycles_samples=2048)


def test_glass_sphere_over_a_diffuse_floor(scene, tmp_path):
    glass = node_material("glass", "ShaderNodeBsdfGlass", Color=(1, 1, 1, 1), Roughness=0.0,
                          IOR=1.5)
    spheres_over_floor(scene, glass)
    # Cycles without caustics (the Whitted domain) lets no light through glass to the
    # floor: Whitted's opaque glass shadows are that same transport (the default,
    # filtered, is the one closer to Cycles with caustics: tests/addon/test_surfaces_cycles.py).
    scene.whitted.transmissive_shadows = "OPAQUE"
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=64, cycles_samples=2048)


def test_checker_textured_plane(scene, tmp_path):
    mat = node_material("checker", Color=(0.8, 0.8, 0.8, 1.0))
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexChecker")
    tex.inputs["Scale"].default_value = 4.0
    tex.inputs["Color1"].default_value = (0.9, 0.2, 0.1, 1)
    tex.inputs["Color2"].default_value = (0.1, 0.3, 0.8, 1)
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["UV"], tex.inputs["Vector"])
    tree.links.new(tex.outputs["Color"], tree.nodes["Diffuse BSDF"].inputs["Color"])
    add_plane(4.0, material=mat)
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    assert_agrees_with_cycles(scene, tmp_path, cycles_samples=64)


def test_instanced_collection(scene, tmp_path):
    coll = bpy.data.collections.new("parts")
    bpy.ops.mesh.primitive_cube_add(size=0.6)
    cube = bpy.context.object
    cube.data.materials.append(node_material("red", Color=(0.8, 0.2, 0.2, 1.0)))
    for c in cube.users_collection:
        c.objects.unlink(cube)
    coll.objects.link(cube)
    for i, x in enumerate((-1.2, 0.0, 1.2)):
        inst = bpy.data.objects.new(f"inst{i}", None)
        inst.instance_type = "COLLECTION"
        inst.instance_collection = coll
        inst.location = (x, 0, 0.3)
        inst.rotation_euler = (0, 0, 0.4 * i)
        scene.collection.objects.link(inst)
    add_plane(6.0, material=node_material("floor", Color=(0.6, 0.6, 0.6, 1.0)))
    add_light(scene, "SUN", (0, 0, 3), 2.5, target=(0.4, 0.6, 0), angle=0.0)
    add_camera(scene, (0, -4, 3), (0, 0, 0.2), lens=35)
    assert_agrees_with_cycles(scene, tmp_path, whitted_samples=64, cycles_samples=2048)
