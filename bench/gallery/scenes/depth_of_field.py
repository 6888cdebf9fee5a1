"""Gallery scene: depth of field, a thin lens focused on the middle of a row of spheres."""
import math

import bpy
from mathutils import Vector

import demo

TITLE = "Depth of field"
CAPTION = ("A diagonal row of clay and mirror spheres (radius 0.25 m) on a checker floor, seen "
           "through a 50 mm lens at f/0.3 focused by a focus object on the third sphere, six "
           "aperture blades: nearer and farther spheres, their reflections and the floor blur "
           "into the circle of confusion Cycles' thin lens gives them.")
CYCLES_SAMPLES = 256


def build(sc) -> None:
    materials = demo.agreeing_materials()
    spots = [(-0.75, -2.1), (-0.35, -1.0), (0.05, 0.1), (0.45, 1.2), (0.85, 2.3)]
    for i, (x, y) in enumerate(spots):
        demo.sphere(f"ball{i}", (x, y, 0.25), materials["mirror" if i % 2 else "clay"])
        bpy.context.object.scale = (0.25, 0.25, 0.25)
    bpy.ops.mesh.primitive_plane_add(size=10.0)        # the checker's squares: 0.25 m
    bpy.context.object.data.materials.append(materials["floor"])
    key = bpy.data.objects.new("key", bpy.data.lights.new("key", "POINT"))
    key.data.energy, key.data.shadow_soft_size = 400.0, 0.0
    key.location = (2.0, -2.5, 3.0)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy, sun.data.angle = 1.2, 0.0
    sun.rotation_euler = Vector((-1.0, -1.0, 2.0)).to_track_quat("Z", "Y").to_euler()
    focus = bpy.data.objects.new("focus", None)
    focus.location = spots[2] + (0.25,)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (-2.3, -2.7, 0.8)
    demo.look_at(camera, (0.05, 0.1, 0.2))
    cam = camera.data
    cam.lens = 50.0
    cam.dof.use_dof, cam.dof.aperture_fstop, cam.dof.focus_object = True, 0.3, focus
    cam.dof.aperture_blades, cam.dof.aperture_rotation = 6, math.radians(10)
    for obj in (key, sun, focus, camera):
        sc.collection.objects.link(obj)
    sc.camera = camera
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    sc.whitted.samples = 256
