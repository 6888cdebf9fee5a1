"""Cycles' data passes of the first hit (core/wavefront/data_passes.py): Mist, Object and
Material Index, UV, AO; known answers, and both back ends agreeing."""
import numpy as np
import pytest

import core
from core_helpers import pixel_centres_on_floor, top_down_camera
from test_backends import close, render_with

FALLOFFS = {"linear": 1.0, "quadratic": 2.0, "inverse_quadratic": 0.5}


def render(scene, passes, **kw):
    kw.setdefault("threads", 1)
    kw.setdefault("samples", 1)
    return core.render(scene, core.RenderSettings(**kw), passes=list(passes))


def floor_scene(**world):
    scene = core.Scene()
    scene.world = core.World(**world)
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material())
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    return scene


@pytest.mark.parametrize("falloff", sorted(FALLOFFS))
def test_mist_of_a_floor_at_a_known_distance(falloff):
    # 5 from the camera, the ramp from 2 over 8: (5 - 2) / 8 = 0.375, then the falloff
    scene = floor_scene(mist_start=2.0, mist_depth=8.0, mist_falloff=falloff)
    mist = render(scene, ["mist"]).passes["mist"]
    assert np.allclose(mist, 0.375 ** FALLOFFS[falloff], atol=1e-6)


def test_mist_is_0_before_start_1_past_start_plus_depth_and_1_on_the_sky():
    near = render(floor_scene(mist_start=6.0, mist_depth=1.0), ["mist"]).passes["mist"]
    far = render(floor_scene(mist_start=0.0, mist_depth=4.0), ["mist"]).passes["mist"]
    assert np.all(near == 0.0) and np.allclose(far, 1.0)
    sky = floor_scene(mist_start=0.0, mist_depth=100.0, mist_falloff="linear")
    sky.planes.clear()
    sky.add_sphere((0, 0, 0), 1.0, core.Material())
    mist = render(sky, ["mist"]).passes["mist"]
    assert mist[0, 0] == 1.0                                  # a corner sees the sky
    assert np.isclose(mist[8, 8], 0.04, atol=2e-3)            # the top of the ball: 4 / 100


def test_a_pixel_half_on_the_sky_is_halfway_to_1():
    """Cycles' 1 − mean((1 − mist)·hit): with the samples split between the floor's edge
    and the sky, the pixel lies between the floor's mist and 1 by its coverage."""
    scene = core.Scene()
    scene.world = core.World(mist_start=0.0, mist_depth=10.0, mist_falloff="linear")
    scene.add_mesh([[-1, -3, 0], [0.125, -3, 0], [0.125, 3, 0], [-1, 3, 0]],
                   [[0, 1, 2], [0, 2, 3]], core.Material())
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    result = render(scene, ["mist", "depth"], samples=64, adaptive_threshold=0.0)
    edge = result.passes["mist"][8, 8]          # the pixel from x = 0 to 0.25, half covered
    assert 0.70 < edge < 0.80, edge             # 1 − 0.5 · (1 − 0.5) = 0.75
    assert np.isclose(result.passes["mist"][8, 4], 0.5, atol=1e-6)


def test_perspective_mist_is_the_distance_from_the_camera_not_the_depth():
    scene = floor_scene(mist_start=0.0, mist_depth=20.0, mist_falloff="linear")
    scene.camera = core.Camera(position=(0, 0, 5), forward=(0, 0, -1), up=(0, 1, 0),
                               fov_y=90.0, width=16, height=16)
    result = render(scene, ["mist", "position"])
    distance = np.linalg.norm(result.passes["position"] - np.array([0, 0, 5.0]), axis=2)
    assert np.allclose(result.passes["mist"], distance / 20.0, atol=1e-5)
    assert result.passes["mist"][0, 0] > result.passes["mist"][8, 8] + 0.05


