"""Glass, water and mirrors: Fresnel, total internal reflection, nesting, energy."""
import math

import numpy as np
import pytest

import core
from core.wavefront.media import Media
from core.optics import fresnel_dielectric, total_internal_reflection
from scenes import add_box, add_mesh_sphere, render, srgb

GLASS = dict(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5)


def checker_floor(scene):
    floor = core.Material(texture=core.CheckerTexture((0.9, 0.9, 0.9), (0.1, 0.2, 0.6), 2.0))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_light(core.SunLight(direction=(-0.3, 0.5, -1), strength=3.0))


def framed(scene, width=48, height=36):
    scene.camera = core.Camera.look_at(eye=(0, -5, 3), target=(0, 0, 0.8), width=width,
                                       height=height)
    return scene


def test_total_internal_reflection_at_45_degrees_inside_glass():
    """Inside glass at 45° light cannot leave (critical angle 41.8°): reflectance 1 and no
    transmitted ray, or light appears out of nowhere."""
    cos45 = np.array([math.cos(math.radians(45))])
    eta = np.array([1.0 / 1.5])
    assert total_internal_reflection(cos45, eta)[0]
    assert fresnel_dielectric(cos45, eta)[0] == 1.0
    # The same inside a render: a camera inside a glass block looks up at its top face at
    # 45°; every camera ray is reflected, none refracted.
    scene = core.Scene()
    add_box(scene, (0, 0, 0), (40, 40, 2), core.Material(**GLASS))
    scene.camera = core.Camera(position=(0, 0, 0), forward=(0, 1, 1), up=(0, 0, 1),
                               fov_y=2.0, width=8, height=8)
    result = render(scene, max_depth=1)
    assert result.stats["rays"]["refraction"] == 0
    assert result.stats["rays"]["reflection"] == 64


def test_fresnel_at_40_degrees_inside_glass():
    """Exact Fresnel just below the critical angle: 0.2453 (Schlick would give 0.112)."""
    cos40 = np.array([math.cos(math.radians(40))])
    assert fresnel_dielectric(cos40, np.array([1 / 1.5]))[0] == pytest.approx(0.2453, abs=1e-4)


def test_ior_1_object_is_invisible():
    """A clear object of IOR 1 bends nothing and reflects nothing: the image must equal
    the image without it."""
    with_sphere, without = core.Scene(), core.Scene()
    for scene in (with_sphere, without):
        checker_floor(scene)
        framed(scene)
    with_sphere.add_sphere((0, 0, 1), 1.0, core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1),
                                                         ior=1.0))
    a = render(with_sphere, samples=4).image
    b = render(without, samples=4).image
    assert np.abs(a[..., :3] - b[..., :3]).max() <= 1e-6


def test_glass_sphere_in_a_white_world_has_no_dark_ring_or_dots():
    """Lossless glass under a uniform sky must look uniform: every path ends in the sky
    with weights F + (1 − F) = 1. A misplaced offset or a wrong TIR test shows as a dark
    ring at the rim or black dots."""
    scene = core.Scene()
    scene.world = core.World(color=(1, 1, 1))
    scene.add_sphere((0, 0, 0), 1.0, core.Material(**GLASS, ambient=(0, 0, 0)))
    scene.camera = core.Camera.look_at(eye=(0, -4, 0), target=(0, 0, 0), fov_y=35.0,
                                       width=48, height=48)
    image = render(scene, samples=4, max_depth=24, cutoff=0.0).image[..., 0]
    assert image.min() > 0.97 and image.max() <= 1.0 + 1e-6


def test_flipped_normals_and_winding_give_the_same_image():
    """Inside and outside come from the medium stack, not from the winding: a glass mesh
    with every triangle and normal flipped must render exactly like the original."""
    images = []
    for flip in (False, True):
        scene = core.Scene()
        checker_floor(scene)
        add_mesh_sphere(scene, (0, 0, 1), 1.0, core.Material(**GLASS), flip=flip)
        images.append(render(framed(scene), samples=2, max_depth=8).image)
    assert np.abs(images[0] - images[1]).max() <= 1e-6


def test_glass_holding_water_refracts_with_the_media_on_either_side():
    """Nested media: entering water inside glass bends by 1.33/1.5, leaving it by 1.5/1.33,
    and leaving the glass by 1/1.5. Without a stack the ray leaving the water would
    believe it was back in air."""
    ior = np.array([1.5, 1.33])         # material 0: glass, 1: water
    media = Media.holding(1)
    steps = []
    for material in (0, 1, 1, 0):
        n_here, n_beyond, media = media.crossing(np.array([material]), ior)
        steps.append((n_here[0], n_beyond[0]))
    assert steps == [(1.0, 1.5), (1.5, 1.33), (1.33, 1.5), (1.5, 1.0)]


def test_index_matched_concentric_spheres_1e5_apart_look_like_one():
    """Two glass spheres 1e-5 apart, same IOR: the inner interface separates glass from
    glass, so it must neither bend nor reflect, nor use up depth. A medium-less tracer sees
    a thin air shell there, with total internal reflection at the rim. (One rim pixel in
    a thousand may differ: its shadow ray grazes the spheres 1e-5 apart.)"""
    images = []
    for shells in ((1.0,), (1.0, 1.0 - 1e-5)):
        scene = core.Scene()
        checker_floor(scene)
        for radius in shells:
            scene.add_sphere((0, 0, 1), radius, core.Material(**GLASS))
        # Opaque shadows: a shadow ray through the rim that meets one shell and misses
        # the other 1e-5 inside is a second, legitimate source of rim pixels that differ.
        images.append(render(framed(scene), samples=2, max_depth=10, cutoff=0.0,
                             transmissive_shadows="opaque").image)
    diff = np.abs(srgb(images[0]) - srgb(images[1])).max(axis=2)
    assert (diff > 1 / 255).mean() <= 1e-3 and diff.max() <= 3 / 255


