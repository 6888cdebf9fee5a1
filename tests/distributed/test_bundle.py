"""Scene bundles: a saved bundle renders bit for bit what its scene renders."""
import json

import numpy as np
import pytest

import core
from core.io.bundle import bundle_bytes, load_bundle_with_settings, write_bundle_bytes
from core.scene.image import write_image
from helpers import ADAPTIVE, ROOT, assert_same_render, three_spheres


def textured_scene(tmp_path) -> core.Scene:
    """three_spheres plus a file texture, a pixels-only texture and a two-material mesh."""
    scene = three_spheres(48, 32)
    pixels = np.random.default_rng(3).random((8, 8, 3)).astype(np.float32)
    write_image(np.dstack([pixels, np.ones((8, 8), np.float32)]), tmp_path / "tex.png")
    from_file = core.ImageTexture.from_file(str(tmp_path / "tex.png"))
    scene.materials[0].texture = from_file
    made = scene.add_material(core.Material(texture=core.ImageTexture(pixels), name="made"))
    verts = np.array([[-3, 2, 0.01], [3, 2, 0.01], [3, 4, 2], [-3, 4, 2]], float)
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    scene.add_mesh(verts, [[0, 1, 2], [0, 2, 3]], np.array([made, 1]), uvs=uvs, name="wall")
    return scene


def test_bundle_round_trip_is_bit_identical(tmp_path):
    scene = textured_scene(tmp_path)
    settings = core.RenderSettings(**ADAPTIVE)
    folder = core.save_bundle(scene, tmp_path / "b.whitted", settings, frame=7)
    loaded, section = load_bundle_with_settings(folder)
    assert section["adaptive_threshold"] == settings.adaptive_threshold
    expected = core.render(scene, settings)
    got = core.render(loaded, core.RenderSettings(**section, threads=1))
    assert_same_render(got.image, got.passes, expected.image, expected.passes)
    textures = sorted(p.suffix for p in (folder / "textures").iterdir())
    assert textures == [".npy", ".png"]       # the file copied, the pixels stored
    manifest = json.loads((folder / "bundle.json").read_text())
    assert manifest["frame"] == 7 and "arrays.npz" in manifest["files"]


def test_bundle_travels_as_bytes(tmp_path):
    folder = core.save_bundle(three_spheres(16, 16), tmp_path / "a.whitted")
    copy = write_bundle_bytes(bundle_bytes(folder), tmp_path / "copy.whitted")
    assert core.load_bundle(copy).camera.width == 16


def test_generated_mesh_is_stored_as_arrays(tmp_path):
    scene = core.load_scene(ROOT / "scenes" / "terrain.json")
    folder = core.save_bundle(scene, tmp_path / "t.whitted")
    doc = json.loads((folder / "scene.json").read_text())
    assert doc["objects"][0]["type"] == "mesh" and doc["objects"][0]["vertices"] == []
    loaded = core.load_bundle(folder)
    assert np.array_equal(loaded.meshes[0].vertices, scene.meshes[0].vertices)
    assert np.array_equal(loaded.meshes[0].normals, scene.meshes[0].normals)


def test_a_damaged_bundle_says_which_file(tmp_path):
    folder = core.save_bundle(three_spheres(16, 16), tmp_path / "a.whitted")
    size = (folder / "arrays.npz").stat().st_size
    (folder / "arrays.npz").write_bytes(b"x" * size)
    with pytest.raises(core.SceneError, match="arrays.npz does not match its recorded hash"):
        core.load_bundle(folder)
    (folder / "arrays.npz").write_bytes(b"truncated")
    with pytest.raises(core.SceneError, match=r"arrays.npz does not match its recorded size "
                                              r"\(9 bytes; the manifest says"):
        core.load_bundle(folder)
    (folder / "arrays.npz").unlink()
    with pytest.raises(core.SceneError, match="arrays.npz is missing"):
        core.load_bundle(folder)
    with pytest.raises(core.SceneError, match="not a scene bundle"):
        core.load_bundle(tmp_path)


def test_saving_over_a_folder_that_is_not_a_bundle_is_refused(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    with pytest.raises(core.SceneError, match="is not a scene bundle"):
        core.save_bundle(three_spheres(16, 16), tmp_path)
    assert (tmp_path / "keep.txt").read_text() == "mine"
