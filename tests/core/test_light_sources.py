"""Emissive meshes as lights, lights seen by rays, and the light sampler: known answers,
the two back ends against each other, and the sampler's error against a reference."""
import math

import numpy as np
import pytest

import core
from core.scene.emitters import emissive_triangles, scene_lights
from core.wavefront.plan import make_plan
from core.sampling import dimension_salt, sobol_light_samples
from core.wavefront.seen_lights import radiance as seen_light_radiance
from core_helpers import top_down_camera
from test_backends import both, close, hits_of, random_rays, random_scene

BACKENDS = ["numpy", "numba"]
ALBEDO = 0.8


@pytest.fixture(params=BACKENDS)
def backend(request, monkeypatch):
    monkeypatch.setenv("WHITTED_BACKEND", request.param)
    return request.param


def square(side, z, flip=False):
    h = side / 2
    verts = [[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]]
    tris = [[0, 2, 1], [0, 3, 2]] if flip else [[0, 1, 2], [0, 2, 3]]
    return verts, tris


def emitter_over_floor(strength=5.0, flip=False, camera=None):
    scene = core.Scene()
    grey = scene.add_material(core.Material(diffuse=(ALBEDO,) * 3))
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(strength,) * 3))
    scene.add_mesh(*square(4.0, 0.0), material=grey)
    scene.add_mesh(*square(1.0, 1.0, flip), material=glow)
    scene.camera = camera or core.Camera.look_at(eye=(1.2, 0, 3), target=(1.2, 0, 0),
                                                 up=(0, 1, 0), fov_y=0.2, width=4, height=4)
    return scene


def square_form_factor_radiance(L, side, h, x):
    """Radiance of a Lambert floor point at (x, 0, 0) under a square emitter of radiance L,
    side `side`, centred at height h: ρ/π · π L · F, F summed over corner rectangles."""
    def corner(a, b):
        A, B = abs(a) / h, abs(b) / h
        f = (A / math.hypot(1, A) * math.atan(B / math.hypot(1, A))
             + B / math.hypot(1, B) * math.atan(A / math.hypot(1, B))) / (2 * math.pi)
        return math.copysign(1, a) * math.copysign(1, b) * f
    s = side / 2
    F = corner(s - x, s) - corner(-s - x, s) - corner(s - x, -s) + corner(-s - x, -s)
    return ALBEDO * L * F


@pytest.mark.parametrize("flip, picking", [(False, "tree"), (True, "tree"), (False, "power")])
def test_an_emissive_square_lights_the_floor_as_the_form_factor_says(backend, flip, picking):
    # Cycles' emission is two-sided (a flipped plane measured the same), so is Whitted's.
    image = core.render(emitter_over_floor(flip=flip),
                        core.RenderSettings(samples=16, area_samples=64, threads=1,
                                            mesh_light_picking=picking)).image
    expected = square_form_factor_radiance(5.0, 1.0, 1.0, 1.2)
    assert image[..., :3].mean() == pytest.approx(expected, rel=2e-3)


def test_the_plan_lists_the_emissive_triangles_and_says_when_nothing_lights():
    plan = make_plan(emitter_over_floor(), core.RenderSettings())
    assert plan.emissive_triangles == 2 and plan.lit_lights == [0]
    assert "2 emissive triangles" in plan.summary()
    dark = emitter_over_floor(strength=0.0)
    assert emissive_triangles(dark) is None
    assert "no lights and no emissive meshes" in make_plan(dark, core.RenderSettings()).summary()
    dark.add_sphere((0, 0, 3), 0.5, core.Material(emission=(1, 1, 1)))
    assert "1 emissive sphere or plane glows but lights nothing" in \
        make_plan(dark, core.RenderSettings()).summary()


def test_a_mesh_light_picks_triangles_by_area_times_radiance():
    corners = np.array([square(1.0, 0.0)[0][i] for i in (0, 1, 2, 0, 2, 3)]).reshape(2, 3, 3)
    light = core.scene.emitters.MeshLight(corners, np.array([[1.0, 1, 1], [3.0, 3, 3]]))
    t, u = light.pick(np.linspace(0, 1, 4000, endpoint=False))
    assert np.mean(t == 1) == pytest.approx(0.75, abs=1e-3)
    assert 0 <= u.min() and u.max() < 1


