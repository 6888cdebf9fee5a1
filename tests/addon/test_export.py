"""What the exporters hand to core: geometry, instances, normals, materials, lights, camera."""
import math

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere, bpy, node_material,
                      set_use_nodes)


def exported(whitted):
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


def merged_mesh(result):
    """The one mesh the export holds, or, where a mesh is drawn through instances, all
    the instances made world-space meshes and merged (to check where they lie)."""
    if not result.scene.instances:
        assert len(result.scene.meshes) == 1
        return result.scene.meshes[0]
    from whitted.core.scene.flatten import flattened
    from whitted.core.scene.scene import Mesh
    meshes = flattened(result.scene).meshes
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    cat = lambda name: np.concatenate([getattr(m, name) for m in meshes])
    return Mesh(cat("vertices"), np.concatenate([m.triangles + o for m, o in zip(meshes, offsets)]),
                cat("materials"), cat("normals"), None, "merged")


@pytest.fixture
def framed(scene):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    return scene


def test_modifiers_are_applied(framed, whitted):
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    assert exported(whitted).triangles == 12
    mod = cube.modifiers.new("subsurf", "SUBSURF")
    mod.levels = mod.render_levels = 2
    # Each of the 6 faces becomes 4² quads of two triangles.
    assert exported(whitted).triangles == 6 * 16 * 2


def test_collection_instances_are_exported_with_their_matrices(framed, whitted):
    coll = bpy.data.collections.new("parts")
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    cube = bpy.context.object
    for c in cube.users_collection:
        c.objects.unlink(cube)
    coll.objects.link(cube)
    offsets = [(-3, 0, 0), (0, 0, 0), (3, 0, 2)]
    for i, loc in enumerate(offsets):
        inst = bpy.data.objects.new(f"inst{i}", None)
        inst.instance_type = "COLLECTION"
        inst.instance_collection = coll
        inst.location = loc
        framed.collection.objects.link(inst)
    result = exported(whitted)
    assert result.objects == 3 and result.triangles == 36
    # One cube, drawn three times (core instances), not three copies.
    assert len(result.scene.meshes) == 1 and result.instances == 3
    verts = merged_mesh(result).vertices
    for loc in offsets:
        near = np.all(np.abs(verts - np.array(loc)) <= 0.5 + 1e-6, axis=1)
        assert near.sum() == 24       # the 24 face corners of one unit cube around loc


def geometry_nodes_instancer(points_obj, instance_size=0.2):
    tree = bpy.data.node_groups.new("instancer", "GeometryNodeTree")
    if hasattr(tree, "interface"):
        tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
        tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    else:
        tree.inputs.new("NodeSocketGeometry", "Geometry")
        tree.outputs.new("NodeSocketGeometry", "Geometry")
    nodes, links = tree.nodes, tree.links
    group_in = nodes.new("NodeGroupInput")
    group_out = nodes.new("NodeGroupOutput")
    on_points = nodes.new("GeometryNodeInstanceOnPoints")
    cube = nodes.new("GeometryNodeMeshCube")
    cube.inputs["Size"].default_value = (instance_size,) * 3
    links.new(group_in.outputs[0], on_points.inputs["Points"])
    links.new(cube.outputs["Mesh"], on_points.inputs["Instance"])
    links.new(on_points.outputs["Instances"], group_out.inputs[0])
    mod = points_obj.modifiers.new("instancer", "NODES")
    mod.node_group = tree


def test_geometry_nodes_instances(framed, whitted):
    grid = add_plane(2.0)        # 4 vertices: one cube instance on each
    geometry_nodes_instancer(grid)
    result = exported(whitted)
    assert result.triangles == 4 * 12
    assert result.scene.triangle_count == 12 and result.instances == 4
    verts = merged_mesh(result).vertices
    corners = {(round(x), round(y)) for x, y in verts[:, :2] * 1.0}
    assert corners == {(-1, -1), (-1, 1), (1, -1), (1, 1)}


def test_particle_instances(framed, whitted):
    bpy.ops.mesh.primitive_cube_add(size=0.2, location=(0, 0, -5))
    cube = bpy.context.object
    emitter = add_plane(2.0)
    emitter.modifiers.new("hair", "PARTICLE_SYSTEM")
    settings = emitter.particle_systems[0].settings
    settings.type, settings.count = "HAIR", 10
    settings.render_type, settings.instance_object = "OBJECT", cube
    result = exported(whitted)
    # The emitter, the cube itself and its ten particle copies: the cube's mesh once.
    assert result.objects == 12 and result.triangles == 2 + 11 * 12
    assert result.scene.triangle_count == 2 + 12 and result.instances == 11


