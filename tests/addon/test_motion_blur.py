"""Motion blur from Blender (addon/export/motion.py): the shutter's instants exported as core
motion, the frame set back, what is not simulated named, and a moving sphere and a
turning cube against Cycles."""
import math
import os

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, bpy, node_material, render_pixels,
                             use_cycles_in_whitted_domain)

SAVE = os.environ.get("WHITTED_MOTION_PNG")     # a folder: keep the compared images there


def exported(slices=8):
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get(), time_slices=slices)


def keyed(obj, path, frames_values, owner=None):
    """obj.<path> keyed at each (frame, value), linear between; `owner` holds the action
    (a shape key's is its Key's)."""
    for frame, value in frames_values:
        setattr(obj, path, value)
        obj.keyframe_insert(path, frame=frame)
    action = (owner or obj).animation_data.action
    from whitted.addon.export.motion import _fcurves
    for curve in _fcurves(action):
        for point in curve.keyframe_points:
            point.interpolation = "LINEAR"


def sliding_sphere(sc, x0=-1.5, x1=1.5):
    """A white sphere (radius 0.5) sliding along x from frame 1 to 2, an orthographic
    camera 4 units wide looking down +Y, a sun from behind it; black world."""
    sc.render.resolution_x, sc.render.resolution_y = 64, 32
    add_camera(sc, (0, -6, 0), (0, 0, 0), ortho_scale=4.0)
    add_light(sc, "SUN", (0, -5, 2), 3.0, target=(0, 0, 0))
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.5)
    ball = bpy.context.object
    for poly in ball.data.polygons:
        poly.use_smooth = True
    ball.data.materials.append(node_material("white", Color=(0.8, 0.8, 0.8, 1)))
    keyed(ball, "location", [(1, (x0, 0, 0)), (2, (x1, 0, 0))])
    sc.frame_set(1)
    sc.render.use_motion_blur = True
    sc.render.motion_blur_position = "START"
    sc.render.motion_blur_shutter = 1.0
    return ball


def turning_cube(sc):
    """A white unit cube turning 90° about the view axis from frame 1 to 2."""
    sc.render.resolution_x = sc.render.resolution_y = 48
    add_camera(sc, (0, -6, 0), (0, 0, 0), ortho_scale=2.0)
    add_light(sc, "SUN", (0, -5, 0), 3.0, target=(0, 0, 0))
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    cube = bpy.context.object
    cube.data.materials.append(node_material("white", Color=(0.8, 0.8, 0.8, 1)))
    keyed(cube, "rotation_euler", [(1, (0, 0, 0)), (2, (0, math.pi / 2, 0))])
    sc.frame_set(1)
    sc.render.use_motion_blur = True
    sc.render.motion_blur_position = "START"
    sc.render.motion_blur_shutter = 1.0
    return cube


# -- the export ------------------------------------------------------------------------------
def test_a_moving_object_is_an_instance_with_its_shutter_matrices(scene):
    ball = sliding_sphere(scene)
    ex = exported(8)
    motion = ex.scene.motion
    assert motion is not None and motion.camera is None
    assert np.allclose(motion.times, (np.arange(8) + 0.5) / 8)
    (index, steps), = motion.instances.items()
    # START, 1 frame: the instants are frames 1 + t, where x runs from -1.5 to 1.5.
    assert np.allclose(steps[:, 0, 3], -1.5 + 3.0 * motion.times, atol=1e-6)
    assert scene.frame_current == 1 and scene.frame_subframe == 0.0
    assert tuple(ball.matrix_world.translation) == pytest.approx((-1.5, 0, 0))
    assert not any("motion blur" in w for w in ex.warnings)


@pytest.mark.parametrize("position,first", [("START", 0.0), ("CENTER", -0.25), ("END", -0.5)])
def test_the_shutter_position_places_the_instants(scene, position, first):
    sliding_sphere(scene)
    scene.frame_set(1, subframe=0.5)
    scene.render.motion_blur_position = position
    scene.render.motion_blur_shutter = 0.5
    steps = next(iter(exported(4).scene.motion.instances.values()))
    frames = 1.5 + first + 0.5 * (np.arange(4) + 0.5) / 4     # where each instant falls
    x = np.interp(frames, [1, 2], [-1.5, 1.5])   # the keys hold before 1 and after 2
    assert np.allclose(steps[:, 0, 3], x, atol=1e-5)
    assert scene.frame_subframe == pytest.approx(0.5)


