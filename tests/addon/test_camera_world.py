"""The camera's depth of field, an Empty as the camera, motion blur's report line and the
world's Environment Texture: what the exporters make of them, and Cycles agreement."""
import math

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere,
                             assert_agrees_with_cycles, bpy, node_material, render_pixels,
                             set_use_nodes)
from mathutils import Vector


def agreement(ours, theirs) -> str:
    """The figures the agreement criterion judges, for the log (pytest -s)."""
    from blender_helpers import to_display
    diff = np.abs(to_display(ours) - to_display(theirs)).max(axis=2)
    line = (f"mean Whitted {ours[..., :3].mean():.5f} Cycles {theirs[..., :3].mean():.5f}; "
            f"{(diff > 0.016).mean():.2%} of pixels off by > 0.016")
    print("AGREEMENT", line)
    return line


def exported(whitted):
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


def add_empty(sc, location, target):
    obj = bpy.data.objects.new("eye", None)
    obj.location = location
    obj.rotation_euler = (Vector(target) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    sc.collection.objects.link(obj)
    return obj


def checker_floor(size=8.0, scale=6.0, color1=(0.9, 0.8, 0.2, 1), color2=(0.05, 0.1, 0.4, 1)):
    mat = node_material("checker", Color=(0.8, 0.8, 0.8, 1.0))
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexChecker")
    tex.inputs["Scale"].default_value = scale
    tex.inputs["Color1"].default_value = color1
    tex.inputs["Color2"].default_value = color2
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["UV"], tex.inputs["Vector"])
    tree.links.new(tex.outputs["Color"], tree.nodes["Diffuse BSDF"].inputs["Color"])
    return add_plane(size, material=mat)


# -- depth of field ----------------------------------------------------------------------------
def test_depth_of_field_follows_fstop_focus_object_and_blades(scene, whitted):
    cam = add_camera(scene, (0, -6, 3), (0, 0, 0), lens=50.0)
    dof = cam.data.dof
    dof.use_dof, dof.aperture_fstop, dof.focus_distance = True, 2.0, 7.5
    dof.aperture_blades, dof.aperture_rotation = 6, math.radians(30)
    c = exported(whitted).scene.camera
    assert c.aperture_radius == pytest.approx(0.050 / 4)          # f / 2N, in metres
    assert c.focus_distance == pytest.approx(7.5)
    assert (c.aperture_blades, c.aperture_rotation) == (6, pytest.approx(30.0))
    target = add_empty(scene, (1.0, 1.0, 0.5), (0, 0, 0))
    dof.focus_object, dof.aperture_blades = target, 2                 # < 3 blades: round
    c = exported(whitted).scene.camera
    along = -np.asarray(cam.matrix_world.col[2].xyz)
    depth = float(np.dot(np.asarray(target.location) - np.asarray(cam.location), along))
    assert c.focus_distance == pytest.approx(depth, rel=1e-5) and c.aperture_blades == 0
    dof.use_dof = False
    assert exported(whitted).scene.camera.aperture_radius == 0


def test_an_anamorphic_aperture_is_reported(scene, whitted):
    cam = add_camera(scene, (0, -6, 3), (0, 0, 0))
    cam.data.dof.use_dof, cam.data.dof.aperture_ratio = True, 2.0
    assert any("anamorphic" in w for w in exported(whitted).warnings)