def test_text_and_curves_export_through_their_evaluated_mesh(framed, whitted):
    bpy.ops.object.text_add()
    bpy.ops.curve.primitive_bezier_circle_add(location=(0, 0, 2))
    bpy.context.object.data.bevel_depth = 0.1
    bpy.ops.object.metaball_add(location=(2, 0, 0))
    result = exported(whitted)
    assert result.objects == 3 and result.triangles > 50


def face_normals(mesh):
    v = mesh.vertices[mesh.triangles]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_flat_smooth_and_custom_normals(framed, whitted):
    obj = add_sphere((0, 0, 0), 1.0, segments=16, rings=8)
    smooth = merged_mesh(exported(whitted))
    corner_n = smooth.normals[smooth.triangles]
    radial = smooth.vertices[smooth.triangles]
    radial /= np.linalg.norm(radial, axis=2, keepdims=True)
    # Smooth: Blender's vertex normals, which on a UV sphere are nearly radial.
    assert np.min(np.einsum("ijk,ijk->ij", corner_n, radial)) > 0.995
    assert not np.allclose(corner_n, np.repeat(face_normals(smooth)[:, None], 3, axis=1),
                           atol=1e-3)

    for poly in obj.data.polygons:
        poly.use_smooth = False
    flat = merged_mesh(exported(whitted))
    per_face = np.repeat(face_normals(flat)[:, None, :], 3, axis=1)
    assert np.allclose(flat.normals[flat.triangles], per_face, atol=1e-5)

    for poly in obj.data.polygons:
        poly.use_smooth = True
    obj.data.normals_split_custom_set([(0.0, 0.0, 1.0)] * len(obj.data.loops))
    custom = merged_mesh(exported(whitted))
    # Blender stores custom normals compressed: equal to about 1e-4.
    assert np.allclose(custom.normals, (0, 0, 1), atol=2e-3)


def test_normals_follow_non_uniform_scale_and_rotation(framed, whitted):
    obj = add_sphere((0, 0, 0), 1.0, segments=16, rings=8)
    obj.scale = (3.0, 1.0, 1.0)
    obj.rotation_euler = (0.3, 0.0, 0.7)
    bpy.context.view_layer.update()
    mesh = merged_mesh(exported(whitted))
    # On an ellipsoid the normal is the gradient of x'ᵀ(S⁻²)x' in the object frame.
    rot = np.array(obj.matrix_world.to_quaternion().to_matrix())
    local = mesh.vertices @ rot
    grad = (local / np.array([9.0, 1.0, 1.0])) @ rot.T
    grad /= np.linalg.norm(grad, axis=1, keepdims=True)
    n = mesh.normals / np.linalg.norm(mesh.normals, axis=1, keepdims=True)
    # Blender's vertex normals of a 16×8 sphere are within a degree or so of radial.
    assert np.min(np.einsum("ij,ij->i", n, grad)) > 0.99


def test_mirrored_instance_keeps_outward_winding(framed, whitted):
    obj = add_sphere((0, 0, 0), 1.0, segments=16, rings=8)
    obj.scale = (-1.0, 1.0, 1.0)
    mesh = merged_mesh(exported(whitted))
    centres = mesh.vertices[mesh.triangles].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", face_normals(mesh), centres) > 0)


def test_material_slots_map_to_triangles(framed, whitted):
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    red = node_material("red", Color=(1, 0, 0, 1))
    blue = node_material("blue", Color=(0, 0, 1, 1))
    cube.data.materials.append(red)
    cube.data.materials.append(blue)
    for poly in cube.data.polygons:
        poly.material_index = 1 if poly.normal.z > 0.5 else 0
    result = exported(whitted)
    mesh = merged_mesh(result)
    diffuse = np.array([result.scene.materials[m].diffuse for m in mesh.materials])
    up = face_normals(mesh)[:, 2] > 0.5
    assert up.sum() == 2
    assert np.allclose(diffuse[up], (0, 0, 1)) and np.allclose(diffuse[~up], (1, 0, 0))


def test_object_without_faces_is_skipped(framed, whitted):
    mesh = bpy.data.meshes.new("points")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0)], [(0, 1)], [])
    framed.collection.objects.link(bpy.data.objects.new("points", mesh))
    add_plane(2.0)
    result = exported(whitted)
    assert result.objects == 1 and result.triangles == 2


def test_non_finite_vertex_names_the_object(framed, whitted):
    obj = add_plane(2.0)
    obj.name = "broken"
    obj.data.vertices[0].co = (math.nan, 0.0, 0.0)
    from whitted.core import SceneError
    with pytest.raises(SceneError, match="'broken'.*non-finite"):
        exported(whitted)


