"""The viewport session without a window (bpy wheel): what each update re-exports, restarts,
the thread's lifetime, and that the render thread never runs bpy code.

Depsgraph updates are the real ones: a depsgraph_update_post handler reads
depsgraph.updates the way view_update does.
"""
import functools
import gc
import sys
import threading
import time

import numpy as np
import pytest

from blender_helpers import add_camera, add_light, bpy, node_material


def wait_for(predicate, seconds=300.0):
    end = time.perf_counter() + seconds
    while not predicate():
        assert time.perf_counter() < end, "timed out"
        time.sleep(0.02)


@pytest.fixture
def lit(scene):
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0, 0, 0.5))
    cube = bpy.context.object
    cube.data.materials.append(node_material("red", "ShaderNodeBsdfDiffuse",
                                             Color=(0.8, 0.1, 0.1, 1.0)))
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    bpy.context.object.data.materials.append(node_material("floor"))
    add_light(scene, "POINT", location=(2, -2, 4), energy=800.0)
    add_camera(scene, (0, -5, 2.5), (0, 0, 0.5))
    scene.whitted.viewport_samples = 4
    scene.whitted.viewport_start_divider = 4
    return scene


def camera_view(sc, width=48, height=48):
    from whitted.addon.viewport import ViewState
    depsgraph = bpy.context.evaluated_depsgraph_get()
    cam = sc.camera.evaluated_get(depsgraph)
    window = cam.calc_matrix_camera(depsgraph, x=width, y=height)
    return ViewState.of(type("Region", (), {"width": width, "height": height}),
                        type("View", (), {"view_matrix": cam.matrix_world.inverted(),
                                          "window_matrix": window}))


def real_changes(edit):
    """The Changes view_update would read after `edit()`."""
    from whitted.addon.export import read_changes
    from whitted.addon.export.cache import Changes
    seen = []

    def handler(scene, depsgraph):
        seen.append(read_changes(depsgraph.updates))

    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        edit()
        bpy.context.view_layer.update()
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
    merged = Changes()
    for c in seen:
        for name, value in vars(c).items():
            setattr(merged, name, value | getattr(merged, name))
    return merged


def finished(session):
    frame, _ = session.renderer.buffer.latest()
    assert session.renderer.buffer.error is None, session.renderer.buffer.error
    return frame is not None and frame.final and frame.generation == session.renderer.generation


@pytest.fixture
def session(lit, whitted):
    from whitted.addon.viewport import ViewportSession
    sess = ViewportSession()
    sess.update(bpy.context.evaluated_depsgraph_get(), view=camera_view(lit))
    wait_for(lambda: finished(sess))
    yield sess
    sess.close()


def test_first_update_exports_all_and_the_last_level_is_the_final_render(session, lit,
                                                                          tmp_path):
    assert session.export_counts["meshes"] == 2 and session.export_counts["materials"] == 2
    assert session.export_counts["lights"] == 1 and session.export_counts["world"] == 1
    from whitted.addon.export import export_scene
    from whitted.core import render
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    expected = render(exported.scene, session.plan[-1].settings).image
    frame, _ = session.renderer.buffer.latest()
    # Same view: the scene camera's export and the one read back from its matrices.
    assert np.abs(frame.image - expected).max() < 1e-3
    assert "done" in session.status()


def test_a_moved_object_reexports_no_mesh_and_the_picture_follows(session, lit):
    before = session.renderer.buffer.latest()[0].image.copy()
    changes = real_changes(lambda: setattr(lit.objects["Cube"], "location", (0.8, 0, 0.5)))
    assert changes.instances and not changes.geometry and not changes.materials
    assert session.update(bpy.context.evaluated_depsgraph_get(), changes)
    assert session.export_counts.get("meshes", 0) == 0
    assert session.export_counts.get("materials", 0) == 0
    wait_for(lambda: finished(session))
    after = session.renderer.buffer.latest()[0].image
    assert np.abs(after - before).max() > 0.2


@pytest.mark.xfail(bpy.app.version >= (5, 0, 0), strict=False,
                   reason="Blender 5.x's depsgraph flags the material's objects as geometry "
                          "updates too, so their meshes are read again")
def test_an_edited_material_reexports_only_that_material(session, lit):
    mat = bpy.data.materials["red"]
    node = mat.node_tree.nodes["Diffuse BSDF"]
    changes = real_changes(lambda: setattr(node.inputs["Color"], "default_value",
                                           (0.1, 0.1, 0.8, 1.0)))
    assert changes.materials and not changes.geometry
    session.update(bpy.context.evaluated_depsgraph_get(), changes)
    assert session.export_counts == {"materials": 1}
    wait_for(lambda: finished(session))
    image = session.renderer.buffer.latest()[0].image
    centre = image[24, 24, :3]
    assert centre[2] > centre[0]          # the cube turned blue


