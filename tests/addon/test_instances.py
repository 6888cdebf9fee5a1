"""Instances stay instances through the exporter (addon/export/instances.py): a collection-
instance scene and a particle-hair-instance scene export one mesh for the instanced
object, and render the same image as the same scene with its instances made real
(duplicates_make_real, then each copy given its own mesh data, so that it is exported as
world-space triangles, the way every instance was before)."""
import math

import numpy as np
import pytest

from blender_helpers import add_camera, add_light, add_plane, add_sphere, \
    assert_agrees_with_cycles, bpy, node_material, render_pixels, to_display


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


def random_material(name, socket="Color", shader="ShaderNodeBsdfDiffuse"):
    """A `shader` whose colour `socket` is Object Info Random through a three-colour ramp
    (a float socket: Random itself)."""
    mat = node_material(name, shader)
    tree = mat.node_tree
    info, ramp = tree.nodes.new("ShaderNodeObjectInfo"), tree.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.9, 0.1, 0.4, 1)
    ramp.color_ramp.elements[1].color = (0.1, 0.8, 0.9, 1)
    ramp.color_ramp.elements.new(0.5).color = (1.0, 0.9, 0.1, 1)
    tree.links.new(info.outputs["Random"], ramp.inputs["Fac"])
    bsdf = next(n for n in tree.nodes if n.bl_idname == shader)
    target = bsdf.inputs[socket]
    tree.links.new(ramp.outputs["Color"] if target.type == "RGBA" else info.outputs["Random"],
                   target)
    return mat


def balls(sc, mat, count):
    coll = bpy.data.collections.new("parts")
    ball = add_sphere((0, 0, 0), 0.5, material=mat, segments=12, rings=6)
    for c in ball.users_collection:
        c.objects.unlink(ball)
    coll.objects.link(ball)
    for i in range(count):
        inst = bpy.data.objects.new(f"inst{i}", None)
        inst.instance_type, inst.instance_collection = "COLLECTION", coll
        inst.location = (2 * (i % 3) - 2, 2 * (i // 3), 0.5)
        sc.collection.objects.link(inst)


def test_instance_values_are_kept_and_share_one_material(small):
    """Each instance keeps its Object Info Random; a colour that reads it is read per hit,
    so every instance shares one material over the one mesh."""
    balls(small, random_material("by random"), 3)
    result = exported()
    cols = result.scene.instances.columns
    assert len(cols) == 3 and len(set(cols.mesh.tolist())) == 1
    assert len(set(np.round(cols.random, 6).tolist())) == 3
    assert all(0 <= r <= 1 for r in cols.random) and not math.isnan(cols.random.sum())
    assert all(cols.materials_of(k) is None for k in range(3))     # no overrides
    names = [m.name for m in result.scene.materials]
    assert names.count("by random") == 1 and result.scene.materials[1].texture.reads_object
    assert result.warnings == []


def test_a_folded_object_value_still_gives_a_material_per_instance(small):
    """Random into a value Whitted holds constant per material (a Principled BSDF's
    Roughness) is folded per instance, as before: three materials."""
    balls(small, random_material("rough by random", "Roughness", "ShaderNodeBsdfPrincipled"),
          3)
    cols = exported().scene.instances.columns
    tables = {tuple(cols.materials_of(k) if cols.materials_of(k) is not None else ())
              for k in range(3)}
    assert len(tables) == 3


@pytest.mark.parametrize("count", [40, 400])
def test_particles_coloured_by_random_are_one_material_and_match_cycles(count, scene,
                                                                       tmp_path):
    """Hair particles of a cube, coloured by Object Info Random: one core material however
    many particles, and (at 40) the image Cycles makes of the same scene."""
    scene.render.resolution_x = scene.render.resolution_y = 64
    add_camera(scene, (0, 0, 6), (0, 0, 0), ortho_scale=3.2)
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    bpy.ops.mesh.primitive_cube_add(size=0.16, location=(0, 0, -5))
    cube = bpy.context.object
    cube.data.materials.append(random_material("grass"))
    emitter = add_plane(3.0, material=node_material("soil", Color=(0.3, 0.3, 0.3, 1)))
    emitter.modifiers.new("hair", "PARTICLE_SYSTEM")
    settings = emitter.particle_systems[0].settings
    settings.type, settings.count, settings.hair_length = "HAIR", count, 0.16
    settings.render_type, settings.instance_object = "OBJECT", cube
    settings.particle_size = 3.0                  # cubes about 10 pixels wide
    result = exported()
    assert result.instances == count + 1          # the cube itself is one more use
    assert [m.name for m in result.scene.materials].count("grass") == 1
    assert len(result.scene.materials) == 2
    if count == 40:
        ours, theirs = assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16,
                                                 cycles_samples=64, pixel_tol=None)
        # The cubes' tops, one colour each (the ramp's), in both images alike: pixels far
        # from the soil's grey, and the worst of them as Cycles' within its noise.
        grey = np.abs(ours[..., :3] - ours[..., :3].mean(axis=2, keepdims=True)).max(axis=2)
        coloured = grey > 0.05
        assert coloured.sum() > 100, coloured.sum()
        assert len(np.unique(np.round(ours[coloured][:, :3], 2), axis=0)) > 20
        off = np.abs(to_display(ours) - to_display(theirs)).max(axis=2) > 0.016
        # measured: 2.4 % of the pixels (the cubes' edges, anti-aliased by both), 180 coloured
        assert off.mean() < 0.05, off.mean()