def test_depth_of_field_agrees_with_cycles(scene, tmp_path):
    """A checker floor seen through f/0.1 at 40 mm (a 0.2 m aperture), focused by an
    object in the middle: sharp there, blurred nearer and farther, as Cycles blurs it."""
    # Mild contrast: the blur's noise at a few thousand samples stays below the criterion.
    # The floor fills the frame: its edge against the black sky would be judged in sRGB
    # near black, where noise is magnified most.
    checker_floor(size=16.0, scale=48.0, color1=(0.7, 0.6, 0.3, 1),
                  color2=(0.25, 0.3, 0.5, 1))
    cam = add_camera(scene, (0, -1.6, 1.0), (0, 0, 0), lens=40.0)
    cam.data.dof.use_dof, cam.data.dof.aperture_fstop = True, 0.1
    cam.data.dof.focus_object = add_empty(scene, (0, 0, 0), (0, 0, 1))
    add_light(scene, "SUN", (0, 0, 3), 3.0, angle=0.0)
    ours, theirs = assert_agrees_with_cycles(scene, tmp_path, whitted_samples=1024,
                                             cycles_samples=2048)
    agreement(ours, theirs)
    # The blur is real: against the pinhole picture, the near rows change, the focus does not.
    cam.data.dof.use_dof = False
    scene.whitted.samples = 64
    pinhole = render_pixels(scene, tmp_path, "pinhole")
    change = np.abs(ours - pinhole)[..., :3].mean(axis=(1, 2))
    h = len(change)
    assert change[-h // 8:].mean() > 4 * change[h // 2 - 1:h // 2 + 2].mean()


def five_fold_turn(image) -> float:
    """The turn of a pentagonal blob, in degrees mod 72: the phase of its fifth angular
    moment about its centroid (y up)."""
    w = image[..., :3].mean(axis=2)
    ys, xs = np.indices(w.shape) + 0.5
    cx, cy = (w * xs).sum() / w.sum(), (w * ys).sum() / w.sum()
    z = (xs - cx) + 1j * (cy - ys)
    return math.degrees(np.angle((w * np.abs(z) ** 5 * np.exp(5j * np.angle(z))).sum())) / 5


def test_a_pentagonal_bokeh_has_cycles_shape_and_turn(scene, tmp_path):
    """A small glowing ball far out of focus images the aperture: five blades turned 20°
    make a pentagon. Per-pixel noise of a ball that few lens samples see is above the
    sRGB criterion at any affordable sample count, so the shape is compared instead: the
    mean, the outline and the turn (a flip of the lens axes moves it by 4° or 32°)."""
    from blender_helpers import use_cycles_in_whitted_domain
    glow = node_material("glow", "ShaderNodeEmission", Color=(1, 1, 1, 1), Strength=10.0)
    add_sphere((0, 0, 0), 0.1, glow, segments=16, rings=8)      # 1.7 px, blurred to 10 px
    cam = add_camera(scene, (0, -4, 0), (0, 0, 0), lens=50.0)
    dof = cam.data.dof
    dof.use_dof, dof.aperture_fstop, dof.focus_distance = True, 0.125, 1.0
    dof.aperture_blades, dof.aperture_rotation = 5, math.radians(20)
    scene.whitted.samples = 512
    ours = render_pixels(scene, tmp_path, "whitted")
    use_cycles_in_whitted_domain(scene, 512)
    theirs = render_pixels(scene, tmp_path, "cycles")
    assert ours[..., :3].mean() == pytest.approx(theirs[..., :3].mean(), rel=0.02)
    outline = [im[..., :3].mean(axis=2) > 0.5 * np.median(im[..., :3][im[..., :3] > 0.05])
               for im in (ours, theirs)]
    assert (outline[0] & outline[1]).sum() / (outline[0] | outline[1]).sum() > 0.9
    turn_ours, turn_cycles = five_fold_turn(ours), five_fold_turn(theirs)
    print("BOKEH turn Whitted", round(turn_ours, 2), "Cycles", round(turn_cycles, 2))
    assert abs(turn_ours - turn_cycles) < 1.5


# -- an Empty (or any object) as the camera -----------------------------------------------------
def test_an_empty_as_the_camera_has_cyclesdefaults(scene, whitted):
    scene.render.resolution_x, scene.render.resolution_y = 60, 40
    scene.camera = add_empty(scene, (0, -6, 2), (0, 0, 0.5))
    c = exported(whitted).scene.camera
    assert c.fov_y == pytest.approx(math.degrees(2 * math.atan(18 / 50 * 40 / 60)))
    assert (c.clip_start, c.clip_end) == (pytest.approx(1e-5), pytest.approx(1e5))
    assert c.aperture_radius == 0


@pytest.mark.xfail(bpy.app.version >= (5, 0, 0), strict=True,
                   reason="Blender 5.x's Cycles frames a non-camera object differently from "
                          "4.5's defaults, which Whitted follows (mean 0.2847 against 0.2715)")
def test_an_empty_as_the_camera_agrees_with_cycles(scene, tmp_path):
    scene.render.resolution_x, scene.render.resolution_y = 48, 32
    add_plane(8.0, material=node_material("grey", Color=(0.6, 0.6, 0.6, 1.0)))
    add_sphere((0.4, 0, 0.6), 0.6, node_material("red", Color=(0.8, 0.2, 0.1, 1.0)))
    add_light(scene, "SUN", (0, 0, 3), 2.5, target=(0.5, 0.7, 0), angle=0.0)
    scene.camera = add_empty(scene, (1.0, -5, 2.2), (0, 0, 0.4))
    # Enough samples on both sides that the edges' anti-aliasing agrees too.
    agreement(*assert_agrees_with_cycles(scene, tmp_path, whitted_samples=256,
                                         cycles_samples=1024))


# -- motion blur -----------------------------------------------------------------------------------
def test_motion_blur_is_reported_when_something_moves(scene, whitted):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    ball = add_sphere((0, 0, 0), 0.5)
    scene.render.use_motion_blur = True
    assert not any("motion blur" in w for w in exported(whitted).warnings)   # nothing moves
    ball.keyframe_insert("location", frame=1)
    ball.location.x = 2.0
    ball.keyframe_insert("location", frame=10)
    assert any("motion blur is not simulated" in w and "Sphere" in w
               for w in exported(whitted).warnings)
    scene.render.use_motion_blur = False
    assert not any("motion blur" in w for w in exported(whitted).warnings)


# -- the world's Environment Texture ----------------------------------------------------------
def sky_image(width=64, height=32):
    """A smooth, lopsided panorama: red follows the longitude's cosine, green its sine,
    blue the height, so a turn or a flip of the mapping shows."""
    lat = (np.arange(height) + 0.5) / height * math.pi - math.pi / 2        # bottom row first
    lon = (np.arange(width) + 0.5) / width * 2 * math.pi
    lon, lat = np.meshgrid(lon, lat)
    rgba = np.stack([0.5 + 0.4 * np.cos(lon), 0.5 + 0.4 * np.sin(lon),
                     0.4 + 0.3 * np.sin(lat), np.ones_like(lon)], axis=2)
    image = bpy.data.images.new("sky", width, height, float_buffer=True)
    image.pixels.foreach_set(rgba.astype(np.float32).ravel())
    image.pack()
    return image


def environment_world(sc, strength=1.5, rotation_z=None):
    world = bpy.data.worlds.new("env")
    sc.world = world
    set_use_nodes(world)
    tree = world.node_tree
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    env.image = sky_image()
    tree.links.new(env.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = strength
    if rotation_z is not None:
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.inputs["Rotation"].default_value = (0.0, 0.0, rotation_z)
        coords = tree.nodes.new("ShaderNodeTexCoord")
        tree.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        tree.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    return world


def test_the_environment_is_exported_with_its_strength_and_mapping(scene, whitted):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    environment_world(scene, strength=2.0, rotation_z=math.radians(90))
    result = exported(whitted)
    env = result.scene.world.texture
    assert env is not None and env.strength == pytest.approx(2.0)
    assert np.allclose(env.matrix @ [1, 0, 0], [0, 1, 0], atol=1e-6)
    assert np.allclose(result.scene.world.color, 0)
    assert result.scene.world.lighting == "light"
    assert any("lights surfaces directly only" in w for w in result.warnings)


def sky_node(scene, sky_type=None):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    world = bpy.data.worlds.new("sky")
    scene.world = world
    set_use_nodes(world)
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    if sky_type is not None:
        sky.sky_type = sky_type
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    return sky


def test_each_sky_texture_model_of_blender_4_is_baked(scene, whitted):
    """Preetham, Hosek/Wilkie and Nishita map (core/scene/sky.py, hosek.py, nishita.py);
    Blender 5's Single and Multiple Scattering models fall back with a report line."""
    sky = sky_node(scene)
    kinds = [item.identifier for item in sky.bl_rna.properties["sky_type"].enum_items]
    for kind in kinds:
        scene.world = scene.world.copy()        # a new world: the export cache lets go
        scene.world.node_tree.nodes[sky.name].sky_type = kind
        result = exported(whitted)
        if kind in ("PREETHAM", "HOSEK_WILKIE", "NISHITA"):
            assert result.scene.world.texture is not None, kind
            assert not any("model is not supported" in w for w in result.warnings), kind
        else:
            assert result.scene.world.texture is None
            assert any("Sky Texture's" in w and "model is not supported" in w
                       for w in result.warnings), result.warnings


def test_a_nishita_sky_is_baked_and_its_sun_disc_is_a_sun_light(scene, whitted):
    sky = sky_node(scene)
    if sky.sky_type != "NISHITA":
        pytest.skip("no Nishita model in this Blender")
    sky.sun_elevation, sky.sun_rotation = math.radians(30), math.radians(90)
    result = exported(whitted)
    assert result.scene.world.texture is not None
    suns = [light for light in result.scene.lights if type(light).__name__ == "SunLight"]
    assert len(suns) == 1
    # rotation 90° puts the sun towards +X; the light travels away from it
    assert np.allclose(suns[0].direction, (-math.cos(math.radians(30)), 0,
                                           -math.sin(math.radians(30))), atol=1e-6)
    assert any("sun disc lights the scene as a sun light of its size" in w
               for w in result.warnings)
    assert suns[0].angle == pytest.approx(sky.sun_size)
    sky.sun_disc = False
    scene.world = scene.world.copy()            # a new world: the export cache lets go
    result = exported(whitted)
    assert not [light for light in result.scene.lights if type(light).__name__ == "SunLight"]


def test_a_nishita_sky_with_unusable_settings_falls_back_with_a_report_line(scene, whitted):
    sky = sky_node(scene)
    if sky.sky_type != "NISHITA":
        pytest.skip("no Nishita model in this Blender")
    sky.sun_elevation = float("nan")
    result = exported(whitted)
    assert result.scene.world.texture is None and not result.scene.lights
    assert any("Nishita settings cannot be used" in w and "sun_elevation" in w
               for w in result.warnings), result.warnings


def test_a_mirror_sphere_in_an_environment_agrees_with_cycles(scene, tmp_path):
    scene.render.resolution_x, scene.render.resolution_y = 64, 40
    environment_world(scene, strength=1.5, rotation_z=math.radians(35))
    mirror = node_material("mirror", "ShaderNodeBsdfGlossy", Color=(0.9, 0.9, 0.9, 1.0),
                           Roughness=0.0)
    add_sphere((0, 0, 0), 1.0, mirror)
    add_camera(scene, (2.0, -5, 1.5), (0, 0, 0), lens=30)
    agreement(*assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16,
                                         cycles_samples=256))
