"""Scale, coverage, back faces, and the inputs that tend to make NaN."""
import numpy as np
import pytest

import core
from scenes import add_box, add_mesh_sphere, quad, render, srgb


def scaled_scene(s):
    """Mesh sphere, box and floor, lights and camera, all scaled by s; powers by s² so
    that every irradiance stays what it was."""
    scene = core.Scene()
    add_mesh_sphere(scene, (0, 0, s), s, core.Material(diffuse=(0.8, 0.3, 0.2),
                                                        specular=(0.3, 0.3, 0.3)))
    # The box stands 1 % of its size above the floor: a contact, not coplanar faces.
    add_box(scene, (1.8 * s, 0.4 * s, 0.51 * s), (s, s, s),
            core.Material(diffuse=(0, 0, 0), reflect=(0.8, 0.8, 0.8)))
    v, t = quad(half=6 * s)
    scene.add_mesh(v, t, core.Material(diffuse=(0.7, 0.7, 0.7)))
    scene.add_light(core.PointLight(position=(3 * s, -3 * s, 5 * s), power=800.0 * s * s))
    scene.add_light(core.SunLight(direction=(-1, 0.5, -1.5), strength=1.0))
    scene.camera = core.Camera.look_at(eye=(0, -6 * s, 3 * s), target=(0.5 * s, 0, 0.7 * s),
                                       width=48, height=36)
    return scene


@pytest.mark.parametrize("s", [1e-3, 1e3])
def test_the_same_scene_at_any_scale_renders_the_same(s):
    """Fixed epsilons fail at one end of the scale range or the other: acne when the
    scene is large, light leaking through contacts when it is small."""
    reference = srgb(render(scaled_scene(1.0), samples=2).image)
    scaled = srgb(render(scaled_scene(s), samples=2).image)
    assert np.abs(scaled - reference).max() <= 1 / 255


def test_a_small_far_sphere_covers_exactly_its_analytic_disk():
    """A sphere far away and a few pixels wide: precision loss in the quadratic would
    eat its edge or miss it entirely."""
    r, dist = 3.0, 1e5
    scene = core.Scene()
    scene.add_sphere((0, 0, -dist), r, core.Material(diffuse=(1, 1, 1), ambient=(1, 1, 1)))
    scene.world = core.World(color=(0, 0, 0))
    n = 32
    scene.camera = core.Camera(position=(0, 0, 0), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=16.0, width=n, height=n)
    alpha = render(scene).image[..., 3]
    centres = (np.arange(n) + 0.5) / n * 16.0 - 8.0
    x, y = np.meshgrid(centres, -centres)
    assert np.array_equal(alpha == 1.0, x * x + y * y < r * r)


def test_back_faces_are_lit_from_their_own_side():
    """A single triangle is two-sided: lit from behind it shows its back; the light on
    the far side must not shine through."""
    scene = core.Scene()
    v, t = quad(half=1.0)
    scene.add_mesh(v, t, core.Material(diffuse=(1, 1, 1)))
    scene.camera = core.Camera(position=(0, 0, -3), forward=(0, 0, 1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=1.0, width=8, height=8)
    below = core.Scene(meshes=scene.meshes, materials=scene.materials, camera=scene.camera)
    below.add_light(core.SunLight(direction=(0, 0, 1), strength=1.0))     # from below
    above = core.Scene(meshes=scene.meshes, materials=scene.materials, camera=scene.camera)
    above.add_light(core.SunLight(direction=(0, 0, -1), strength=1.0))    # from above
    assert np.allclose(render(below).image[..., 0], 1 / np.pi)
    assert np.all(render(above).image[..., 0] == 0.0)


def test_degenerate_triangles_and_zero_normals_stay_finite():
    """Zero-area triangles and zero-length vertex normals divide by zero unless guarded."""
    scene = core.Scene()
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0],           # collinear: zero area
                  [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0],
                  [0, 0, 0.5], [0, 0, 0.5], [0, 0, 0.5]])    # a point
    t = np.array([[0, 1, 2], [3, 4, 5], [3, 5, 6], [7, 8, 9]])
    normals = np.zeros((len(v), 3))                          # all zero-length
    scene.add_mesh(v, t, core.Material(diffuse=(1, 1, 1), specular=(1, 1, 1),
                                       reflect=(0.5, 0.5, 0.5)), normals=normals)
    scene.add_light(core.PointLight(position=(0, 0, 2), power=100.0))
    scene.camera = core.Camera.look_at(eye=(0, -0.5, 3), target=(0, 0, 0), width=32, height=32)
    result = render(scene, samples=4)
    assert np.all(np.isfinite(result.image)) and result.stats["nonfinite_pixels"] == 0
    assert result.image[..., 0].max() > 0


