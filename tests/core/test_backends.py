"""The compiled back end against the NumPy reference: stage by stage on random batches,
and on whole renders of every bundled scene (radiance within 1e-6, the same rays)."""
import math
import os

import numpy as np
import pytest

import core
from core.reference.accel import Geometry
from core.scene.generators import uv_sphere
from core.kernels.compiled import CompiledGeometry, NumbaStages
from core.wavefront.plan import make_plan
from core.reference.stages import NumpyStages
from core.integrator.warmup import warm_scene
from core_helpers import ROOT

RTOL = 1e-6


def both(scene, settings=None):
    """The same scene's stages on each back end."""
    settings = settings or core.RenderSettings()
    plan = make_plan(scene, settings)
    window = (0, 0, scene.camera.width, scene.camera.height)
    return (NumpyStages(scene, settings, Geometry(scene, settings.offset_epsilon), plan,
                        window),
            NumbaStages(scene, settings, CompiledGeometry(scene, settings.offset_epsilon), plan,
                        window))


def close(a, b, rtol=1e-9):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    assert a.shape == b.shape
    assert np.allclose(a, b, rtol=rtol, atol=rtol), np.abs(a - b).max()


def close_but_facet_edges(a, b, rtol=RTOL):
    """close(), except on the few values a shadow ray that passes within float32 steps of
    a facet's edge changes: the compiled kernel lists a ray's triangles from its first
    origin, the reference asks again from each moved origin, and the two can cross
    neighbouring facets (test_shadows_through_many_glass_layers_agree). One value in
    2000 may be off, by 1e-4 at most."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    assert a.shape == b.shape
    apart = ~np.isclose(a, b, rtol=rtol, atol=rtol)
    assert apart.sum() <= a.size // 2000, (apart.sum(), np.abs(a - b).max())
    close(a[apart], b[apart], 1e-4)


def random_scene(seed):
    rng = np.random.default_rng(seed)
    scene = warm_scene()
    vertices, triangles, normals, uvs = uv_sphere(center=rng.normal(size=3), radius=0.7,
                                                  segments=12, rings=8)
    photo = scene.add_material(core.Material(
        specular=0.3, texture=core.ImageTexture(pixels=rng.uniform(0, 1, (7, 5, 3)))))
    scene.add_mesh(vertices, triangles, material=photo, normals=normals, uvs=uvs)
    scene.camera = core.Camera.look_at(eye=(0.3, -5, 2.5), target=(0, 0, 0.8), width=40,
                                       height=30, fov_y=60)
    return scene


def random_rays(stages, n, seed):
    rng = np.random.default_rng(seed)
    rays = stages.camera_rays(np.arange(stages.camera.width * stages.camera.height), 2)
    pick = rng.integers(0, len(rays), n)
    rays = rays.take(pick)
    rays.beta = rng.uniform(0.0, 1.0, (n, 3))
    rays.sample = np.arange(n)
    return rays


@pytest.fixture(scope="module", params=[0, 1, 2])
def pair(request):
    scene = random_scene(request.param)
    settings = core.RenderSettings(area_samples=5, cutoff=1e-3)
    return both(scene, settings), request.param


def hits_of(stages, rays):
    hits = stages.intersect(rays)
    found = np.flatnonzero(hits.found)
    return rays.take(found), hits.take(found)


def test_camera_rays_agree(pair):
    (ref, fast), _ = pair
    for spp, stage in ((1, 0), (4, 0), (3, 2)):
        a = ref.camera_rays(np.arange(50, 900, 7), spp, stage)
        b = fast.camera_rays(np.arange(50, 900, 7), spp, stage)
        close(a.o, b.o), close(a.d, b.d), close(a.tmax, b.tmax)
        assert np.array_equal(a.key, b.key)


def test_intersection_and_occlusion_agree(pair):
    (ref, fast), seed = pair
    rays = random_rays(ref, 3000, seed)
    a, b = ref.intersect(rays), fast.intersect(rays)
    assert np.array_equal(a.kind, b.kind) and np.array_equal(a.index, b.index)
    close(a.t, b.t)
    tmax = np.where(np.isfinite(a.t), a.t * 0.999, 50.0)
    assert np.array_equal(ref.geometry.occluded(rays.o, rays.d, tmax),
                          fast.geometry.occluded(rays.o, rays.d, tmax))


def test_surfaces_agree(pair):
    (ref, fast), seed = pair
    rays, hits = hits_of(ref, random_rays(ref, 3000, seed))
    a, b = ref.surface(rays, hits), fast.surface(rays, hits)
    for name in ("p", "ng", "ns", "albedo"):
        close(getattr(a, name), getattr(b, name))
    assert np.array_equal(a.material, b.material)
    assert np.array_equal(a.object_id, b.object_id)


@pytest.mark.parametrize("generation", [0, 2])
def test_direct_light_of_every_light_kind_agrees(pair, generation):
    (ref, fast), seed = pair
    rays, hits = hits_of(ref, random_rays(ref, 2000, seed))
    sp = ref.surface(rays, hits)
    for li in range(len(ref.scene.lights)):
        a, b = ref.direct_light(sp, rays, li, generation), fast.direct_light(sp, rays, li,
                                                                              generation)
        assert len(a) == len(b) > 0
        # The reference groups samples by count; compare in one order.
        ia = np.lexsort((a.d[:, 0], a.sample))
        ib = np.lexsort((b.d[:, 0], b.sample))
        for name in ("o", "d", "tmax", "L", "sample", "branch"):
            close(getattr(a, name)[ia], getattr(b, name)[ib])
        ref.trace_shadows(a), fast.trace_shadows(b)
        close(a.L.sum(axis=0), b.L.sum(axis=0))


def test_spawned_rays_agree(pair):
    (ref, fast), seed = pair
    rays, hits = hits_of(ref, random_rays(ref, 3000, seed))
    rays.depth = np.random.default_rng(seed).integers(0, 3, len(rays)).astype(np.int32)
    sp = ref.surface(rays, hits)
    a, b = ref.spawn(rays, sp), fast.spawn(rays, sp)
    assert len(a) == len(b) > 0
    for name in ("o", "d", "beta"):
        close(getattr(a, name), getattr(b, name))
    for name in ("sample", "key", "depth", "branch", "kind"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.media.stack, b.media.stack)


def render_with(backend, monkeypatch, scene, settings):
    monkeypatch.setenv("WHITTED_BACKEND", backend)
    result = core.render(scene, settings)
    assert result.stats["backend"] == backend
    return result


def bundled_scenes():
    for name in ("three_spheres", "glass_stack", "terrain"):
        scene = core.load_scene(ROOT / "scenes" / f"{name}.json")
        scene.camera = scene.camera.with_resolution(96, 54)
        yield name, scene
    yield "every stage", random_scene(3)
    yield "rough metal", rough_metal_scene()


def rough_metal_scene():
    """GGX highlights of every light kind on rough metal and a rough dielectric layer,
    single- and multiscatter."""
    scene = core.Scene()
    metal = scene.add_material(core.Material(diffuse=0, reflect=(0.9, 0.6, 0.3),
                                             roughness=0.5, multiscatter=(0.9, 0.6, 0.3)))
    coated = scene.add_material(core.Material(diffuse=0.2, fresnel_reflect=1, ior=1.45,
                                              roughness=0.3))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=metal)
    scene.add_sphere(center=(0, 0, 0.6), radius=0.6, material=coated)
    scene.add_light(core.PointLight(position=(1.5, -1, 2), power=150))
    scene.add_light(core.SpotLight(position=(-1.5, -1, 2), direction=(0.5, 0.3, -1),
                                   power=150, radius=0.1))
    scene.add_light(core.SunLight(direction=(0.3, 0.8, -1), strength=2))
    scene.add_light(core.AreaLight(position=(0, 1.5, 2), size_x=0.6, power=100))
    scene.camera = core.Camera.look_at(eye=(0, -4, 2), target=(0, 0, 0.4), width=48,
                                       height=32)
    return scene


@pytest.mark.parametrize("name,scene", list(bundled_scenes()), ids=lambda v: v
                         if isinstance(v, str) else "")
def test_whole_renders_agree(name, scene, monkeypatch):
    settings = core.RenderSettings(samples=2, adaptive_threshold=0.05, max_samples=8,
                                   area_samples=4, threads=2)
    a = render_with("numpy", monkeypatch, scene, settings)
    b = render_with("numba", monkeypatch, scene, settings)
    assert a.stats["rays"] == b.stats["rays"]
    close_but_facet_edges(a.image, b.image)
    for key in a.passes:
        close_but_facet_edges(a.passes[key], b.passes[key])


def test_forcing_an_unknown_backend_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("WHITTED_BACKEND", "fortran")
    with pytest.raises(RuntimeError, match="WHITTED_BACKEND must be one of"):
        core.render(random_scene(0), core.RenderSettings(samples=1))


def test_fresnel_models_agree():
    from core.kernels.fresnel import EXACT, SCHLICK, fresnel
    from core.optics import fresnel_dielectric, fresnel_schlick
    cos = np.linspace(0, 1, 101)
    for eta in (1 / 1.5, 1.0, 1.33, 2.4):
        etas = np.full_like(cos, eta)
        close([fresnel(c, eta, EXACT) for c in cos], fresnel_dielectric(cos, etas))
        close([fresnel(c, eta, SCHLICK) for c in cos], fresnel_schlick(cos, etas))
    assert math.isclose(fresnel(1.0, 1.5, EXACT), 0.04)


def test_without_numba_the_numpy_back_end_renders_and_says_why(monkeypatch, capsys):
    from core.integrator import backend
    monkeypatch.delenv("WHITTED_BACKEND", raising=False)
    monkeypatch.setitem(backend._state, "probed", True)
    monkeypatch.setitem(backend._state, "numba_error", "ImportError: no module named numba")
    monkeypatch.setitem(backend._state, "warned", False)
    result = core.render(random_scene(0), core.RenderSettings(samples=1))
    assert result.stats["backend"] == "numpy"
    assert "Numba is not usable (ImportError" in result.stats["backend_warning"]
    assert "NumPy back end" in capsys.readouterr().err


@pytest.mark.parametrize("counts", ["numpy", "numba"])
def test_light_samples_follow_the_throughput_below_the_camera_hit(counts):
    from core.kernels.light import sample_counts as compiled
    from core.reference.shading import sample_counts as reference
    sample_counts = reference if counts == "numpy" else compiled
    beta = np.array([[1.0, 1.0, 1.0], [0.25, 0.1, 0.0], [0.01, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert sample_counts(beta, 0, 16, True).tolist() == [16, 16, 16, 16]   # camera hits
    assert sample_counts(beta, 2, 16, True).tolist() == [16, 4, 1, 1]       # at least one
    assert sample_counts(beta, 2, 16, False).tolist() == [1, 1, 1, 1]       # a point light


def test_a_dim_mirror_traces_fewer_area_light_samples(monkeypatch):
    """Shadow rays from a mirror's reflection: area_samples per hit if the mirror is bright,
    about area_samples x its reflectance if it is dim."""
    def shadow_rays(reflectance):
        scene = core.Scene()
        floor = scene.add_material(core.Material(diffuse=0.8))
        mirror = scene.add_material(core.Material(diffuse=0.0, reflect=reflectance))
        scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
        scene.add_sphere(center=(0, 0, 1), radius=1, material=mirror)
        scene.add_light(core.AreaLight(position=(0, -3, 4), size_x=1, power=500))
        scene.camera = core.Camera.look_at(eye=(0, -6, 1), target=(0, 0, 1), width=32,
                                           height=24, fov_y=25)
        return core.render(scene, core.RenderSettings(samples=1, area_samples=16,
                                                      cutoff=0.0)).stats["rays"]
    bright, half, dim = shadow_rays(1.0), shadow_rays(0.5), shadow_rays(0.125)
    assert bright["reflection"] == dim["reflection"] > 0
    # Each lit hit seen in the mirror takes 16, 8 and 2 samples; the camera's own hits
    # take 16 in all three renders.
    assert (bright["shadow"] - half["shadow"]) * 6 == (half["shadow"] - dim["shadow"]) * 8 > 0


def test_neighbour_contrast_agrees():
    from core.wavefront.adaptive import neighbour_contrast
    from core.kernels.film import neighbour_contrast as compiled
    rgba = np.random.default_rng(5).uniform(-0.2, 1.3, (37 * 23, 4)).astype(np.float32)
    for threshold in (0.05, 0.5, 0.9):
        assert np.array_equal(neighbour_contrast(rgba, 37, 23, threshold),
                              compiled(rgba, 37, 23, threshold))


@pytest.mark.parametrize("mode", ["filtered", "opaque"])
def test_shadows_through_many_glass_layers_agree(mode):
    """Geometry.transmittance, compiled in one call (core/kernels/trace.py), against the
    reference layer by layer: shadow rays from the camera across the glass stack. The
    kernel lists a ray's triangles in one traversal from its first origin, the reference
    asks again from each moved origin; a ray that passes within float32 steps of an edge
    of the tessellated ball can then cross the neighbouring facet (1 of these 2000 rays,
    0.5 % apart), so all but 1 in 400 must agree to 1e-9 and the rest to 2 %."""
    scene = core.load_scene(ROOT / "scenes" / "glass_stack.json")
    scene.camera = scene.camera.with_resolution(40, 24)
    ref, fast = both(scene, core.RenderSettings(transmissive_shadows=mode))
    rng = np.random.default_rng(5)
    # From behind the three slabs towards the key light: up to six glass interfaces, and
    # the glass ball, the mirrors and the floor on some of the way.
    o = np.column_stack([rng.uniform(-1.3, 1.3, 2000), np.full(2000, 0.5),
                         rng.uniform(0.05, 2.8, 2000)])
    to_light = np.array([3.0, -4.0, 5.0]) - o
    tmax = np.linalg.norm(to_light, axis=1)
    d = to_light / tmax[:, None]
    for max_layers in (64, 1, 3):
        a = ref.geometry.transmittance(o, d, tmax, ref._shadow_filter(len(o)), max_layers)
        b = fast.geometry.transmittance(o, d, tmax, fast._shadow_filter(len(o)), max_layers)
        apart = ~np.isclose(a, b, rtol=1e-9, atol=1e-9).all(axis=1)
        assert apart.sum() <= len(o) // 400, np.nonzero(apart)[0]
        close(a[apart], b[apart], rtol=0.02)
        if mode == "filtered" and max_layers == 64:
            crossed = (a.max(axis=1) > 0) & (a.max(axis=1) < 0.9)
            assert crossed.sum() > 500, "too few rays cross glass for the check to mean much"


def test_the_compiled_back_end_is_the_one_rendering_where_numba_is_installed():
    """A kernel that fails to compile makes every render fall back to NumPy, with only a
    line in the report: the suite's compiled run must fail then, not pass on NumPy."""
    if os.environ.get("WHITTED_BACKEND") == "numpy":
        pytest.skip("the NumPy run of the suite")
    result = core.render(random_scene(0), core.RenderSettings(samples=1))
    assert result.stats["backend"] == "numba", result.stats["backend_warning"]
