"""Gallery scene: motion blur, a sphere sliding past a mirror ball and a cube turning."""
import math

import bpy

import demo

TITLE = "Motion blur: a sliding sphere, a turning cube"
CAPTION = ("A clay sphere (radius 0.3 m) slides 1.2 m across a checker floor while the shutter "
           "is open (Start on Frame, 1 frame), past a still mirror ball, and a clay cube turns "
           "90° about its vertical axis: Whitted renders 64 samples in 32 time slices of the "
           "shutter (Time Samples 32), Cycles samples time per sample. The smear, its "
           "shadow's smear and its reflection in the mirror ball come from the same instants.")
CYCLES_SAMPLES = 256


def linear_keys(obj, path, keys):
    for frame, value in keys:
        setattr(obj, path, value)
        obj.keyframe_insert(path, frame=frame)
    action = obj.animation_data.action
    from whitted.addon.export.motion import _fcurves
    for curve in _fcurves(action):
        for point in curve.keyframe_points:
            point.interpolation = "LINEAR"


def build(sc) -> None:
    materials = demo.agreeing_materials()
    ball = demo.sphere("slider", (0, 0, 0.3), materials["clay"])
    ball.scale = (0.3, 0.3, 0.3)
    linear_keys(ball, "location", [(1, (-0.5, -0.7, 0.3)), (2, (0.7, -0.7, 0.3))])
    demo.sphere("mirror ball", (0.2, 0.7, 0.35), materials["mirror"])
    bpy.context.object.scale = (0.35, 0.35, 0.35)
    bpy.ops.mesh.primitive_cube_add(size=0.5, location=(-1.1, 0.6, 0.25))
    cube = bpy.context.object
    cube.data.materials.append(materials["clay"])
    linear_keys(cube, "rotation_euler", [(1, (0, 0, 0)), (2, (0, 0, math.pi / 2))])
    bpy.ops.mesh.primitive_plane_add(size=10.0)
    bpy.context.object.data.materials.append(materials["floor"])
    key = bpy.data.objects.new("key", bpy.data.lights.new("key", "POINT"))
    key.data.energy, key.data.shadow_soft_size = 300.0, 0.0
    key.location = (1.0, -2.0, 3.0)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -4.0, 1.8)
    demo.look_at(camera, (0.0, 0.2, 0.2))
    camera.data.lens = 35.0
    for obj in (key, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    sc.frame_set(1)
    sc.render.use_motion_blur = True
    # Blender 4.x keeps the position in render; 3.x in Cycles' settings.
    owner = sc.render if hasattr(sc.render, "motion_blur_position") else sc.cycles
    owner.motion_blur_position = "START"
    sc.render.motion_blur_shutter = 1.0
    sc.whitted.samples = 64
    sc.whitted.time_samples = 32
