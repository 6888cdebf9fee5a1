"""Instances stay instances (core/scene/instances.py, core/kernels/instanced.py): an
instanced scene renders as its flattened copy on both back ends, the scene file and the
bundles carry instances, bad instances are refused naming the field, and memory grows
with the unique meshes, not with the instance count."""
import json
import os

import numpy as np
import pytest

import core
from core.integrator.budget import INSTANCE_BYTES, TRIANGLE_BYTES, geometry_bytes
from core.scene.flatten import flattened
from core.scene.generators import uv_sphere
from core_helpers import ROOT  # noqa: F401  (puts the repository on sys.path)


def rotation(axis, angle):
    x, y, z = np.asarray(axis, float) / np.linalg.norm(axis)
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                     [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                     [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])


def instanced_scene(width=96, height=72, normal=None):
    """Six instances of a two-material ball: rotated, scaled unevenly, one mirrored, one
    with its materials replaced by glass and a mirror; a glass sphere, a floor and a light.
    `normal` perturbs the red material's shading normal (a NormalMap)."""
    s = core.Scene()
    red = s.add_material(core.Material(name="red", diffuse=(0.8, 0.2, 0.1), specular=0.3,
                                       normal=normal))
    blue = s.add_material(core.Material(name="blue", diffuse=(0.1, 0.2, 0.8),
                                        texture=core.CheckerTexture(scale=4.0)))
    glass = s.add_material(core.Material(name="glass", diffuse=(0, 0, 0), transmit=0.9,
                                         ior=1.5, reflect=0.05))
    mirror = s.add_material(core.Material(name="mirror", diffuse=(0.1, 0.1, 0.1), reflect=0.7))
    v, t, n, uv = uv_sphere(center=(0, 0, 0), radius=0.5, segments=16, rings=10)
    s.add_mesh(v, t, np.where(np.arange(len(t)) % 2 == 0, red, blue), normals=n, uvs=uv,
               name="ball")
    s.add_plane((0, 0, 0), (0, 0, 1), s.add_material(core.Material(name="floor")))
    s.add_sphere((0.3, 0.8, 0.6), 0.4, glass)
    rng = np.random.default_rng(1)
    for k in range(6):
        m = np.eye(4)
        m[:3, :3] = rotation(rng.normal(size=3), rng.uniform(0, 3)) @ np.diag(
            rng.uniform(0.5, 1.4, 3))
        if k == 2:
            m[:3, :3] = m[:3, :3] @ np.diag([-1, 1, 1])      # a mirror image
        m[:3, 3] = (k % 3 - 1) * 1.3, (k // 3) * 1.2 - 0.3, 0.6
        s.add_instance("ball", m, materials=[glass, mirror] if k == 4 else None,
                       random=k / 7, name=f"ball.{k}")
    s.add_light(core.PointLight(position=(2, -3, 5), power=800))
    s.add_light(core.AreaLight(position=(-2, -1, 4), direction=(0.3, 0.2, -1), power=300,
                               size_x=1.0, size_y=0.5))
    s.camera = core.Camera.look_at(eye=(0, -6, 3), target=(0, 0.3, 0.5), width=width,
                                   height=height)
    return s


def render_with(backend, scene, settings, monkeypatch):
    monkeypatch.setenv("WHITTED_BACKEND", backend)
    return core.render(scene, settings)


@pytest.mark.parametrize("settings", [
    core.RenderSettings(samples=1, area_samples=2),
    core.RenderSettings(samples=2, transmissive_shadows="filtered", area_samples=2)],
    ids=["opaque-shadows", "filtered-glass-shadows"])
def test_an_instanced_scene_renders_as_its_flattened_copy(settings, monkeypatch):
    compiled = render_with("numba", instanced_scene(), settings, monkeypatch)
    reference = render_with("numpy", instanced_scene(), settings, monkeypatch)
    compiled_flat = render_with("numba", flattened(instanced_scene()), settings, monkeypatch)
    assert compiled.stats["rays"] == reference.stats["rays"] == compiled_flat.stats["rays"]
    assert compiled.stats["rays"]["refraction"] > 0          # the glass instance is crossed
    for other in (compiled_flat.image, compiled.image):
        diff = np.abs(other - reference.image)
        # Embree intersects an instance in its own space, in float32: the same hits, with
        # t and barycentrics a few ulps apart.
        assert diff.max() < 1e-4, diff.max()
    covered = np.abs(compiled.image - render_with(
        "numba", _without_instances(), settings, monkeypatch).image).max(axis=2) > 0.05
    assert covered.mean() > 0.1             # the instances are there, and big in the image


def test_normal_maps_on_instances_follow_their_transform(monkeypatch):
    """Tangents (dpdu, dpdv) and the winding normal of an instanced triangle are moved by
    the instance's matrix, as the flattened copy's are computed in the world."""
    from core.scene.perturbation import NormalMap
    tilted = NormalMap((0.8, 0.4, 0.8))
    settings = core.RenderSettings(samples=1)
    compiled = render_with("numba", instanced_scene(normal=tilted), settings, monkeypatch)
    reference = render_with("numpy", instanced_scene(normal=tilted), settings, monkeypatch)
    plain = render_with("numpy", instanced_scene(), settings, monkeypatch)
    assert np.abs(reference.image - plain.image).max() > 0.05      # the map does something
    assert np.abs(compiled.image - reference.image).max() < 1e-4


def _without_instances():
    s = instanced_scene()
    s.instances = type(s.instances)()
    s.meshes = []
    return s


def test_geometry_keeps_one_copy_of_the_mesh():
    from core.kernels.compiled import CompiledGeometry
    from core.reference.accel import Geometry
    scene = instanced_scene()
    tris = len(scene.meshes[0].triangles)
    assert len(CompiledGeometry(scene).triangles) == tris
    assert len(Geometry(scene).triangles) == 6 * tris          # the oracle flattens
    assert scene.triangle_count == tris and scene.drawn_triangle_count == 6 * tris


@pytest.mark.parametrize("matrix, words", [
    (np.full((4, 4), np.nan), "instances[0]: matrix is not finite"),
    (np.diag([1.0, 1.0, 0.0, 1.0]), "instances[0]: matrix is singular"),
    (np.eye(3), "instances[0]: matrix must have shape (4, 4)"),
    (np.ones((4, 4)), "instances[0]: matrix's last row must be (0, 0, 0, 1)"),
    ([["a"] * 4] * 4, "instances[0]: matrix must be numbers")])
def test_bad_matrices_are_refused_naming_the_field(matrix, words):
    s = core.Scene()
    s.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], name="tri")
    with pytest.raises(core.SceneError) as info:
        s.add_instance("tri", matrix)
    assert words in str(info.value)