def mesh_light_pair(sampler):
    scene = random_scene(1)
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(2.0, 1.0, 0.5)))
    verts, tris = square(1.5, 3.0)
    scene.add_mesh(verts, tris, material=glow)
    # Both face the camera, so that camera rays see them.
    scene.add_light(core.AreaLight(position=(-0.8, 1.0, 1.8), direction=(0, -1, 0),
                                   size_x=0.8, power=300.0, visible_camera=True))
    scene.add_light(core.SpotLight(position=(1, -1, 2), direction=(-0.2, -1, 0.1), power=200,
                                   radius=0.3, blend=0.5, visible_camera=True))
    return both(scene, core.RenderSettings(area_samples=6, light_sampler=sampler))


@pytest.mark.parametrize("sampler", ["sobol", "jitter"])
def test_the_back_ends_agree_on_mesh_lights_and_both_samplers(sampler):
    ref, fast = mesh_light_pair(sampler)
    rays, hits = hits_of(ref, random_rays(ref, 1500, 3))
    sp = ref.surface(rays, hits)
    assert isinstance(ref.lights[-1], core.scene.emitters.MeshLight)
    for li in range(len(ref.lights)):
        a, b = ref.direct_light(sp, rays, li, 0), fast.direct_light(sp, rays, li, 0)
        assert len(a) == len(b)
        assert len(a) > 0 or li < len(ref.lights) - 1     # the mesh light lights something
        ia, ib = np.lexsort((a.d[:, 0], a.sample)), np.lexsort((b.d[:, 0], b.sample))
        for name in ("o", "d", "tmax", "L", "sample"):
            close(getattr(a, name)[ia], getattr(b, name)[ib])


def test_the_back_ends_agree_on_lights_seen_by_rays():
    ref, fast = mesh_light_pair("sobol")
    n = len(ref.scene.lights)
    assert {n - 2, n - 1} <= set(ref.plan.seen_lights)     # the area light and the spot
    rays = ref.camera_rays(np.arange(ref.camera.width * ref.camera.height), 2)
    hits = ref.intersect(rays)
    a, b = ref._seen_radiance(rays, hits), fast._seen_radiance(rays, hits)
    n = len(ref.scene.lights)
    for li in (n - 2, n - 1):
        light = ref.lights[li]
        assert np.any(np.isclose(a, seen_light_radiance(light)).all(axis=1)), type(light)
    close(a, b)


def test_sobol_light_samples_are_the_same_in_both_back_ends_and_stratified_per_pixel():
    from core.kernels.random import sobol_light_sample
    salts = dimension_salt(20), dimension_salt(21)
    spp, count = 4, 16
    keys = np.repeat(np.uint64(7 * spp) + np.arange(spp, dtype=np.uint64), count)
    which = np.tile(np.arange(count), spp)
    u1, u2 = sobol_light_samples(keys, which, count, *salts)
    compiled = np.array([sobol_light_sample(k, int(j), count, *map(np.uint64, salts))
                         for k, j in zip(keys, which)])
    assert np.array_equal(compiled, np.stack([u1, u2], axis=1))
    # The pixel's 64 points (all its camera samples together) are a (0, 6, 2)-net: one
    # point in each of the 64 cells of every elementary grid 1×64, 2×32, …, 64×1.
    for k in range(7):
        cells = np.floor(u1 * 2 ** k) * 2 ** (6 - k) + np.floor(u2 * 2 ** (6 - k))
        assert len(np.unique(cells)) == 64


def soft_shadow_scene():
    scene = core.Scene()
    grey = scene.add_material(core.Material(diffuse=(ALBEDO,) * 3))
    scene.add_plane((0, 0, 0), (0, 0, 1), grey)
    scene.add_sphere((0, 0, 0.6), 0.5, grey)
    scene.add_light(core.AreaLight(position=(0.4, 0.2, 2.0), size_x=1.5, power=400.0))
    scene.camera = top_down_camera(size=3.0, pixels=24)
    return scene


