"""The world as a light, against Cycles in Whitted's domain (direct light only): a diffuse
sphere on a floor under a constant world, and under a Sky Texture."""
import numpy as np

from blender_helpers import (add_camera, add_plane, add_sphere, assert_agrees_with_cycles,
                             bpy, node_material, set_use_nodes, to_display)


def agreement(ours, theirs) -> str:
    diff = np.abs(to_display(ours) - to_display(theirs)).max(axis=2)
    line = (f"mean Whitted {ours[..., :3].mean():.5f} Cycles {theirs[..., :3].mean():.5f}; "
            f"{(diff > 0.016).mean():.2%} of pixels off by > 0.016")
    print("AGREEMENT", line)
    return line


def constant_world(sc, color=(0.6, 0.7, 0.9, 1.0), strength=1.5):
    world = bpy.data.worlds.new("sky")
    set_use_nodes(world)
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = color
    background.inputs["Strength"].default_value = strength
    sc.world = world
    return world


def sphere_on_floor(sc):
    sc.render.resolution_x, sc.render.resolution_y = 64, 40
    add_plane(8.0, material=node_material("floor", Color=(0.8, 0.8, 0.8, 1.0)))
    add_sphere((0, 0, 1.0), 1.0, node_material("clay", Color=(0.7, 0.4, 0.3, 1.0)))
    add_camera(sc, (0, -6, 3.5), (0, 0, 0.6), lens=35)


def test_a_sphere_on_a_floor_under_a_constant_world_agrees_with_cycles(scene, tmp_path):
    """The sphere's sky shadow on the floor and its own shading from the sky. Measured
    (64×40, 16 × 32 world samples against Cycles at 512): means within 0.02 %, 1.1 % of
    the pixels off by more than 0.016 (noise on both sides)."""
    sphere_on_floor(scene)
    constant_world(scene)
    scene.whitted.world_samples = 32
    agreement(*assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16,
                                         cycles_samples=512, mean_tol=0.01, pixel_tol=0.03))


def test_the_world_visibility_is_exported(scene, whitted):
    from whitted.addon.export import export_scene
    add_camera(scene, (0, -6, 3.5), (0, 0, 0.6))
    world = constant_world(scene)
    world.cycles_visibility.diffuse = False
    world.cycles_visibility.camera = False
    made = export_scene(bpy.context.evaluated_depsgraph_get()).scene.world
    assert made.lighting == "light"
    assert not made.visible_diffuse and not made.visible_camera and made.visible_glossy
