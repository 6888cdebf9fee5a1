"""The Sky Texture against Cycles: the background alone, seen through a wide lens looking
at the horizon, at several sun elevations; and a sphere on a floor lit by the sky."""
import math

import numpy as np
import pytest

from blender_helpers import (add_camera, assert_agrees_with_cycles, bpy, render_pixels,
                             set_use_nodes, to_display, use_cycles_in_whitted_domain)
from test_world_cycles import agreement, sphere_on_floor


def sky_world(sc, elevation_deg, azimuth_deg=30.0, turbidity=2.2, strength=1.0):
    world = bpy.data.worlds.new("sky")
    set_use_nodes(world)
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "PREETHAM"
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    sky.sun_direction = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    sky.turbidity = turbidity
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = strength
    sc.world = world
    return world


def background_errors(sc, tmp_path):
    """(Whitted, Cycles, mean relative difference, fraction of pixels off by > 0.016)."""
    sc.whitted.samples = 4
    ours = render_pixels(sc, tmp_path, "whitted")[..., :3]
    use_cycles_in_whitted_domain(sc, 4)
    theirs = render_pixels(sc, tmp_path, "cycles")[..., :3]
    sc.render.engine = "WHITTED"
    diff = np.abs(to_display(ours) - to_display(theirs)).max(axis=2)
    return ours, theirs, abs(ours.mean() / theirs.mean() - 1), (diff > 0.016).mean()


@pytest.mark.parametrize("elevation", [5.0, 20.0, 45.0, 80.0])
def test_the_preetham_sky_is_cycles_sky(scene, tmp_path, elevation):
    """Measured (64×48, a 14 mm lens looking 10° up towards the sun's side): means within
    0.003 %, at most 0.13 % of the pixels (at 5°, near the horizon's steep gradient) off by
    more than 0.016 after sRGB: the bake's bilinear lookups against Cycles' per-ray
    evaluation. Asked: 0.1 % and 0.5 %."""
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    add_camera(scene, (0, 0, 0), (math.cos(math.radians(30)), math.sin(math.radians(30)),
                                  math.tan(math.radians(10))), lens=14)
    sky_world(scene, elevation)
    ours, theirs, mean_off, pixels_off = background_errors(scene, tmp_path)
    print("SKY", elevation, f"mean {ours.mean():.5f} vs {theirs.mean():.5f}",
          f"{mean_off:.3%}", f"{pixels_off:.2%}")
    assert mean_off < 0.001
    assert pixels_off <= 0.005


def test_a_sphere_on_a_floor_under_a_preetham_sky_agrees_with_cycles(scene, tmp_path):
    sphere_on_floor(scene)
    sky_world(scene, 35.0)
    scene.whitted.world_samples = 32
    agreement(*assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16,
                                         cycles_samples=512, mean_tol=0.02, pixel_tol=0.05))