def test_camera_inside_a_glass_sphere_sees_out_through_it():
    """A camera inside glass starts in glass: looking out at an angle beyond 41.8° to the
    surface normal it must see total internal reflection, and every pixel stays finite."""
    scene = core.Scene()
    scene.world = core.World(color=(0.5, 0.5, 0.5))
    scene.add_sphere((0, 0, 0), 1.0, core.Material(**GLASS, ambient=(0, 0, 0)))
    # From 0.8 off centre the view spans rays leaving along the radius (straight out)
    # to rays meeting the surface at 53° (trapped).
    scene.camera = core.Camera(position=(0.8, 0, 0), forward=(1, 1, 0), up=(0, 0, 1),
                               fov_y=90.0, width=24, height=24)
    result = render(scene, max_depth=1)
    rays = result.stats["rays"]
    assert 0 < rays["refraction"] < rays["camera"]      # some rays are trapped: TIR
    assert np.all(np.isfinite(result.image))
    assert result.stats["plan"]["refraction"]


def test_mirror_corridor_equals_the_geometric_series():
    """Between two facing mirrors of reflectance r that glow e, a ray gathers
    e·(1 + r + … + r^D) over D bounces: off-by-one depths and leaked rays show here."""
    r, e, depth = 0.8, 0.1, 12
    scene = core.Scene()
    wall = core.Material(diffuse=(0, 0, 0), reflect=(r, r, r), emission=(e, e, e))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall)
    scene.add_plane(point=(0, 0, 1), normal=(0, 0, -1), material=wall)
    scene.camera = core.Camera(position=(0, 0, 0.5), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=1.0, width=4, height=4)
    image = render(scene, max_depth=depth, cutoff=0.0).image[..., 0]
    assert np.allclose(image, e * (1 - r ** (depth + 1)) / (1 - r), rtol=1e-6)


def test_low_poly_smooth_mirror_sphere_has_no_black_pixels():
    """Interpolated normals on a coarse mesh tilt mirror rays below the surface near the
    silhouette; uncorrected, they hit the sphere itself and come back black."""
    scene = core.Scene()
    scene.world = core.World(color=(1, 1, 1))
    add_mesh_sphere(scene, (0, 0, 0), 1.0, core.Material(diffuse=(0, 0, 0),
                                                        reflect=(0.9, 0.9, 0.9),
                                                        ambient=(0, 0, 0)),
                    segments=8, rings=4)
    scene.camera = core.Camera.look_at(eye=(0, -4, 0.3), target=(0, 0, 0), fov_y=35.0,
                                       width=48, height=48)
    result = render(scene, samples=1, max_depth=4)
    on_sphere = result.image[..., 3] == 1.0
    assert on_sphere.sum() > 300
    assert result.image[on_sphere][:, 0].min() >= 0.9 * 0.9 - 1e-6


def _spawn_at_a_tilted_inner_silhouette(stages_class, geometry_class):
    """One ray inside glass meeting the surface at 60° where the shading normal is tilted
    20° against it: about the shading normal it would refract, but that direction leaves
    on the ray's own side of the flat surface, which reflects totally."""
    from core.wavefront.media import Media
    from core.wavefront.plan import make_plan
    from core.wavefront.rays import Branch, RayBatch, RayKind
    from core.reference.shading import ShadingPoints
    scene = core.Scene()
    glass = scene.add_material(core.Material(**GLASS))
    scene.add_sphere((0, 0, -5), 1.0, glass)
    scene.camera = core.Camera.look_at(eye=(0, -5, 0), target=(0, 0, 0), width=4, height=4)
    settings = core.RenderSettings()
    stages = stages_class(scene, settings, geometry_class(scene), make_plan(scene, settings),
                          (0, 0, 4, 4))
    th, tilt = np.radians(60), np.radians(-20)
    d = np.array([[np.sin(th), 0.0, -np.cos(th)]])
    ng = np.array([[0.0, 0.0, 1.0]])
    ns = np.array([[np.sin(tilt), 0.0, np.cos(tilt)]])
    rays = RayBatch(np.zeros((1, 3)), d, np.full(1, np.inf), np.ones((1, 3)), np.zeros(1, int),
                    np.zeros(1, np.uint64), np.zeros(1, np.int32),
                    np.full(1, Branch.DIRECT, np.int8), np.full(1, RayKind.CAMERA, np.int8),
                    Media.holding(1, [glass]))
    sp = ShadingPoints(p=np.zeros((1, 3)), ng=ng, ns=ns, wo=-d, material=np.array([glass]),
                       albedo=np.zeros((1, 3)), object_id=np.zeros(1, np.int32))
    return stages.spawn(rays, sp)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_a_tilted_inner_silhouette_reflects_everything_instead_of_a_grazing_ray(backend):
    """Issue 14's specks on glass edges: the refracted ray fell back to the flat normal
    under total internal reflection, left along the surface with the refracted weight,
    and showed the sky or a neighbour triangle in one pixel. Now all of it reflects."""
    from core.reference.accel import Geometry
    from core.kernels.compiled import CompiledGeometry, NumbaStages
    from core.reference.stages import NumpyStages
    pair = {"numpy": (NumpyStages, Geometry), "numba": (NumbaStages, CompiledGeometry)}
    children = _spawn_at_a_tilted_inner_silhouette(*pair[backend])
    assert len(children) == 1 and children.kind[0] == core.wavefront.rays.RayKind.REFLECTION
    assert np.allclose(children.beta, 1.0)              # the whole transmitted weight
    assert children.d[0] @ np.array([0.0, 0.0, 1.0]) > 0.1   # well off the surface
