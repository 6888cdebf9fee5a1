"""The light tree of mesh lights (core/scene/light_tree.py): its structure, the
probabilities it claims, unbiasedness against Lambert's polygon formula, less variance
than picking by power, and the two back ends walking it alike."""
import sys
from pathlib import Path

import numpy as np
import pytest

import core
from core.errors import SettingsError
from core.scene.emitters import MeshLight, emissive_triangles
from core.scene.light_tree import MAX_CUT, cut_size, pick, worth_a_walk
from test_backends import both, close, hits_of, random_rays

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from bench.accuracy.light_scenes import fifty_triangles, lamp_head  # noqa: E402


@pytest.fixture(scope="module")
def fifty():
    return emissive_triangles(fifty_triangles(16, 12))


def floor_points(n, seed=0):
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-2.5, 2.5, n), rng.uniform(-2, 3, n), np.zeros(n)])
    return p, np.tile([0.0, 0.0, 1.0], (n, 1))


def test_the_tree_holds_every_triangle_once_and_bounds_them(fifty):
    light = emissive_triangles(lamp_head(16, 12))
    for mesh in (fifty, light):
        tree = mesh.tree
        real = tree.leaf[tree.leaf >= 0]
        assert sorted(real) == list(range(len(mesh)))
        assert tree.power[1] == pytest.approx(mesh.total, rel=1e-12)
        # every triangle's corners lie in the sphere of each node above its leaf
        for slot, t in enumerate(tree.leaf):
            if t < 0:
                continue
            node = tree.leaves + slot
            while node:
                gap = np.linalg.norm(mesh.corners[t] - tree.center[node], axis=1)
                assert np.all(gap <= tree.radius[node] * (1 + 1e-12) + 1e-12)
                node //= 2
    assert light.tree.leaves > MAX_CUT      # the ring's cut is a level of inner nodes


def test_the_cut_grows_with_the_samples_up_to_a_level_of_the_tree():
    assert [cut_size(4096, c) for c in (1, 2, 3, 4, 16, 64)] == [16, 32, 32, 64, 256, 256]
    assert cut_size(8, 16) == 8 and cut_size(1, 1) == 1


def test_picks_have_the_probability_they_claim(fifty):
    p, n = floor_points(3, seed=4)
    count = 200_000
    u = (np.arange(count) + 0.5) / count
    for k in range(len(p)):
        t, stretched, prob = pick(fifty.tree, np.repeat(p[k:k + 1], count, 0),
                                  np.repeat(n[k:k + 1], count, 0), u)
        assert 0 <= stretched.min() and stretched.max() < 1
        claimed = np.zeros(len(fifty))
        claimed[t] = prob                  # one probability per triangle at one point
        assert np.allclose(claimed[t], prob, rtol=1e-12)
        # what the grid of u missed: lamps of a probability below about 1/count
        assert claimed.sum() == pytest.approx(1.0, abs=1e-5)
        share = np.bincount(t, minlength=len(fifty)) / count
        assert np.allclose(share, claimed, atol=2e-5)


def lambert_irradiance(light: MeshLight, p, n):
    """Irradiance (channel 0) at p (normal n) from the triangles, each wholly above p's
    horizon: Lambert's formula, E = L/2 · Σ over edges of θ_i n·(R_i × R_i+1)/|…|."""
    total = 0.0
    for corners, L in zip(light.corners, light.radiance[:, 0]):
        R = corners - p
        R /= np.linalg.norm(R, axis=1)[:, None]
        phi = 0.0
        for i in range(3):
            a, b = R[i], R[(i + 1) % 3]
            g = np.cross(a, b)
            phi += np.arccos(np.clip(a @ b, -1, 1)) * (g @ n) / np.linalg.norm(g)
        total += L / 2 * abs(phi)          # two-sided emitters: whichever way it winds
    return total


@pytest.mark.parametrize("tree", [True, False])
def test_a_mesh_light_sample_is_unbiased_against_lamberts_formula(fifty, tree):
    p, n = floor_points(4, seed=2)
    count = 100_000
    rng = np.random.default_rng(5)
    for k in range(len(p)):
        pp, nn = np.repeat(p[k:k + 1], count, 0), np.repeat(n[k:k + 1], count, 0)
        wi, _, E = fifty.incident(pp, rng.random(count), rng.random(count), nn, tree=tree,
                                  count=16)
        f = E[:, 0] * np.maximum(np.einsum("ij,ij->i", wi, nn), 0.0)
        expected = lambert_irradiance(fifty, p[k], n[k])
        assert f.mean() == pytest.approx(expected, abs=5 * f.std() / np.sqrt(count))
        if tree:      # the tree's samples are close to the integrand's shape
            assert f.std() < 0.2 * expected


def test_the_tree_has_less_variance_than_picking_by_power(fifty):
    p, n = floor_points(200, seed=3)
    count = 256
    pp, nn = np.repeat(p, count, 0), np.repeat(n, count, 0)
    rng = np.random.default_rng(6)
    u1, u2 = rng.random(len(pp)), rng.random(len(pp))
    spread = {}
    for tree in (True, False):
        wi, _, E = fifty.incident(pp, u1, u2, nn, tree=tree, count=16)
        f = (E[:, 0] * np.maximum(np.einsum("ij,ij->i", wi, nn), 0.0)).reshape(-1, count)
        spread[tree] = np.sqrt(f.var(axis=1).mean())
    assert spread[True] < 0.25 * spread[False]


@pytest.mark.parametrize("build", [fifty_triangles, lamp_head])
@pytest.mark.parametrize("picking", ["tree", "power"])
def test_the_back_ends_pick_the_same_triangles(build, picking):
    ref, fast = both(build(24, 18), core.RenderSettings(area_samples=5,
                                                        mesh_light_picking=picking))
    rays, hits = hits_of(ref, random_rays(ref, 800, 7))
    sp = ref.surface(rays, hits)
    li = len(ref.lights) - 1
    a, b = ref.direct_light(sp, rays, li, 0), fast.direct_light(sp, rays, li, 0)
    assert len(a) == len(b) > 0
    ia, ib = np.lexsort((a.d[:, 0], a.sample)), np.lexsort((b.d[:, 0], b.sample))
    for name in ("o", "d", "tmax", "L", "sample"):
        close(getattr(a, name)[ia], getattr(b, name)[ib])


def test_points_far_from_the_emitter_pick_by_power():
    light = emissive_triangles(lamp_head(16, 12))        # a ring of radius 0.45 at z 0.35
    p = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.6], [0.0, 0.0, 20.0], [15.0, 0.0, 0.0]])
    assert worth_a_walk(light.tree, p).tolist() == [True, True, False, False]
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    u1, u2 = np.full(4, 0.37), np.full(4, 0.61)
    by_tree = light.incident(p, u1, u2, n, tree=True, count=16)
    by_power = light.incident(p, u1, u2, n, tree=False)
    for a, b in zip(by_tree, by_power):
        assert np.array_equal(a[2:], b[2:])
        assert not np.allclose(a[:2], b[:2])


def test_a_bad_picking_is_a_settings_error():
    with pytest.raises(SettingsError, match="mesh_light_picking must be one of"):
        core.RenderSettings(mesh_light_picking="random").validate()
