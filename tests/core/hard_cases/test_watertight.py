"""Closed meshes stay closed: no ray slips through an edge, a vertex or a corner."""
import numpy as np

import core
from core.embree.library import new_scene
from core.scene.generators import uv_sphere
from core.wavefront.spawn import leaving_side, offset_origin
from scenes import add_box, quad, render


def embree_of(vertices, triangles):
    es = new_scene()
    es.add_triangles(vertices.astype(np.float32), triangles)
    es.commit()
    return es


def far(n):
    return np.full(n, 3e38, np.float32)


def test_rays_at_the_shared_edge_of_two_triangles_always_hit():
    """Watertight traversal: a point on the diagonal of a quad belongs to one of its two
    triangles; a non-watertight test lets some of these rays through."""
    v, t = quad(half=1.0)
    es = embree_of(v, t)
    s = np.linspace(-0.999, 0.999, 5000)
    target = np.stack([s, s, np.zeros_like(s)], axis=1)     # the diagonal v0 → v2
    o = target + np.array([0.3, -0.2, 1.0])
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hits = es.intersect(o.astype(np.float32), d.astype(np.float32), far(len(o)))
    assert np.all(hits["geomID"] >= 0)


def test_rays_at_the_vertices_of_a_closed_mesh_hit():
    """Rays aimed exactly at mesh vertices are the hardest case for watertightness; the
    miss rate is measured and must stay below one in ten thousand. The rays come from
    within 60 degrees of the outward normal, so each one really enters the mesh there
    (a ray that only touches a vertex from the side need not hit)."""
    v, t, _, _ = uv_sphere(radius=1.0, segments=32, rings=16, smooth=False)
    es = embree_of(v, t)
    rng = np.random.default_rng(3)
    targets = np.repeat(v, 20, axis=0)
    lateral = rng.normal(size=targets.shape) * 0.6
    lateral -= np.einsum("ij,ij->i", lateral, targets)[:, None] * targets
    o = targets + 3.0 * (targets + np.clip(lateral, -1.7, 1.7))
    d = targets - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hits = es.intersect(o.astype(np.float32), d.astype(np.float32), far(len(o)))
    miss_rate = np.mean(hits["geomID"] < 0)
    assert miss_rate <= 1e-4, f"miss rate {miss_rate:.2e}"


def test_closed_cube_seen_from_inside_with_the_light_outside_is_dark():
    """Light leaking through edges and corners of a closed box shows as bright seams."""
    scene = core.Scene()
    add_box(scene, (0, 0, 0), (2, 2, 2), core.Material(diffuse=(1, 1, 1)))
    scene.add_light(core.PointLight(position=(3, 2, 4), power=1e4))
    scene.add_light(core.SunLight(direction=(-1, -1, -1), strength=10.0))
    # Look at a corner, so that the frame holds three faces, three edges and the corner.
    scene.camera = core.Camera.look_at(eye=(-0.5, -0.5, -0.5), target=(1, 1, 1),
                                       fov_y=100.0, width=48, height=48)
    result = render(scene, samples=4)
    assert np.all(result.image[..., 3] == 1.0)       # every ray hit the inside of the box
    assert np.all(result.image[..., :3] == 0.0)


def test_stepping_out_of_a_closed_mesh_crosses_it_exactly_once():
    """From inside a convex closed mesh, a ray continued after each hit must cross the
    surface once: a second hit is a self-intersection, none is a leak."""
    v, t, _, _ = uv_sphere(radius=1.0, segments=24, rings=12, smooth=False)
    scene = core.Scene()
    scene.add_mesh(v, t)
    from core.reference.accel import Geometry
    geometry = Geometry(scene)
    rng = np.random.default_rng(5)
    d = rng.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = rng.uniform(-0.3, 0.3, (2000, 3))
    crossings = np.zeros(2000, int)
    alive = np.ones(2000, bool)
    for _ in range(4):
        idx = np.flatnonzero(alive)
        if not len(idx):
            break
        hits = geometry.intersect(o[idx], d[idx], np.full(len(idx), np.inf))
        found = hits.found
        crossings[idx[found]] += 1
        surf = geometry.surface(hits.take(np.flatnonzero(found)), o[idx[found]], d[idx[found]])
        o[idx[found]] = offset_origin(surf.p, leaving_side(surf.ng, d[idx[found]]))
        alive[idx[~found]] = False
    assert np.all(crossings == 1)


def test_light_inside_a_closed_mesh_lights_nothing_outside():
    """A lamp inside a closed box must not light the floor around it."""
    scene = core.Scene()
    add_box(scene, (0, 0, 1), (1, 1, 1), core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1))
    scene.add_light(core.PointLight(position=(0, 0, 1), power=1e4))
    scene.add_light(core.AreaLight(position=(0, 0, 1.2), direction=(0, 0, -1), size_x=0.5,
                                   size_y=0.5, power=1e4))
    scene.camera = core.Camera.look_at(eye=(4, -5, 4), target=(0, 0, 0.5), width=40,
                                       height=30)
    image = render(scene, samples=4, area_samples=4).image
    assert np.all(image[..., :3] == 0.0)


def test_coplanar_overlapping_faces_render_identically_on_every_run():
    """Z-fighting between coplanar faces must at least be deterministic: the same pixels
    on every run and with any number of threads."""
    scene = core.Scene()
    v, t = quad(half=1.0)
    scene.add_mesh(v, t, core.Material(diffuse=(1, 0, 0)))
    v2, t2 = quad(center=(0.3, 0.2, 0), half=1.0)
    scene.add_mesh(v2, t2, core.Material(diffuse=(0, 0, 1)))
    scene.add_light(core.SunLight(direction=(0.2, 0.1, -1), strength=2.0))
    scene.camera = core.Camera.look_at(eye=(0.5, -2, 2), target=(0, 0, 0), width=48, height=36)
    images = [render(scene, samples=4, threads=th, chunk_size=512).image for th in (1, 2, 1)]
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[0], images[2])