def test_bad_references_are_refused():
    s = core.Scene()
    s.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], name="tri")
    with pytest.raises(core.SceneError, match="mesh 'leaf' is not one of the scene's meshes"):
        s.add_instance("leaf", np.eye(4))
    with pytest.raises(core.SceneError, match="mesh 3 is not one of the 1 meshes"):
        s.add_instance(3, np.eye(4))
    with pytest.raises(core.SceneError, match=r"one material per slot of mesh 0 \(1 slots\)"):
        s.add_instance(0, np.eye(4), materials=np.array([0, 0]))
    with pytest.raises(core.SceneError, match=r"materials\[0\] = 5 is not one of"):
        s.add_instance(0, np.eye(4), materials=np.array([5]))


def test_scene_file_round_trip(tmp_path, monkeypatch):
    scene = instanced_scene(width=48, height=36)
    path = core.save_scene(scene, tmp_path / "balls.json")
    doc = json.loads(path.read_text())
    assert len(doc["instances"]) == 6 and doc["instances"][4]["materials"] == ["glass", "mirror"]
    back = core.load_scene(path)
    a, b = scene.instances.columns, back.instances.columns
    assert np.array_equal(a.matrix, b.matrix) and np.array_equal(a.random, b.random)
    assert a.names == b.names and np.array_equal(a.material_table, b.material_table)
    settings = core.RenderSettings(samples=1)
    assert np.array_equal(render_with("numba", scene, settings, monkeypatch).image,
                          render_with("numba", back, settings, monkeypatch).image)