def index_scene():
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(pass_index=1), pass_index=2)
    scene.add_sphere((-1, 0, 0.5), 0.5, core.Material(pass_index=3), pass_index=4)
    both = [scene.add_material(core.Material(pass_index=m)) for m in (5, 6)]
    # one mesh holding two merged objects (as the add-on merges them): a quad each
    scene.add_mesh([[0.5, -1, 1], [1.5, -1, 1], [1.5, 0, 1], [0.5, 0, 1],
                    [0.5, 0, 1], [1.5, 0, 1], [1.5, 1, 1], [0.5, 1, 1]],
                   [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
                   np.array([both[0], both[0], both[1], both[1]], np.int32),
                   pass_index=np.array([7, 7, 8, 8], np.int32))
    scene.camera = top_down_camera(size=4.0, pixels=32, height=5.0)
    return scene


def test_object_and_material_index_of_the_first_hit():
    passes = render(index_scene(), ["index"]).passes
    xy = pixel_centres_on_floor(index_scene().camera)
    at = lambda x, y: np.unravel_index(np.argmin(np.hypot(xy[..., 0] - x, xy[..., 1] - y)),
                                       xy.shape[:2])
    for (x, y), obj, mat in (((0, 1.5), 2, 1), ((-1, 0), 4, 3), ((1, -0.5), 7, 5),
                             ((1, 0.5), 8, 6)):
        assert passes["object_index"][at(x, y)] == obj
        assert passes["material_index"][at(x, y)] == mat


def test_indices_are_never_averaged_and_0_on_the_sky():
    """Cycles writes the first sample's index: at a ball's edge a pixel holds 4 or 0 (the
    sky), never a blend, however many samples it takes."""
    scene = core.Scene()
    scene.add_sphere((0, 0, 0), 1.3, core.Material(pass_index=3), pass_index=4)
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    result = render(scene, ["index", "mist"], samples=16, adaptive_threshold=0.0)
    index, mist = result.passes["object_index"], result.passes["mist"]
    edge = (mist > 0) & (mist < 1)
    assert edge.sum() > 8                                   # pixels partly on the sky
    assert set(np.unique(index).tolist()) == {0.0, 4.0}
    assert set(np.unique(result.passes["material_index"]).tolist()) == {0.0, 3.0}
    assert index[0, 0] == 0 and index[8, 8] == 4


def test_uv_of_a_textured_quad_and_0_without_a_uv_map():
    scene = core.Scene()
    # a 2x2 quad whose uv is (x + 1, y + 1) / 2; a second, right of it, without uvs
    scene.add_mesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [[0, 1, 2], [0, 2, 3]],
                   core.Material(), uvs=[[0, 0], [1, 0], [1, 1], [0, 1]])
    scene.add_mesh([[1.2, -1, 0], [2, -1, 0], [2, 1, 0], [1.2, 1, 0]], [[0, 1, 2], [0, 2, 3]],
                   core.Material())
    scene.camera = top_down_camera(size=4.0, pixels=32, height=5.0)
    uv = render(scene, ["uv"]).passes["uv"]
    xy = pixel_centres_on_floor(scene.camera)
    on = (np.abs(xy[..., 0]) < 1) & (np.abs(xy[..., 1]) < 1)
    assert np.allclose(uv[on][:, :2], (xy[on] + 1) / 2, atol=1e-5)
    assert np.all(uv[on][:, 2] == 1)
    bare = (xy[..., 0] > 1.25) & (xy[..., 0] < 1.95) & (np.abs(xy[..., 1]) < 1)
    assert bare.sum() > 20 and np.all(uv[bare] == 0)
    assert np.all(uv[~on & ~bare & (np.abs(xy[..., 0]) > 2.05)] == 0)   # the sky
    # one mesh merged from a quad with a UV map and one without (as the add-on merges)
    merged = core.Scene()
    merged.add_mesh([[-1, -1, 0], [0, -1, 0], [0, 1, 0], [-1, 1, 0],
                     [0, -1, 0], [1, -1, 0], [1, 1, 0], [0, 1, 0]],
                    [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]], core.Material(),
                    uvs=np.zeros((8, 2)) + 0.5, uv_mask=np.array([1, 1, 0, 0], bool))
    merged.camera = scene.camera
    uv = render(merged, ["uv"]).passes["uv"]
    assert np.all(uv[16, 10] == (0.5, 0.5, 1)) and np.all(uv[16, 20] == 0)
    with pytest.raises(core.SceneError, match="uv_mask must be 2 booleans"):
        merged.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2], [1, 3, 2]],
                        uvs=np.zeros((4, 2)), uv_mask=[1, 0])


def test_data_passes_are_kept_only_when_named_and_bad_input_is_refused():
    scene = index_scene()
    assert not {"mist", "object_index", "uv", "ao"} & set(render(scene, ["depth"]).passes)
    assert not {"mist", "object_index", "uv", "ao"} & set(
        core.render(scene, core.RenderSettings(samples=1, threads=1)).passes)
    with pytest.raises(core.SceneError, match="mist_falloff"):
        core.World(mist_falloff="cubic")
    with pytest.raises(core.SceneError, match="pass_index"):
        core.Material(pass_index=-1)
    with pytest.raises(core.SceneError, match=r"pass_index"):
        scene.add_sphere((0, 0, 0), 1.0, pass_index=1.5)
    with pytest.raises(core.SceneError, match=r"pass_index must be one whole number or 1 "):
        scene.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], pass_index=[1, 2])