def test_a_shut_or_still_shutter_exports_no_motion(scene):
    ball = sliding_sphere(scene)
    scene.render.motion_blur_shutter = 0.0
    assert exported().scene.motion is None
    scene.render.motion_blur_shutter = 1.0
    ball.cycles.use_motion_blur = False        # Object → Motion Blur off: sharp, as in Cycles
    assert exported().scene.motion is None
    scene.render.use_motion_blur = False
    ball.cycles.use_motion_blur = True
    assert exported().scene.motion is None


def test_a_moving_camera_and_the_shutter_curve_are_exported(scene):
    sliding_sphere(scene, 0.0, 0.0)
    keyed(scene.camera, "location", [(1, (-1, -6, 0)), (2, (1, -6, 0))])
    scene.frame_set(1)
    curve = scene.render.motion_blur_shutter_curve
    curve.curves[0].points[0].location = (0.0, 0.0)
    curve.curves[0].points[2].location = (1.0, 0.0)
    curve.update()
    motion = exported(4).scene.motion
    assert motion.camera is not None and not motion.instances
    assert motion.curve is not None and motion.curve[0] == pytest.approx(0.0, abs=1e-6)
    # A tent-like curve: the instants gather towards the middle.
    assert 0.5 - motion.times[0] < 0.5 - 0.125 and motion.times[0] > 0.125
    assert np.allclose(motion.camera[:, 0, 3], -1 + 2 * motion.times, atol=1e-5)


def bending_plane(sc):
    """A plane whose first vertex a shape key lifts by 1 from frame 1 to 2."""
    bpy.ops.mesh.primitive_plane_add(location=(0, 3, 0))
    plane = bpy.context.object
    plane.shape_key_add(name="Basis")
    key = plane.shape_key_add(name="bend")
    key.data[0].co.z = 1.0
    keyed(key, "value", [(1, 0.0), (2, 1.0)], owner=plane.data.shape_keys)
    sc.frame_set(1)
    return plane


def test_deformation_is_exported_as_mesh_motion(scene):
    sliding_sphere(scene)
    bending_plane(scene)
    ex = exported(4)
    motion = ex.scene.motion
    assert not any("deformation" in w for w in ex.warnings)
    (mesh, steps), = motion.meshes.items()
    # The lifted corner(s) rise with the key's value at each instant; the others stay.
    z = steps[:, :, 2]
    lifted = np.flatnonzero(np.abs(z[-1]) > 1e-6)
    assert len(lifted) > 0 and np.allclose(z[:, lifted].T, motion.times, atol=1e-5)
    assert np.allclose(np.delete(z, lifted, axis=1), 0.0)
    assert mesh in {int(m) for m in ex.scene.instances.columns.mesh}
    assert scene.frame_current == 1 and scene.frame_subframe == 0.0


def test_deformation_that_is_not_read_is_named(scene):
    sliding_sphere(scene)
    plane = bending_plane(scene)
    plane.cycles.use_deform_motion = False       # Object → Motion Blur → Deformation off
    ex = exported(4)
    assert not ex.scene.motion.meshes and not any("deformation" in w for w in ex.warnings)
    plane.cycles.use_deform_motion = True
    bpy.ops.curve.primitive_bezier_curve_add()
    curve = bpy.context.object
    curve.data.bevel_depth = 0.1
    curve.shape_key_add(name="Basis")
    bend = curve.shape_key_add(name="bend")
    keyed(bend, "value", [(1, 0.0), (2, 1.0)], owner=curve.data.shape_keys)
    scene.frame_set(1)
    lines = [w for w in exported(4).warnings if w.startswith("render")]
    assert lines == ["render: deformation motion blur of curves, text and instanced meshes "
                     f"is not simulated; {curve.name!r} deformed as at the frame's instant"]


# -- against Cycles --------------------------------------------------------------------------
def both(sc, tmp_path, name, whitted_samples=64, cycles_samples=256):
    sc.whitted.samples = whitted_samples
    sc.whitted.time_samples = 32
    frame = (sc.frame_current, sc.frame_subframe)
    ours = render_pixels(sc, tmp_path, "whitted")
    assert (sc.frame_current, sc.frame_subframe) == frame     # the engine set it back
    use_cycles_in_whitted_domain(sc, cycles_samples)
    theirs = render_pixels(sc, tmp_path, "cycles")
    sc.render.engine = "WHITTED"
    if SAVE:
        from PIL import Image

        from blender_helpers import to_display
        side = np.concatenate([to_display(ours), to_display(theirs)], axis=1)
        Image.fromarray((np.clip(side, 0, 1) * 255).astype(np.uint8)).resize(
            (side.shape[1] * 4, side.shape[0] * 4), Image.NEAREST).save(
            os.path.join(SAVE, f"{name}.png"))
    return ours[..., :3], theirs[..., :3]


