"""The Nishita and Hosek/Wilkie Sky Textures against Cycles: the sky alone through a wide
lens at several sun elevations and atmospheres, and a floor and sphere lit by the Nishita
sky and its sun disc."""
import math

import numpy as np
import pytest

from blender_helpers import (add_camera, assert_agrees_with_cycles, bpy, render_pixels,
                             set_use_nodes, to_display, use_cycles_in_whitted_domain)
from test_world_cycles import agreement, sphere_on_floor


# Blender 5 replaced Nishita by its Single and Multiple Scattering models, which Whitted
# does not compute yet (they fall back with a report line, test_camera_world.py).
needs_nishita = pytest.mark.skipif(
    "NISHITA" not in {e.identifier for e in
                      bpy.types.ShaderNodeTexSky.bl_rna.properties["sky_type"].enum_items},
    reason="this Blender has no Nishita Sky Texture")


def nishita_world(sc, elevation_deg, rotation_deg=30.0, strength=1.0, **settings):
    world = bpy.data.worlds.new("nishita")
    set_use_nodes(world)
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "NISHITA"
    sky.sun_elevation = math.radians(elevation_deg)
    sky.sun_rotation = math.radians(rotation_deg)
    for name, value in settings.items():
        setattr(sky, name, value)
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = strength
    sc.world = world
    return world


def look_at_the_sky(sc, rotation_deg=30.0, up_deg=10.0):
    """A 14 mm lens looking towards the sun's azimuth (rotation 0 faces +Y, 90° +X)."""
    sc.render.resolution_x, sc.render.resolution_y = 64, 48
    r, u = math.radians(rotation_deg), math.radians(up_deg)
    add_camera(sc, (0, 0, 0), (math.sin(r), math.cos(r), math.tan(u)), lens=14)


def sky_errors(sc, tmp_path, name, samples=16):
    sc.whitted.samples = samples
    ours = render_pixels(sc, tmp_path, "whitted")[..., :3]
    use_cycles_in_whitted_domain(sc, samples)
    theirs = render_pixels(sc, tmp_path, "cycles")[..., :3]
    sc.render.engine = "WHITTED"
    np.save(tmp_path / f"{name}-ours.npy", ours)
    np.save(tmp_path / f"{name}-theirs.npy", theirs)
    diff = np.abs(to_display(ours) - to_display(theirs)).max(axis=2)
    return ours, theirs, abs(ours.mean() / theirs.mean() - 1), (diff > 0.016).mean()


CASES = {"2deg": (2.0, {}), "15deg": (15.0, {}), "45deg": (45.0, {}), "80deg": (80.0, {}),
         "night": (-4.0, {}),
         "altitude": (15.0, {"altitude": 8000.0}),
         "thin air, dusty": (15.0, {"air_density": 0.3, "dust_density": 5.0}),
         "ozone": (15.0, {"ozone_density": 6.0})}


@needs_nishita
@pytest.mark.parametrize("case", list(CASES))
def test_the_nishita_sky_is_cycles_sky(scene, tmp_path, case):
    """Measured (64×48, 16 samples each, the disc off): means within 0.06 % (2°: 0.057 %,
    night 0.028 %, 8 km up 0.001 %), at most 0.33 % of the pixels off by more than 0.016
    after sRGB (thin air and dust 5, along the horizon's steep band; 0.03 % or none in
    the other cases). Asked: 0.3 % and 1 %."""
    elevation, settings = CASES[case]
    look_at_the_sky(scene)
    nishita_world(scene, elevation, sun_disc=False, strength=0.1, **settings)
    ours, theirs, mean_off, pixels_off = sky_errors(scene, tmp_path, case)
    print("NISHITA", case, f"mean {ours.mean():.5f} vs {theirs.mean():.5f}",
          f"{mean_off:.3%}", f"{pixels_off:.2%}", tmp_path)
    assert mean_off < 0.003
    assert pixels_off <= 0.01