def test_bundle_round_trip(tmp_path):
    scene = instanced_scene(width=48, height=36)
    core.save_bundle(scene, tmp_path / "bundle")
    back = core.load_bundle(tmp_path / "bundle")
    assert np.array_equal(back.instances.columns.matrix, scene.instances.columns.matrix)
    assert np.array_equal(back.instances.columns.material_start,
                          scene.instances.columns.material_start)


def _file_with(tmp_path, instance):
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -5, 2], "target": [0, 0, 0], "width": 8, "height": 8},
           "materials": {"red": {"diffuse": [1, 0, 0]}},
           "objects": [{"type": "generated", "generator": "box", "name": "crate",
                        "params": {"center": [0, 0, 0], "size": [1, 1, 1]}, "material": "red"}],
           "instances": [instance]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("instance, words", [
    ({"mesh": "barrel", "matrix": np.eye(4).tolist()}, "instances[0]: mesh 'barrel'"),
    ({"mesh": 4, "matrix": np.eye(4).tolist()}, "instances[0].mesh: 4 is not one"),
    ({"mesh": 0, "matrix": np.diag([1, 0, 1, 1]).tolist()}, "instances[0]: matrix is singular"),
    ({"mesh": 0, "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "instances[0].matrix"),
    ({"mesh": 0, "matrix": np.eye(4).tolist(), "materials": ["gold"]}, "material 'gold'"),
    ({"mesh": 0}, "instances[0]"),
])
def test_bad_instances_in_a_file_name_the_field(tmp_path, instance, words):
    with pytest.raises(core.SceneError) as info:
        core.load_scene(_file_with(tmp_path, instance))
    assert words in str(info.value), str(info.value)


def test_a_file_instance_by_name_renders(tmp_path, monkeypatch):
    m = np.eye(4)
    m[:3, 3] = (0.5, 0, 0)
    scene = core.load_scene(_file_with(tmp_path, {"mesh": "crate", "matrix": m.tolist()}))
    assert len(scene.instances) == 1
    image = render_with("numba", scene, core.RenderSettings(samples=1), monkeypatch).image
    assert image[..., 3].max() > 0


def test_the_budget_counts_unique_triangles_and_instances():
    scene = instanced_scene()
    tris = len(scene.meshes[0].triangles)
    assert geometry_bytes(scene, "numba") == tris * TRIANGLE_BYTES + 6 * INSTANCE_BYTES
    assert geometry_bytes(scene, "numpy") == 6 * tris * TRIANGLE_BYTES


def _rss() -> int:
    return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_memory_grows_with_unique_meshes_not_instances(monkeypatch):
    """2,000 instances of a 5,040-triangle ball (10 M triangles flattened, which at the
    budget's 150 bytes a triangle would be 1.5 GB): the compiled geometry holds one copy."""
    from core.kernels.compiled import CompiledGeometry
    s = core.Scene()
    v, t, n, uv = uv_sphere(center=(0, 0, 0), radius=0.05, segments=60, rings=43)
    s.add_mesh(v, t, normals=n, uvs=uv, name="pebble")
    rng = np.random.default_rng(3)
    m = np.tile(np.eye(4), (2000, 1, 1))
    m[:, :3, 3] = rng.uniform(-5, 5, (2000, 3))
    s.add_instances("pebble", m, random=rng.uniform(0, 1, 2000))
    flat_bytes = s.drawn_triangle_count * TRIANGLE_BYTES
    assert s.drawn_triangle_count == 2000 * len(t)
    before = _rss()
    geometry = CompiledGeometry(s)
    grown = _rss() - before
    assert len(geometry.triangles) == len(t)
    assert grown < flat_bytes / 50, (grown, flat_bytes)
    assert grown < len(t) * TRIANGLE_BYTES + 2000 * INSTANCE_BYTES + 8 * 2**20
