"""A tiny glass sphere far from the origin (issue 13, item 8).

Spawn offsets used to be a fixed number of float32 ULPs of the world coordinates: at
x = 1e3 that is about 2e-3, twenty times a sphere of radius 1e-4, so refraction rays
started beyond the far side of the sphere. Offsets are now made in the sphere's own frame
(relative to its centre, scaled to its radius) and the origins stay float64, so the same
sphere renders alike wherever it is.
"""
import numpy as np
import pytest

import core
from core.scene.material import CheckerTexture
from hard_cases.scenes import render, srgb

GLASS = core.Material(diffuse=(0, 0, 0), specular=(0, 0, 0), reflect=(0, 0, 0),
                      transmit=(1, 1, 1), ior=1.5)


def glass_sphere_scene(center, radius, pixels=48):
    """The sphere in front of a checker wall, everything sized to the radius."""
    c = np.asarray(center, dtype=np.float64)
    scene = core.Scene()
    glass = scene.add_material(GLASS)
    wall = scene.add_material(core.Material(
        diffuse=(0.8, 0.8, 0.8), texture=CheckerTexture(scale=1.0 / radius)))
    scene.add_sphere(c, radius, glass)
    scene.add_plane(c + (0, 3 * radius, 0), (0, -1, 0), wall)
    scene.add_light(core.SunLight(direction=(0.3, 1, -0.4), strength=3.0))
    scene.world = core.World(color=(0.1, 0.1, 0.1))
    scene.camera = core.Camera.look_at(eye=c + (0.4 * radius, -5 * radius, 0.3 * radius),
                                       target=c, fov_y=30, width=pixels, height=pixels)
    return scene


def share_off(a, b, tolerance=0.016):
    return float((np.abs(srgb(a) - srgb(b)) > tolerance).any(axis=-1).mean())


@pytest.mark.parametrize("radius, x", [(1e-4, 1.0), (1e-4, 1e3), (1e-2, 1.0), (1e-2, 1e3)])
def test_small_glass_sphere_far_from_the_origin_renders_as_at_the_origin(radius, x):
    """A glass sphere of radius 1e-4 or 1e-2 at x = 1 or 1e3 in front of a checker wall,
    all sized to the radius, renders like the same scene at the origin (at most 0.2 % of
    pixels off by more than 0.016 in sRGB; before offsets were made in the object's frame,
    1e-4 at 1e3 had 35 % off)."""
    at_origin = render(glass_sphere_scene((0, 0, 0), radius), max_depth=6).image
    moved = render(glass_sphere_scene((x, 0, 0), radius), max_depth=6).image
    # The sphere must show refraction at all (else the comparison proves nothing).
    assert share_off(at_origin, render(glass_sphere_scene((0, 0, 0), radius),
                                       max_depth=0).image) > 0.05
    assert share_off(moved, at_origin) <= 0.002