@needs_nishita
@pytest.mark.parametrize("elevation", [15.0, 50.0])
def test_a_sphere_on_a_floor_under_a_nishita_sky_and_sun_agrees_with_cycles(
        scene, tmp_path, elevation):
    """The disc as a sun light and the sky as the world light, against Cycles' direct
    light. Measured (64×40, Whitted 16 × 32 world samples, Cycles 512): means 0.11029 vs
    0.11017 at 15° and 0.32378 vs 0.32322 at 50°, 1.84 % and 3.16 % of the pixels off by
    more than 0.016 (the silhouettes' anti-aliasing and noise; the sun's soft shadow,
    0.545°, 16 rays a point). Asked: 1 % and 5 %."""
    sphere_on_floor(scene)
    nishita_world(scene, elevation, rotation_deg=200.0, strength=0.02)
    scene.whitted.world_samples = 32
    ours, theirs = assert_agrees_with_cycles(scene, tmp_path, whitted_samples=16,
                                             cycles_samples=512, mean_tol=0.01,
                                             pixel_tol=0.05)
    np.save(tmp_path / "lit-ours.npy", ours[..., :3])
    np.save(tmp_path / "lit-theirs.npy", theirs[..., :3])
    print("LIT", elevation, agreement(ours, theirs), tmp_path)


def hosek_world(sc, elevation_deg, azimuth_deg=30.0, turbidity=2.2, albedo=0.3):
    world = bpy.data.worlds.new("hosek")
    set_use_nodes(world)
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "HOSEK_WILKIE"
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    sky.sun_direction = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    sky.turbidity, sky.ground_albedo = turbidity, albedo
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    sc.world = world


HOSEK = {"5deg": (5.0, 2.2, 0.3), "20deg": (20.0, 2.2, 0.3), "45deg hazy": (45.0, 7.5, 0.3),
         "80deg bright ground": (80.0, 3.0, 0.9), "below the horizon": (-3.0, 2.2, 0.3)}


@pytest.mark.parametrize("case", list(HOSEK))
def test_the_hosek_wilkie_sky_is_cycles_sky(scene, tmp_path, case):
    """Measured (64×48, 16 samples each): means within 0.02 %, no pixel off by more than
    0.016 after sRGB. Asked: 0.3 % and 1 %."""
    elevation, turbidity, albedo = HOSEK[case]
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    add_camera(scene, (0, 0, 0), (math.cos(math.radians(30)), math.sin(math.radians(30)),
                                  math.tan(math.radians(10))), lens=14)
    hosek_world(scene, elevation, turbidity=turbidity, albedo=albedo)
    ours, theirs, mean_off, pixels_off = sky_errors(scene, tmp_path, case)
    print("HOSEK", case, f"mean {ours.mean():.5f} vs {theirs.mean():.5f}",
          f"{mean_off:.3%}", f"{pixels_off:.2%}", tmp_path)
    assert mean_off < 0.003
    assert pixels_off <= 0.01


@needs_nishita
@pytest.mark.parametrize("elevation", [0.1, 3.0, 40.0])
def test_the_nishita_sun_disc_is_cycles_disc(scene, tmp_path, elevation):
    """A 300 mm lens on the sun (6.9° across 64 pixels, the 0.545° disc 5 pixels wide; at
    0.1° the horizon cuts it), 64 samples each. Measured: means within 0.62 % (0.1°), 0.51 %
    (3°, 40°), peak pixels 122.76 vs 122.69, 1584.2 vs 1582.9, 4944.6 vs 4940.8; no pixel
    off by more than 0.016 after sRGB (the disc saturates there: the means judge it).
    Asked: 2 % and 3 %."""
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    r, e = math.radians(30.0), math.radians(max(elevation, 0.5))
    add_camera(scene, (0, 0, 0), (math.sin(r) * math.cos(e), math.cos(r) * math.cos(e),
                                  math.sin(e)), lens=300)
    nishita_world(scene, elevation, strength=0.002)
    ours, theirs, mean_off, pixels_off = sky_errors(scene, tmp_path, f"disc{elevation}", 64)
    print("DISC", elevation, f"mean {ours.mean():.5f} vs {theirs.mean():.5f}",
          f"{mean_off:.3%}", f"{pixels_off:.2%}", f"peak {ours.max():.2f} vs {theirs.max():.2f}",
          tmp_path)
    assert mean_off < 0.02
    assert pixels_off <= 0.03