def test_light_units_and_switches(framed, whitted):
    point = add_light(framed, "POINT", (1, 2, 3), 800.0, shadow_soft_size=0.3)
    point.data.use_shadow = False
    if hasattr(point.data, "exposure"):
        point.data.exposure = 1.0
    add_light(framed, "SPOT", (0, 0, 4), 100.0, target=(0, 0, 0), spot_size=math.radians(40),
              spot_blend=0.25)
    area = add_light(framed, "AREA", (0, 0, 2), 50.0, target=(0, 0, 0), shape="RECTANGLE",
                     size=2.0, size_y=0.5)
    area.scale = (1.5, 2.0, 1.0)
    add_light(framed, "SUN", (0, 0, 5), 4.0, target=(1, 0, 0))
    lights = {type(l).__name__: l for l in exported(whitted).scene.lights}
    p = lights["PointLight"]
    assert np.allclose(p.position, (1, 2, 3)) and p.radius == pytest.approx(0.3)
    assert p.cast_shadow is False
    expected = 1600.0 if hasattr(point.data, "exposure") else 800.0
    assert p.power == pytest.approx(expected)
    s = lights["SpotLight"]
    assert s.spot_size == pytest.approx(math.radians(40)) and s.blend == pytest.approx(0.25)
    assert np.allclose(s.direction, (0, 0, -1), atol=1e-6)
    a = lights["AreaLight"]
    assert (a.size_x, a.size_y) == (pytest.approx(3.0), pytest.approx(1.0))
    assert a.shape == "RECTANGLE"
    sun = lights["SunLight"]
    assert sun.strength == pytest.approx(4.0)
    assert np.allclose(sun.direction / np.linalg.norm(sun.direction),
                       np.array([1, 0, -5]) / math.sqrt(26), atol=1e-6)


def test_camera_fov_fit_shift_and_ortho(framed, whitted):
    sc = framed
    sc.render.resolution_x, sc.render.resolution_y = 200, 100
    cam = sc.camera.data
    cam.lens, cam.sensor_width = 50.0, 36.0
    cam.shift_x, cam.shift_y = 0.1, -0.05
    c = exported(whitted).scene.camera
    # AUTO fit on a landscape image: the 36 mm sensor spans the width.
    half_h = 18.0 / 50.0 * 0.5
    assert c.fov_y == pytest.approx(math.degrees(2 * math.atan(half_h)))
    assert (c.shift_x, c.shift_y) == (pytest.approx(0.1), pytest.approx(-0.05))
    cam.sensor_fit, cam.sensor_height = "VERTICAL", 24.0
    c = exported(whitted).scene.camera
    assert c.fov_y == pytest.approx(math.degrees(2 * math.atan(12.0 / 50.0)))
    assert c.shift_x == pytest.approx(0.05)      # shift unit: the height, half the width
    cam.type, cam.ortho_scale, cam.sensor_fit = "ORTHO", 8.0, "AUTO"
    c = exported(whitted).scene.camera
    assert c.projection == "orthographic" and c.ortho_height == pytest.approx(4.0)
    cam.clip_start, cam.clip_end = 0.5, 20.0
    c = exported(whitted).scene.camera
    assert (c.clip_start, c.clip_end) == (pytest.approx(0.5), pytest.approx(20.0))


def test_world_colour_and_strength(framed, whitted):
    world = bpy.data.worlds.new("w")
    framed.world = world
    set_use_nodes(world)
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.2, 0.4, 0.6, 1)
    bg.inputs["Strength"].default_value = 0.5
    assert np.allclose(exported(whitted).scene.world.color, (0.1, 0.2, 0.3))
    world.color = (0.3, 0.2, 0.1)
    if not set_use_nodes(world, False):      # Blender 5 has no node-less worlds
        assert np.allclose(exported(whitted).scene.world.color, (0.3, 0.2, 0.1))


def test_too_many_corners_for_32_bit_indices_names_the_object(framed, whitted, monkeypatch):
    from whitted.addon.export import mesh
    from whitted.core import SceneError
    monkeypatch.setattr(mesh, "MAX_CORNERS", 30)     # a cube has 24 corners
    bpy.ops.mesh.primitive_cube_add(location=(0, 0, 0))
    bpy.ops.mesh.primitive_cube_add(location=(3, 0, 0))
    bpy.context.object.name = "second"
    with pytest.raises(SceneError, match="object 'second'.*32-bit"):
        exported(whitted)
