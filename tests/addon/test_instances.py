"""Instances stay instances through the exporter (addon/export/instances.py): a collection-
instance scene and a particle-hair-instance scene export one mesh for the instanced
object, and render the same image as the same scene with its instances made real
(duplicates_make_real, then each copy given its own mesh data, so that it is exported as
world-space triangles, the way every instance was before)."""
import math

import numpy as np
import pytest

from blender_helpers import add_camera, add_light, add_plane, add_sphere, bpy, node_material, \
    render_pixels


def exported():
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


@pytest.fixture
def small(scene):
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    add_camera(scene, (0, -7, 4), (0, 0, 0.3))
    add_light(scene, "POINT", location=(2, -3, 5), energy=1500.0)
    add_plane(12.0, material=node_material("floor", Color=(0.6, 0.6, 0.6, 1)))
    return scene


def make_real(sc, instancers) -> list:
    """The instancers' instances as real objects, each with a mesh of its own."""
    bpy.ops.object.select_all(action="DESELECT")
    for obj in instancers:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = instancers[0]
    before = set(bpy.data.objects)
    bpy.ops.object.duplicates_make_real()
    made = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    for obj in made:
        obj.data = obj.data.copy()
    return made


def assert_same_image(instanced, real):
    diff = np.abs(instanced - real)
    assert diff.max() < 2e-3, diff.max()
    assert instanced[..., :3].max() > 0.05


def test_collection_instances_render_as_real_copies(small, tmp_path):
    coll = bpy.data.collections.new("parts")
    ball = add_sphere((0, 0, 0), 0.5, material=node_material("red", Color=(0.8, 0.2, 0.1, 1)),
                      segments=24, rings=12)
    for c in ball.users_collection:
        c.objects.unlink(ball)
    coll.objects.link(ball)
    empties = []
    for i, (loc, scale) in enumerate([((-2, 0, 0.6), (1, 1, 1)), ((0, 0.5, 0.5), (1.5, 0.7, 1)),
                                      ((2, 0, 0.7), (-1, 1, 1.2)), ((0, 2, 0.6), (1, 1, 1))]):
        inst = bpy.data.objects.new(f"inst{i}", None)
        inst.instance_type = "COLLECTION"
        inst.instance_collection = coll
        inst.location, inst.scale = loc, scale
        inst.rotation_euler = (0.3 * i, 0.2, 0.5 * i)
        small.collection.objects.link(inst)
        empties.append(inst)
    result = exported()
    assert result.instances == 4
    assert [len(m.triangles) for m in result.scene.meshes] == [2, len(result.scene.meshes[1]
                                                                      .triangles)]
    instanced = render_pixels(small, tmp_path, "instanced")
    make_real(small, empties)
    for inst in empties:
        inst.instance_type = "NONE"
    real_export = exported()
    assert real_export.instances == 0 and real_export.triangles == result.triangles
    assert_same_image(instanced, render_pixels(small, tmp_path, "real"))


def test_particle_hair_instances_render_as_real_copies(small, tmp_path):
    bpy.ops.mesh.primitive_cone_add(radius1=0.15, depth=0.4, location=(0, 0, -5))
    cone = bpy.context.object
    cone.data.materials.append(node_material("green", Color=(0.1, 0.7, 0.2, 1)))
    # below the floor, out of sight: the cone itself is one more use of its mesh
    emitter = add_plane(3.0)
    emitter.modifiers.new("hair", "PARTICLE_SYSTEM")
    settings = emitter.particle_systems[0].settings
    settings.type, settings.count, settings.hair_length = "HAIR", 40, 0.4
    settings.render_type, settings.instance_object = "OBJECT", cone
    settings.use_rotation_instance = True
    result = exported()
    assert result.instances == 41
    # the floor and the emitter merged into one mesh, the cone once
    assert len(result.scene.meshes) == 2
    assert result.scene.triangle_count == 2 + 2 + len(result.scene.meshes[1].triangles)
    instanced = render_pixels(small, tmp_path, "instanced")
    make_real(small, [emitter])
    settings.render_type = "NONE"
    real_export = exported()
    assert real_export.instances == 0 and real_export.triangles == result.triangles
    assert_same_image(instanced, render_pixels(small, tmp_path, "real"))


def test_instance_values_and_materials_are_kept(small):
    """Each instance keeps its Object Info Random; a tree that reads it gives instances
    materials of their own, over the one mesh."""
    coll = bpy.data.collections.new("parts")
    mat = bpy.data.materials.new("by random")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    info = nodes.new("ShaderNodeObjectInfo")
    links.new(info.outputs["Random"], nodes["Principled BSDF"].inputs["Base Color"])
    ball = add_sphere((0, 0, 0), 0.5, material=mat, segments=12, rings=6)
    for c in ball.users_collection:
        c.objects.unlink(ball)
    coll.objects.link(ball)
    for i in range(3):
        inst = bpy.data.objects.new(f"inst{i}", None)
        inst.instance_type, inst.instance_collection = "COLLECTION", coll
        inst.location = (2 * i - 2, 0, 0.5)
        small.collection.objects.link(inst)
    result = exported()
    cols = result.scene.instances.columns
    assert len(cols) == 3 and len(set(cols.mesh.tolist())) == 1
    assert len(set(np.round(cols.random, 6).tolist())) == 3
    assert all(0 <= r <= 1 for r in cols.random) and not math.isnan(cols.random.sum())
    tables = {tuple(cols.materials_of(k) if cols.materials_of(k) is not None else ())
              for k in range(3)}
    assert len(tables) == 3         # three different materials, one per instance