def walled_floor(ao_distance):
    """A floor and an endless wall standing on it at x = 0.5, seen from straight above."""
    scene = floor_scene(ao_distance=ao_distance)
    scene.add_plane((0.5, 0, 0), (-1, 0, 0), core.Material())
    return scene


def test_ao_of_a_floor_beside_an_endless_wall_is_one_half():
    """Cosine-weighted, the half of the sky on the wall's side holds half the weight: with
    an AO distance beyond every point's reach, the floor's AO is 0.5 on either side."""
    ao = render(walled_floor(1000.0), ["ao"], samples=64, adaptive_threshold=0.0).passes["ao"]
    assert ao.shape == (16, 16, 3) and np.all(ao[..., 0] == ao[..., 2])
    assert abs(ao[..., 0].mean() - 0.5) < 0.01, ao[..., 0].mean()
    assert np.abs(ao[..., 0] - 0.5).max() < 0.25


def test_ao_sees_nothing_beyond_the_world_ao_distance_and_is_0_on_the_sky():
    xy = pixel_centres_on_floor(floor_scene().camera)
    ao = render(walled_floor(0.3), ["ao"], samples=16).passes["ao"][..., 0]
    far = xy[..., 0] < 0.5 - 0.3 - 0.125     # a pixel reaches 0.125 either side
    assert np.all(ao[far] == 1.0) and ao[~far].mean() < 0.95
    alone = render(floor_scene(), ["ao"], samples=4).passes["ao"]
    assert np.all(alone == 1.0)
    sky = floor_scene()
    sky.planes.clear()
    sky.add_sphere((0, 0, 0), 1.0, core.Material())
    ao = render(sky, ["ao"]).passes["ao"]
    assert ao[0, 0, 0] == 0.0 and ao[8, 8, 0] == 1.0


def instanced_scene():
    scene = core.Scene()
    scene.world = core.World(mist_start=1.0, mist_depth=10.0)
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(pass_index=1), pass_index=2)
    quad = scene.add_mesh([[-0.4, -0.4, 0], [0.4, -0.4, 0], [0.4, 0.4, 0], [-0.4, 0.4, 0]],
                          [[0, 1, 2], [0, 2, 3]], core.Material(pass_index=9),
                          uvs=[[0, 0], [1, 0], [1, 1], [0, 1]], pass_index=5)
    for k, x in enumerate((-1.0, 0.0, 1.0)):
        m = np.eye(4)
        m[:3, 3] = (x, 0.5 * k, 0.5 + 0.3 * k)
        scene.add_instance(quad, m, pass_index=10 + k)
    scene.add_sphere((0, -1.2, 0.4), 0.4, core.Material(transmit=(1, 1, 1), ior=1.5,
                                                        diffuse=(0, 0, 0), pass_index=4),
                     pass_index=6)
    scene.camera = core.Camera(position=(0.3, -4, 4), forward=(-0.05, 0.7, -0.7),
                               up=(0, 0, 1), fov_y=50, width=40, height=30)
    return scene


def test_an_instance_has_its_own_object_index():
    passes = render(instanced_scene(), ["index"], samples=1).passes
    seen = set(np.unique(passes["object_index"]).tolist())
    assert {2.0, 6.0, 10.0, 11.0, 12.0} <= seen and 5.0 not in seen
    assert {1.0, 4.0, 9.0} <= set(np.unique(passes["material_index"]).tolist())


@pytest.mark.parametrize("spp", [1, 4])
def test_both_back_ends_agree_on_the_data_passes(spp, monkeypatch):
    pytest.importorskip("numba")
    settings = core.RenderSettings(samples=spp, adaptive_threshold=0.05, max_samples=8,
                                   threads=2)
    monkeypatch.setattr(core, "render", lambda scene, s, f=core.render: f(
        scene, s, passes=["mist", "index", "uv", "ao"]))
    a = render_with("numpy", monkeypatch, instanced_scene(), settings)
    b = render_with("numba", monkeypatch, instanced_scene(), settings)
    for name in ("mist", "object_index", "material_index", "uv", "ao"):
        close(a.passes[name], b.passes[name], 1e-6)
    assert 0 < a.passes["mist"].min() and a.passes["mist"].max() == 1.0
    assert a.passes["uv"][..., 2].max() == 1.0
    assert 0 < a.passes["ao"].mean() < 1


