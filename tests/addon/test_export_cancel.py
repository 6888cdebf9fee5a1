"""Esc while the scene is exported: polled before each new mesh is read and between the
meshes' transforms (addon/export/mesh.py), not only every 64 instances."""
import pytest

from blender_helpers import add_camera, bpy


def three_meshes(sc):
    add_camera(sc, (0, -8, 2), (0, 0, 0))
    for i in range(3):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(i * 2.0, 0, 0))


def test_each_new_mesh_is_a_chance_to_cancel(scene):
    from whitted.addon.export import ExportCancelled, export_scene
    three_meshes(scene)
    polls = []

    def test_break():
        polls.append(1)
        return len(polls) >= 2        # Esc goes down while the first mesh is being read

    with pytest.raises(ExportCancelled):
        export_scene(bpy.context.evaluated_depsgraph_get(), test_break)
    assert len(polls) == 2


def test_an_export_without_esc_polls_once_per_mesh_read_and_per_transform(scene):
    from whitted.addon.export import export_scene
    three_meshes(scene)
    polls = []
    exported = export_scene(bpy.context.evaluated_depsgraph_get(),
                            lambda: polls.append(1) and False)
    assert exported.objects == 3
    assert len(polls) == 3 + 3         # three reads, three batched transforms