# Measured (Whitted 64 samples in 32 slices, Cycles 256 samples; both deterministic): the
# sphere's mean 0.9997x Cycles', its band profile 3.2 % of the peak apart at most (2.3 % with
# an earlier sample pattern: the samples' noise, ±2 % column to column); the cube's mean
# 1.0004x, its row and column profiles 0.9 % apart.
def test_a_sliding_sphere_smears_as_in_cycles(scene, tmp_path):
    sliding_sphere(scene)
    ours, theirs = both(scene, tmp_path, "sliding_sphere")
    assert theirs.mean() > 1e-3
    assert abs(ours.mean() / theirs.mean() - 1) < 0.01
    # The smear's profile along the path: the middle rows' mean per column.
    band = slice(12, 20)
    a, b = ours[band].mean(axis=(0, 2)), theirs[band].mean(axis=(0, 2))
    assert np.abs(a - b).max() < 0.04 * b.max()
    # The whole path is smeared: lit from the first columns to the last.
    assert b[1] > 0.02 * b.max() and a[1] > 0.02 * a.max()


def test_a_turning_cube_blurs_as_in_cycles(scene, tmp_path):
    turning_cube(scene)
    ours, theirs = both(scene, tmp_path, "turning_cube")
    assert abs(ours.mean() / theirs.mean() - 1) < 0.01
    a, b = ours.mean(axis=(1, 2)), theirs.mean(axis=(1, 2))     # row profile
    assert np.abs(a - b).max() < 0.02 * b.max()
    c, d = ours.mean(axis=(0, 2)), theirs.mean(axis=(0, 2))     # column profile
    assert np.abs(c - d).max() < 0.02 * d.max()
    # Not a sharp square: the corners' sweep leaves a soft rim between 10 % and 90 %.
    row = ours[24, :, 0]
    assert np.count_nonzero((row > 0.1 * row.max()) & (row < 0.9 * row.max())) >= 4


def test_the_zero_vector_pass_is_named_only_where_cycles_writes_one(scene):
    """Cycles 4.5 writes its Vector pass as 0 with Motion Blur on (measured on a moving
    sphere), as Whitted does; with it off it writes the motion, which Whitted does not."""
    from whitted.addon.data_passes import vector_warnings
    sliding_sphere(scene)
    layer = bpy.context.view_layer
    layer.use_pass_vector = True
    assert vector_warnings(scene, layer) == []
    scene.render.use_motion_blur = False
    assert vector_warnings(scene, layer) == [
        "view layer 'ViewLayer': the Vector pass is 0: motion vectors are not computed "
        "('Sphere' is animated; Cycles writes them with Motion Blur off)"]
    layer.use_pass_vector = False
    assert vector_warnings(scene, layer) == []


def test_a_sphere_slid_by_a_shape_key_smears_as_in_cycles(scene, tmp_path):
    """The sliding sphere again, its travel a shape key's (every vertex +3 in x) instead of
    its transform: deformation blur. Measured (one run): mean 0.9997x Cycles', band profile
    within 3.2 % of the peak, the transform's slide's figures to four digits."""
    ball = sliding_sphere(scene, -1.5, -1.5)
    ball.animation_data_clear()
    ball.location = (-1.5, 0, 0)
    ball.shape_key_add(name="Basis")
    slide = ball.shape_key_add(name="slide")
    for point in slide.data:
        point.co.x += 3.0
    keyed(slide, "value", [(1, 0.0), (2, 1.0)], owner=ball.data.shape_keys)
    scene.frame_set(1)
    assert exported(8).scene.motion.meshes
    ours, theirs = both(scene, tmp_path, "shape_key_slide")
    assert abs(ours.mean() / theirs.mean() - 1) < 0.01
    band = slice(12, 20)
    a, b = ours[band].mean(axis=(0, 2)), theirs[band].mean(axis=(0, 2))
    assert np.abs(a - b).max() < 0.04 * b.max()