def test_edited_geometry_rereads_that_mesh_only(session, lit):
    cube = lit.objects["Cube"]
    changes = real_changes(lambda: cube.data.vertices[0].co.__setitem__(2, 2.0))
    assert changes.geometry
    session.update(bpy.context.evaluated_depsgraph_get(), changes)
    assert session.export_counts.get("meshes") == 1
    assert session.export_counts.get("materials", 0) == 0


def test_nothing_changed_nothing_restarts(session):
    from whitted.addon.export.cache import Changes
    restarts = session.restarts
    assert not session.update(bpy.context.evaluated_depsgraph_get(), Changes())
    assert session.restarts == restarts


def test_a_resize_restarts_once_it_has_settled(lit, whitted):
    from whitted.addon.viewport import RESIZE_DEBOUNCE, ViewportSession
    now = [0.0]
    sess = ViewportSession(clock=lambda: now[0])
    try:
        sess.update(bpy.context.evaluated_depsgraph_get(), view=camera_view(lit))
        restarts = sess.restarts
        bigger = camera_view(lit, 64, 48)
        assert not sess.set_view(bigger) and sess.waiting_for_resize
        now[0] += RESIZE_DEBOUNCE / 2
        assert not sess.set_view(bigger)
        now[0] += RESIZE_DEBOUNCE
        assert sess.set_view(bigger) and sess.restarts == restarts + 1
        assert sess.scene.camera.width == 64
    finally:
        sess.close()


def test_the_thread_stops_when_the_session_goes_away(lit, whitted):
    from whitted.addon.viewport import ViewportSession
    sess = ViewportSession()
    sess.update(bpy.context.evaluated_depsgraph_get(), view=camera_view(lit))
    renderer = sess.renderer
    del sess                     # what Blender freeing the engine does to its session
    gc.collect()
    wait_for(lambda: not renderer.alive, seconds=10)


def test_the_render_thread_never_runs_bpy_code(lit, whitted):
    """Every Python frame the thread runs is traced: none may belong to a module that
    imported bpy, and the job it is handed holds core objects only."""
    from whitted.addon.viewport import ViewportSession
    offenders = []

    def trace(frame, event, arg):
        if threading.current_thread().name == "whitted-viewport":
            module = frame.f_globals.get("__name__", "")
            if "bpy" in frame.f_globals or module.startswith(("bpy", "whitted.addon")):
                offenders.append(f"{module}:{frame.f_code.co_name}")
        return None

    threading.settrace(trace)
    try:
        notified = []
        sess = ViewportSession(notify=functools.partial(notified.append, 1))
    finally:
        threading.settrace(None)
    try:
        sess.update(bpy.context.evaluated_depsgraph_get(), view=camera_view(lit))
        wait_for(lambda: finished(sess))
        job_parts = [sess.scene, sess.scene.camera, *sess.plan, *sess.scene.materials,
                     *sess.scene.lights, *sess.scene.meshes]
        assert all(type(p).__module__.startswith("whitted.core") for p in job_parts)
    finally:
        sess.close()
    assert notified and offenders == []
    assert "bpy" not in vars(sys.modules["whitted.core.integrator.progressive"])


@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
def test_the_view_camera_casts_the_scene_cameras_rays(lit, kind):
    """view_camera(view matrix, window matrix) against export/camera.py's camera, with lens
    shift, for both projections: the same ray lines through every pixel."""
    from whitted.addon.export.camera import export_camera
    from whitted.addon.export.report import ExportReport
    cam = lit.camera.data
    cam.type = kind
    cam.shift_x, cam.shift_y = 0.2, -0.1
    lit.render.resolution_x, lit.render.resolution_y = 64, 48
    view = camera_view(lit, 64, 48)
    ours = view.camera()
    theirs = export_camera(lit, bpy.context.evaluated_depsgraph_get(), ExportReport())
    ys, xs = np.mgrid[0:48:7, 0:64:9] + 0.5
    o1, d1, _ = ours.generate_rays(xs.ravel(), ys.ravel())
    o2, d2, _ = theirs.generate_rays(xs.ravel(), ys.ravel())
    assert np.abs(d1 - d2).max() < 1e-6
    assert np.abs(np.cross(o1 - o2, d2)).max() < 1e-6        # on the same lines