def test_a_light_exactly_at_a_hit_point_stays_finite():
    """1/d² at d = 0 is infinite; the light must contribute nothing there, not NaN."""
    scene = core.Scene()
    v, t = quad(half=1.0)
    scene.add_mesh(v, t, core.Material(diffuse=(1, 1, 1)))
    scene.add_light(core.PointLight(position=(0.0625, 0.0625, 0.0), power=100.0))
    scene.add_light(core.SpotLight(position=(0.0625, 0.0625, 0.0), direction=(0, 0, -1),
                                   power=100.0))
    scene.camera = core.Camera(position=(0, 0, 1), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=1.0, width=8, height=8)
    result = render(scene)
    assert np.all(np.isfinite(result.image)) and result.stats["nonfinite_pixels"] == 0


def test_rays_parallel_to_the_axes_stay_finite():
    """Axis-parallel rays have zero direction components: slab tests and plane solves
    divide by them, and a plane facing along an axis needs tangents that exist."""
    scene = core.Scene()
    add_box(scene, (0, 0, 0), (1, 1, 1), core.Material(diffuse=(0.8, 0.8, 0.8)))
    scene.add_plane(point=(0, 0, -0.5), normal=(0, 0, 1))
    scene.add_plane(point=(0, 3, 0), normal=(0, -1, 0),
                    material=core.Material(diffuse=(0, 0, 0), reflect=(1, 1, 1)))
    scene.add_sphere((0, 0, 2), 0.5)
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=1.0))
    for forward, up in (((1, 0, 0), (0, 0, 1)), ((0, 1, 0), (0, 0, 1)), ((0, 0, -1), (0, 1, 0))):
        position = -3 * np.array(forward, float)
        scene.camera = core.Camera(position=position, forward=forward, up=up,
                                   projection="orthographic", ortho_height=2.0, width=16,
                                   height=16)
        with np.errstate(all="raise"):          # not even a NaN on the way
            result = render(scene, max_depth=4)
        assert np.all(np.isfinite(result.image)) and result.image[..., 3].max() == 1.0


def test_finite_output_everywhere_in_a_scene_of_every_effect():
    """Glass in glass, mirrors facing each other, area, spot and soft lights, textures
    and a world colour together: no NaN or Inf anywhere, at depth 16."""
    scene = core.Scene()
    glass = core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5, specular=(1, 1, 1),
                          shininess=500)
    scene.add_sphere((0, 0, 1), 1.0, glass)
    scene.add_sphere((0, 0, 1), 0.5, core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1),
                                                    ior=1.33))
    add_mesh_sphere(scene, (2.2, 0, 1), 1.0, core.Material(diffuse=(0, 0, 0),
                                                           reflect=(0.9, 0.9, 0.9)),
                    segments=12, rings=6)
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(
        texture=core.CheckerTexture((0.9, 0.9, 0.9), (0.1, 0.1, 0.1), 2.0)))
    scene.add_light(core.AreaLight(position=(0, 0, 4), direction=(0, 0, -1), size_x=1,
                                   size_y=2, shape="ELLIPSE", power=500))
    scene.add_light(core.SpotLight(position=(-3, -3, 4), direction=(1, 1, -1), power=800,
                                   radius=0.2))
    scene.add_light(core.PointLight(position=(3, -3, 3), power=300, radius=0.1))
    scene.world = core.World(color=(0.1, 0.1, 0.15))
    scene.camera = core.Camera.look_at(eye=(0, -6, 2.5), target=(0.8, 0, 0.8), width=40,
                                       height=30)
    result = render(scene, samples=2, max_depth=16, area_samples=4, cutoff=0.0)
    assert np.all(np.isfinite(result.image)) and result.stats["nonfinite_pixels"] == 0
