"""Scenes far smaller (and larger) than a metre render as they would at 1 m (issue 23, item 4).

What "as at 1 m" means in physical units: scaling every length by s keeps every angle, so
the camera sees the same shapes; radiance (emission, the world) and a sun's irradiance do
not depend on distance; a point or spot light's irradiance P/(4π d²) does, and an area
light's radiance is P/(π A) with A ∝ s², so a scene s times the size with those lights at
s² times the power is the same scene, and its image is the same image (the mirror, the
shadow and every pixel's value).

It was not: Embree intersects in float32 and flushes denormals, so a triangle 1e-10
across came back with barycentrics 0 (lit faces black) and at 1e-20 nothing was hit; the
ray offsets were made in float32 world units, which at 1e-50 underflow (the shadow
acne took the shadow away); a triangle's squared normal length underflowed float64 at
1e-80 (black). Embree now gets the meshes and rays scaled by a power of two (exactly),
offsets are made in the units of each object's frame, and face normals are normalised
after scaling by their largest part. Below MIN_SCENE_SCALE (1e-150, where squared
lengths leave float64) a scene is refused, naming the limit.
"""
import numpy as np
import pytest

import core
from core.limits import MIN_SCENE_SCALE
from core.scene.generators import uv_sphere
from hard_cases.scenes import render

TOLERANCE = 1e-4        # measured differences: 5e-7 to 2.6e-6 of radiance about 0.5


def scaled_scene(s: float, analytic: bool) -> core.Scene:
    """A red sphere on a grey floor, a mirror behind, a point light and an area light:
    every length times s, the lights' power times s²."""
    scene = core.Scene()
    red = scene.add_material(core.Material(diffuse=(0.8, 0.2, 0.2)))
    grey = scene.add_material(core.Material(diffuse=(0.7, 0.7, 0.7)))
    mirror = scene.add_material(core.Material(diffuse=0.0, reflect=(0.9, 0.9, 0.9)))
    if analytic:
        scene.add_sphere(np.array([0, 0, 1.0]) * s, s, red)
        scene.add_plane((0, 0, 0), (0, 0, 1), grey)
        scene.add_sphere(np.array([2.5, 2, 1.0]) * s, s, mirror)
    else:
        v, t, n, _ = uv_sphere((0, 0, 1), 1.0, 32, 16, True)
        scene.add_mesh(v * s, t, red, normals=n)
        floor = np.array([[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]], float) * s
        scene.add_mesh(floor, np.array([[0, 1, 2], [0, 2, 3]]), grey)
        wall = np.array([[-4, 3, 0], [4, 3, 0], [4, 3, 4], [-4, 3, 4]], float) * s
        scene.add_mesh(wall, np.array([[0, 2, 1], [0, 3, 2]]), mirror)
    scene.add_light(core.PointLight(position=np.array([2, -2, 4.0]) * s, power=300 * s * s))
    scene.add_light(core.AreaLight(position=np.array([-2, -1, 3.0]) * s, size_x=s,
                                   direction=(0.5, 0.2, -1), power=200 * s * s))
    scene.camera = core.Camera.look_at(np.array([0, -6, 2.5]) * s,
                                       np.array([0, 0, 0.8]) * s, width=40, height=30)
    return scene


def image(s: float, analytic: bool) -> np.ndarray:
    return render(scaled_scene(s, analytic), area_samples=4).image[..., :3]


@pytest.fixture(scope="module")
def at_one_metre():
    return {kind: image(1.0, kind) for kind in (False, True)}


@pytest.mark.parametrize("s,analytic", [(1e-10, False), (1e-20, False), (1e-40, False),
                                        (1e-150, False), (1e10, False), (1e-100, True),
                                        (1e-150, True), (1e10, True)])
def test_a_scaled_scene_renders_as_at_one_metre(s, analytic, at_one_metre):
    """Meshes at 1e-10, 1e-20, 1e-40 and 1e-150, analytic shapes at 1e-100 and 1e-150, and
    both at 1e10: the same image as at 1 m, lights at s² the power (was: lit faces black
    at 1e-10, all black at 1e-20, the shadow lost at 1e-100)."""
    ref = at_one_metre[analytic]
    got = image(s, analytic)
    assert ref.max() > 0.3 and (ref.sum(-1) == 0).mean() < 0.5      # lit, shadowed, seen
    assert np.abs(got - ref).max() < TOLERANCE, np.abs(got - ref).max()


@pytest.mark.parametrize("analytic", [False, True])
def test_below_the_smallest_scale_the_error_names_it(analytic):
    """Under MIN_SCENE_SCALE squared lengths underflow float64 (the image was black)."""
    with pytest.raises(core.SceneError, match=r"below the smallest scale Whitted renders, "
                                              r"1e-150"):
        core.render(scaled_scene(1e-160, analytic), core.RenderSettings(samples=1))
    assert MIN_SCENE_SCALE == 1e-150


def test_tiny_directions_are_directions():
    """[0, 1e-200, 0] is a direction, not zero; an up of 1e-300 is up, not parallel."""
    scene = scaled_scene(1.0, True)
    scene.add_plane((0, 0, -1), (0, 1e-200, 0))
    assert np.allclose(scene.planes[-1].normal, (0, 1, 0))
    cam = core.Camera.look_at((0, -6, 2.5), (0, 0, 0.8), up=(0, 0, 1e-300))
    assert np.allclose(cam.up, core.Camera.look_at((0, -6, 2.5), (0, 0, 0.8)).up)
    with pytest.raises(core.SceneError, match="non-zero direction"):
        scene.add_plane((0, 0, -1), (0, 0, 0))