def test_sobol_light_samples_have_less_error_than_the_jittered_grid():
    scene = soft_shadow_scene()
    reference = core.render(scene, core.RenderSettings(samples=16, area_samples=256,
                                                       threads=1)).image[..., 0]
    rmse = {}
    for sampler in ("jitter", "sobol"):
        errors = []
        for seed in range(3):
            image = core.render(scene, core.RenderSettings(
                samples=4, area_samples=4, threads=1, seed=seed, light_sampler=sampler)).image
            errors.append(np.sqrt(np.mean((image[..., 0] - reference) ** 2)))
        rmse[sampler] = np.mean(errors)
    assert rmse["sobol"] < 0.8 * rmse["jitter"], rmse


def mirror_under_area_light(**visibility):
    scene = core.Scene()
    mirror = scene.add_material(core.Material(diffuse=(0, 0, 0), specular=(0, 0, 0),
                                              reflect=(1, 1, 1)))
    scene.add_plane((0, 0, 0), (0, 0, 1), mirror)
    scene.add_light(core.AreaLight(position=(0, 0, 2), direction=(0, 0, -1), size_x=1.0,
                                   size_y=0.6, shape="RECTANGLE", power=100.0, **visibility))
    scene.camera = top_down_camera(size=2.0, pixels=20, height=5.0)
    return scene


def test_a_mirror_shows_an_area_light_with_its_shape_and_radiance(backend):
    image = core.render(mirror_under_area_light(), core.RenderSettings(samples=1)).image
    lit = image[..., 0] > 0
    # 1 m × 0.6 m of a 2 m × 2 m view: 10 × 6 of 20 × 20 pixels, radiance P/(π·A).
    assert lit.sum() == 60 and lit[:, 10].sum() == 6 and lit[10].sum() == 10
    assert image[lit][:, :3] == pytest.approx(100.0 / (math.pi * 0.6), rel=1e-6)


def test_ray_visibility_switches_hide_the_light(backend):
    hidden = core.render(mirror_under_area_light(visible_glossy=False),
                         core.RenderSettings(samples=1)).image
    assert hidden[..., :3].max() == 0
    scene = mirror_under_area_light(visible_camera=True, visible_glossy=False)
    scene.camera = core.Camera(position=(0, 0, 4), forward=(0, 0, -1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=2.0, width=20, height=20)
    # From above the camera sees the light's back: one-sided, so nothing.
    assert core.render(scene, core.RenderSettings(samples=1)).image[..., :3].max() == 0


@pytest.mark.parametrize("visible_camera", [False, True])
def test_through_a_transparent_sheet_the_camera_switch_still_decides(backend, visible_camera):
    # Cycles keeps a ray that crossed a Transparent BSDF a camera ray.
    scene = core.Scene()
    sheet = scene.add_material(core.Material(diffuse=(0, 0, 0), specular=(0, 0, 0),
                                             transmit=(1, 1, 1), ior=1.0))
    scene.add_plane((0, 0, 1), (0, 0, 1), sheet)
    scene.add_light(core.AreaLight(position=(0, 0, 2), direction=(0, 0, -1), size_x=1.0,
                                   power=100.0, visible_camera=visible_camera))
    scene.camera = core.Camera(position=(0, 0, -1), forward=(0, 0, 1), up=(0, 1, 0),
                               projection="orthographic", ortho_height=2.0, width=8, height=8)
    image = core.render(scene, core.RenderSettings(samples=1)).image
    expected = 100.0 / math.pi if visible_camera else 0.0
    assert image[4, 4, 0] == pytest.approx(expected, rel=1e-6)


def test_a_point_light_with_a_radius_is_a_sphere_of_its_radiance(backend):
    scene = core.Scene()
    scene.add_light(core.PointLight(position=(0, 0, 0), power=100.0, radius=0.5,
                                    visible_camera=True))
    scene.camera = core.Camera.look_at(eye=(0, 0, -3), target=(0, 0, 0), up=(0, 1, 0),
                                       fov_y=40, width=16, height=16)
    image = core.render(scene, core.RenderSettings(samples=1)).image
    # Cycles 4.5 measured 10.132118 at the centre and across the disk.
    assert image[8, 8, 0] == pytest.approx(100 / (4 * math.pi ** 2 * 0.25), rel=1e-6)
    assert image[0, 0, 0] == 0


def test_scene_lights_put_the_mesh_light_last():
    scene = emitter_over_floor()
    scene.add_light(core.PointLight(position=(0, 0, 3)))
    lights = scene_lights(scene)
    assert len(lights) == 2 and isinstance(lights[1], core.scene.emitters.MeshLight)
