"""Whitted's own Embree binding (core/embree/library.py's NativeScene, traced from the
kernels in core/kernels/trace.py): the same hits as embreex and the brute-force
intersector, on Embree 4 and on Embree 3, and a BVH build that leaves the GIL free."""
import ctypes.util
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from brute_force import crossed_triangles, intersect_triangles
from core.embree.library import EmbreexScene, NativeScene
from core.kernels import crossings, trace
from core.scene.generators import uv_sphere
from core_helpers import ROOT

NO_SHAPES = (np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)))


def random_soup(seed, n_tris=300, n_rays=4000):
    rng = np.random.default_rng(seed)
    verts = rng.uniform(-1, 1, (n_tris * 3, 3)).astype(np.float32)
    tris = np.arange(n_tris * 3, dtype=np.int32).reshape(-1, 3)
    o = rng.uniform(-2, 2, (n_rays, 3))
    d = rng.normal(size=(n_rays, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # float32-exact rays, so that every intersector sees the same ones
    return verts, tris, o.astype(np.float32).astype(np.float64), d.astype(np.float32).astype(
        np.float64)


def kernel_hits(scene, o, d, tmax):
    n = len(o)
    t, kind, index = np.empty(n), np.zeros(n, np.int8), np.empty(n, np.int64)
    u, v, instance = np.empty(n), np.empty(n), np.empty(n, np.int64)
    trace.closest(scene.handle, scene.version, 1.0, np.zeros(1, np.int64), 0,
                  np.zeros(1, np.int64), o, d, tmax, t, kind, index, instance, u, v,
                  *NO_SHAPES)
    assert np.all(instance == -1)       # no instances in these scenes
    return t, kind, index, u, v


def kernel_blocked(scene, o, d, tmax):
    blocked = np.empty(len(o), bool)
    trace.occluded(scene.handle, scene.version, 1.0, o, d, tmax, blocked, *NO_SHAPES)
    return blocked


def native_scene(verts, tris):
    scene = NativeScene(trace.VERSION)
    scene.add_triangles(verts, tris)
    scene.commit()
    return scene


@pytest.mark.parametrize("seed", [7, 8])
def test_kernel_hits_equal_embreex_and_the_brute_force_intersector(seed):
    verts, tris, o, d = random_soup(seed)
    t, kind, index, u, v = kernel_hits(native_scene(verts, tris), o, d, np.full(len(o), np.inf))
    found = kind == trace.TRIANGLE
    assert found.sum() > 500

    t_ref, prim_ref, _, _ = intersect_triangles(o, d, verts, tris)
    assert np.array_equal(found, np.isfinite(t_ref))
    assert np.array_equal(index[found], prim_ref[found])
    assert np.allclose(t[found], t_ref[found], rtol=1e-5, atol=1e-6)

    theirs = EmbreexScene()
    theirs.add_triangles(verts, tris)
    theirs.commit()
    res = theirs.intersect(o.astype(np.float32), d.astype(np.float32),
                           np.full(len(o), 1e30, np.float32))
    assert np.array_equal(res["geomID"] >= 0, found)
    assert np.array_equal(res["primID"][found], index[found])
    for mine, key in ((t, "tfar"), (u, "u"), (v, "v")):
        assert np.array_equal(mine[found], res[key][found].astype(np.float64)), key
    assert np.all(np.isinf(t[~found])) and np.all(index[~found] == -1)


def test_kernel_occlusion_stops_just_short_of_the_hit_and_not_after_it():
    verts, tris, o, d = random_soup(9)
    scene = native_scene(verts, tris)
    t, kind, *_ = kernel_hits(scene, o, d, np.full(len(o), np.inf))
    hit = kind == trace.TRIANGLE
    assert not kernel_blocked(scene, o[hit], d[hit], t[hit] * 0.999).any()
    assert kernel_blocked(scene, o[hit], d[hit], t[hit] * 1.001).all()
    assert not kernel_blocked(scene, o[~hit], d[~hit], np.full((~hit).sum(), 1e30)).any()


def kernel_crossings(scene, o, d, tmax, capacity=64):
    return trace.crossing_lists(scene.handle, scene.version, 1.0, o, d, tmax, capacity,
                                crossings.RECORD_HIT)


def check_crossings(seed=11):
    """One traversal per ray lists every triangle on its segment (crossings.py), against
    the brute-force intersector: (rays crossing 3 or more, lists equal, distances equal,
    rays over a capacity of 2 all called full and the others complete)."""
    verts, tris, o, d = random_soup(seed, n_tris=200, n_rays=1500)
    tmax = np.random.default_rng(seed).uniform(0.5, 4.0, len(o))
    scene = native_scene(verts, tris)
    count, full, t, ids = kernel_crossings(scene, o, d, tmax)
    truth = crossed_triangles(o, d, verts, tris, tmax)
    listed = np.zeros_like(truth)
    rows = np.repeat(np.arange(len(o)), count)
    cols = np.concatenate([ids[i, :count[i], 0] for i in range(len(o))])
    listed[rows, cols] = True
    t_ref = np.concatenate([[intersect_triangles(o[i:i + 1], d[i:i + 1],
                                                 verts[tris[j]].reshape(-1, 3),
                                                 np.arange(3)[None])[0][0] for j in
                             ids[i, :count[i], 0]] for i in range(len(o))])
    t_mine = np.concatenate([t[i, :count[i]] for i in range(len(o))])
    small = kernel_crossings(scene, o, d, tmax, capacity=2)
    many = truth.sum(axis=1) > 2
    return (int((truth.sum(axis=1) >= 3).sum()), bool(np.array_equal(listed, truth)),
            bool(np.allclose(t_mine, t_ref, rtol=1e-5, atol=1e-6)) and not full.any(),
            bool(np.array_equal(small[1], many)
                 and np.array_equal(small[0][~many], count[~many])))


def test_one_traversal_lists_every_triangle_on_a_segment():
    count, *same = check_crossings()
    assert count > 100 and all(same), (count, same)


def test_crossings_inside_instances_name_the_instance():
    verts, tris, o, d = random_soup(12, n_tris=100, n_rays=2000)
    o = o * 2
    child = native_scene(verts, tris)
    top = NativeScene(trace.VERSION)
    first = top.add_instances(child, INSTANCE_MATRICES[:, :3])
    top.commit()
    tmax = np.full(len(o), 8.0)
    count, full, t, ids = kernel_crossings(top, o, d, tmax)
    world = np.concatenate([verts @ m[:3, :3].T + m[:3, 3] for m in INSTANCE_MATRICES])
    truth = crossed_triangles(o, d, world, np.concatenate([tris, tris + len(verts)]), tmax)
    listed = np.zeros_like(truth)
    for i in range(len(o)):
        for prim, geom, inst in ids[i, :count[i]]:
            assert geom == 0 and inst in (first, first + 1)
            listed[i, prim + (inst - first) * len(tris)] = True
    assert truth.sum() > 1000 and np.array_equal(listed, truth) and not full.any()


EMBREE3_CHECK = """
import sys
sys.path[:0] = [sys.argv[1], sys.argv[1] + "/tests/core", sys.argv[1] + "/tests/support"]
import numpy as np
from test_embree_binding import kernel_hits, native_scene, random_soup
from brute_force import crossed_triangles, intersect_triangles
verts, tris, o, d = random_soup(7)
scene = native_scene(verts, tris)
assert scene.version == 3, scene.version
t, kind, index, u, v = kernel_hits(scene, o, d, np.full(len(o), np.inf))
t_ref, prim_ref, _, _ = intersect_triangles(o, d, verts, tris)
found = kind == 1
assert "embreex" not in sys.modules
print(int(found.sum()), bool(np.array_equal(found, np.isfinite(t_ref))),
      bool(np.array_equal(index[found], prim_ref[found])))
"""


@pytest.mark.skipif(not ctypes.util.find_library("embree3"), reason="no Embree 3 installed")
def test_the_kernels_trace_embree3_where_the_process_uses_it():
    """As inside Debian's Blender 3.4, which links Embree 3: its argument order, same hits."""
    done = subprocess.run([sys.executable, "-c", EMBREE3_CHECK, str(ROOT)], capture_output=True,
                          text=True, timeout=300, env={"WHITTED_EMBREE": "embree3",
                                                       "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    count, same_found, same_prims = done.stdout.split()
    assert int(count) > 500 and same_found == "True" and same_prims == "True"


def on_embree3(check: str) -> list[str]:
    """What this module's function `check` prints in a process that traces Embree 3."""
    code = EMBREE3_CHECK.split("verts, tris")[0] + (
        f"from test_embree_binding import {check}\n"
        "from core.kernels import trace\nassert trace.VERSION == 3\n"
        f"print(*{check}())\n")
    done = subprocess.run([sys.executable, "-c", code, str(ROOT)], capture_output=True,
                          text=True, timeout=300, env={"WHITTED_EMBREE": "embree3",
                                                       "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.split()


@pytest.mark.skipif(not ctypes.util.find_library("embree3"), reason="no Embree 3 installed")
def test_embree3_lists_crossings_through_its_context_filter():
    """Embree 3 calls the callback from its RTCIntersectContext, in scenes built with the
    context-filter flag."""
    count, *same = on_embree3("check_crossings")
    assert int(count) > 100 and same == ["True"] * 3, same


def instanced_hits(verts, tris, matrices, o, d):
    """The kernel's hits on a two-level scene: instances of one committed soup."""
    child = native_scene(verts, tris)
    top = NativeScene(trace.VERSION)
    first = top.add_instances(child, matrices[:, :3])
    top.commit()
    n = len(o)
    t, kind, index = np.empty(n), np.zeros(n, np.int8), np.empty(n, np.int64)
    u, v, instance = np.empty(n), np.empty(n), np.empty(n, np.int64)
    trace.closest(top.handle, top.version, 1.0, np.zeros(1, np.int64), first,
                  np.zeros(len(matrices), np.int64), o, d, np.full(n, np.inf), t, kind, index,
                  instance, u, v, *NO_SHAPES)
    return t, index, instance


INSTANCE_MATRICES = np.array([np.eye(4), [[0, -2, 0, 3], [1, 0, 0, 0], [0, 0, 0.5, 1],
                                          [0, 0, 0, 1]]])


def check_instances(seed=9):
    """Instance hits against the brute-force intersector on the soup moved by hand:
    (hits on the less hit instance, matches of the hit, of the primitive, of the instance,
    of t)."""
    verts, tris, o, d = random_soup(seed, n_tris=100, n_rays=3000)
    o = o * 2
    t, index, instance = instanced_hits(verts, tris, INSTANCE_MATRICES, o, d)
    world = np.concatenate([verts @ m[:3, :3].T + m[:3, 3] for m in INSTANCE_MATRICES])
    both = np.concatenate([tris, tris + len(verts)])
    t_ref, prim_ref, _, _ = intersect_triangles(o, d, world, both)
    found = instance >= 0
    sure = found & np.isfinite(t_ref)
    return (int(np.bincount(instance[found], minlength=2).min()), bool(np.array_equal(found, np.isfinite(t_ref))),
            bool(np.array_equal(index[sure], prim_ref[sure] % len(tris))),
            bool(np.array_equal(instance[sure], prim_ref[sure] // len(tris))),
            bool(np.allclose(t[sure], t_ref[sure], rtol=1e-4, atol=1e-5)))


def test_kernel_hits_on_instances_equal_the_brute_force_intersector_on_the_moved_mesh():
    count, *same = check_instances()
    assert count > 50 and all(same), (count, same)


@pytest.mark.skipif(not ctypes.util.find_library("embree3"), reason="no Embree 3 installed")
def test_embree3_enters_instances():
    """Embree 3's intersect context must start with no instance entered (instID invalid)."""
    count, *same = on_embree3("check_instances")
    assert int(count) > 50 and same == ["True"] * 4, same


def test_a_native_bvh_build_lets_other_python_threads_run():
    """Embree's build through ctypes releases the GIL: a Python thread keeps ticking while
    a large mesh's BVH is built (embreex's build holds the GIL throughout)."""
    verts, tris, _, _ = uv_sphere(center=(0, 0, 0), radius=1.0, segments=1000, rings=700)
    scene = NativeScene(trace.VERSION)
    scene.add_triangles(verts.astype(np.float32), tris)
    built = {}

    def build():
        start = time.perf_counter()
        scene.commit()
        built["seconds"] = time.perf_counter() - start

    worker = threading.Thread(target=build)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    assert built["seconds"] > 0.1, "the mesh is too small to show anything"
    longest_wait = np.diff(ticks).max()
    assert longest_wait < built["seconds"] / 4, (longest_wait, built["seconds"])
