"""Gallery: a glass marble of 1 cm radius, 1 km from the origin (issue 13, item 8).

Spawn offsets are made in the frame of the object hit (core/wavefront/spawn.py); before, at
x = 1000 m they were 32 float32 ULPs of 1000, about 2 mm, so refraction rays started
beyond the marble's far side and the wall's shadow rays started past it.
"""
import bpy

TITLE = "A 1 cm glass marble 1 km from the origin"
CAPTION = ("Refraction and the marble's shadow on a checker wall, everything 1000 m along x. "
           "Ray origins are offset relative to the object they leave, so the marble renders "
           "as it would at the origin. The shadows differ by design: Whitted's is filtered "
           "by the glass (Glass Shadows: Filtered, the default), Cycles here has caustics "
           "off, so its shadow is black; the streaks inside Cycles' marble are its own "
           "float32 precision at 1 km.")

X = 1000.0          # metres from the origin
R = 0.01            # the marble's radius


def _glass():
    mat = bpy.data.materials.new("glass")
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (1, 1, 1, 1)
    bsdf.inputs["Roughness"].default_value = 0.0
    bsdf.inputs["IOR"].default_value = 1.5
    bsdf.inputs["Transmission Weight"].default_value = 1.0
    return mat


def _checker():
    mat = bpy.data.materials.new("checker wall")
    mat.use_nodes = True
    tree = mat.node_tree
    bsdf = tree.nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = 1.0
    tex = tree.nodes.new("ShaderNodeTexChecker")
    tex.inputs["Scale"].default_value = 16.0
    tex.inputs["Color1"].default_value = (0.8, 0.8, 0.8, 1)
    tex.inputs["Color2"].default_value = (0.1, 0.1, 0.1, 1)
    coords = tree.nodes.new("ShaderNodeTexCoord")      # UV, as Whitted reads checkers
    tree.links.new(coords.outputs["UV"], tex.inputs["Vector"])
    tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def build(sc) -> None:
    bpy.ops.mesh.primitive_uv_sphere_add(radius=R, location=(X, 0, R), segments=64,
                                         ring_count=32)
    marble = bpy.context.object
    bpy.ops.object.shade_smooth()
    marble.data.materials.append(_glass())
    bpy.ops.mesh.primitive_plane_add(size=0.16, location=(X, 3 * R, 0.06),
                                     rotation=(1.5708, 0, 0))
    bpy.context.object.data.materials.append(_checker())
    bpy.ops.mesh.primitive_plane_add(size=0.16, location=(X, 0, 0))
    bpy.context.object.data.materials.append(_checker())
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (0.7, 0.0, 0.5)
    sc.collection.objects.link(sun)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 50.0
    cam_data.clip_start = 1e-4
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location = (X + 0.02, -0.09, 0.035)
    from mathutils import Vector
    cam.rotation_euler = (Vector((X, 0, R)) - cam.location).to_track_quat("-Z", "Y").to_euler()
    sc.collection.objects.link(cam)
    sc.camera = cam
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.05, 0.06, 1)
    sc.world = world