def test_the_data_pass_settings_survive_a_scene_file(tmp_path):
    scene = index_scene()
    scene.world = core.World(mist_start=1.5, mist_depth=4.0, mist_falloff="linear",
                             ao_distance=0.7)
    path = core.save_scene(scene, tmp_path / "indexed.json")
    back = core.load_scene(path)
    assert (back.world.mist_start, back.world.mist_depth, back.world.mist_falloff,
            back.world.ao_distance) == (1.5, 4.0, "linear", 0.7)
    assert [m.pass_index for m in back.materials] == [m.pass_index for m in scene.materials]
    assert back.spheres[0].pass_index == 4 and back.planes[0].pass_index == 2
    assert back.meshes[0].pass_index.tolist() == [7, 7, 8, 8]
    ours = render(scene, ["index", "mist"]).passes
    theirs = render(back, ["index", "mist"]).passes
    for name in ("object_index", "material_index", "mist"):
        assert np.array_equal(ours[name], theirs[name])


def test_a_bundle_carries_the_indices_per_triangle_and_the_uv_mask(tmp_path):
    scene = index_scene()
    scene.meshes[0].uvs = np.zeros((8, 2))
    scene.meshes[0].uv_mask = np.array([True, True, False, False])
    back = core.load_bundle(core.save_bundle(scene, tmp_path / "bundle"))
    assert back.meshes[0].pass_index.tolist() == [7, 7, 8, 8]
    assert back.meshes[0].uv_mask.tolist() == [True, True, False, False]
    ours, theirs = (render(s, ["index", "uv"]).passes for s in (scene, back))
    for name in ("object_index", "material_index", "uv"):
        assert np.array_equal(ours[name], theirs[name])


def test_a_target_renders_passes_keep_the_first_ones_indices_and_mix_the_rest():
    """A target render (core/integrator/target.py) averages its passes of fresh samples;
    the indices stay those of the first pass (its first sample), never a blend."""
    from core.integrator.target import combine
    scene = core.Scene()
    scene.add_sphere((0, 0, 0), 1.3, core.Material(pass_index=3), pass_index=4)
    scene.camera = top_down_camera(size=4.0, pixels=16, height=5.0)
    results = [core.render(scene, core.RenderSettings(samples=4, seed=seed, threads=1,
                                                      adaptive_threshold=0.0),
                           passes=["index", "mist"]) for seed in (1, 2)]
    both = combine(results, [4, 4])
    # the two first samples fell on different sides of the ball's edge somewhere
    assert not np.array_equal(*(r.passes["object_index"] for r in results))
    assert np.array_equal(both.passes["object_index"], results[0].passes["object_index"])
    assert not np.array_equal(results[0].passes["mist"], results[1].passes["mist"])
    assert np.allclose(both.passes["mist"],
                       (results[0].passes["mist"] + results[1].passes["mist"]) / 2)


@pytest.mark.parametrize("see_through", [0.5, 0.8])
def test_a_partly_transparent_surface_adds_its_share_as_cycles_does(see_through):
    """A sheet that lets `see_through` of the light cross unbent (a Transparent BSDF mixed
    in) 1 above the floor: Mist and AO add the sheet's share (alpha = 1 − see_through) and
    the floor's (its throughput, see_through); the indices are the sheet's where it is at
    least half opaque, else the floor's."""
    scene = floor_scene(mist_start=0.0, mist_depth=10.0, mist_falloff="linear",
                        ao_distance=1e6)      # far enough that no grazing ray gets out
    scene.planes[0].pass_index = 2
    scene.add_plane((0, 0, 1), (0, 0, 1), core.Material(transmit=(see_through,) * 3, ior=1.0,
                                                        diffuse=(0.2, 0.2, 0.2)),
                    pass_index=9)
    passes = render(scene, ["mist", "index", "ao"]).passes
    alpha = 1.0 - see_through
    expected = 1.0 - (alpha * (1 - 0.4) + see_through * (1 - 0.5))    # at 4 and 5 away
    assert np.allclose(passes["mist"], expected, atol=1e-6)
    # the sheet's AO rays get out; every one of the floor's meets the endless sheet
    assert np.allclose(passes["ao"], alpha, atol=1e-6)
    assert np.all(passes["object_index"] == (9 if alpha >= 0.5 else 2))
