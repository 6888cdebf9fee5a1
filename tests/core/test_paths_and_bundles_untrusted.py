"""Bundles are untrusted input: the manifest has a schema and every error is reported at once;
members are plain names inside the folder, never followed out through a link; sizes are
checked before reading and inflating; load_bundle and save_bundle raise SceneError and nothing
else; save_bundle removes only what its own manifest recorded."""
import hashlib
import io
import json
import os
import struct
import warnings
import zipfile

import numpy as np
import pytest

import core
from core.io.bundle import bundle_bytes, read_manifest, write_bundle_bytes
from core.io.manifest import (
    MAX_BUNDLE_FILES,
    MAX_FRAME,
    MAX_TRIANGLES,
    MEMBER_LIMITS,
    schema,
)
from core.scene.image import write_image


def small_scene(folder) -> core.Scene:
    """A sphere with a file texture, a two-triangle mesh of two materials, a world texture."""
    write_image(np.full((4, 4, 4), 0.5, np.float32), folder / "tex.png")
    write_image(np.full((2, 4, 4), 0.25, np.float32), folder / "sky.png")
    scene = core.Scene()
    textured = scene.add_material(core.Material(
        texture=core.ImageTexture.from_file(str(folder / "tex.png")), name="t"))
    plain = scene.add_material(core.Material(name="p"))
    scene.add_sphere((0, 0, 1), 1.0, textured)
    scene.add_mesh(np.array([[-3, 2, 0], [3, 2, 0], [3, 4, 2], [-3, 4, 2]], float),
                   [[0, 1, 2], [0, 2, 3]], np.array([textured, plain]))
    scene.add_light(core.PointLight(position=(2, -2, 4), power=500))
    scene.world = core.World(texture=core.EnvironmentTexture(
        core.ImageTexture.from_file(str(folder / "sky.png"))))
    scene.camera = core.Camera.look_at((0, -6, 2), (0, 0, 1), width=8, height=6)
    return scene


@pytest.fixture
def bundle(tmp_path):
    return core.save_bundle(small_scene(tmp_path), tmp_path / "b.whitted", frame=3)


def manifest_of(folder):
    return json.loads((folder / "bundle.json").read_text())


def set_manifest(folder, doc):
    (folder / "bundle.json").write_text(json.dumps(doc))


def record(folder, name):
    """Put `name`'s true size and hash in the manifest, as a forger would."""
    doc = manifest_of(folder)
    data = (folder / name).read_bytes()
    doc["files"][name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    set_manifest(folder, doc)


def texture_member(folder):
    return next(n for n in manifest_of(folder)["files"] if n.endswith(".png"))


# -- the manifest ------------------------------------------------------------------------------
@pytest.mark.parametrize("text, message", [
    ('[]', "top level: [] is not of type 'object'"),
    ('"abc"', "top level: 'abc' is not of type 'object'"),
    ('{"format": "whitted-bundle", "version": 1}', "top level: missing key 'files'"),
    ('{"format": "whitted-bundle", "version": 2, "files": {}}', "is not a whitted-bundle version 1"),
    ('{"format": "whitted-bundle", "version": 1, "files": {}, "frame": [1]}',
     "frame: [1] is not of type 'integer', 'null'"),
    ('{"format": "whitted-bundle", "version": 1, "files": {}, "frame": 1' + "0" * 300 + "}",
     "frame: must be <= 1,048,574"),
    ('{"format": "whitted-bundle", "version": 1, "files": {}, "frame": 1e400}',
     "frame: inf is not of type 'integer', 'null'"),
    ('{"format": "whitted-bundle", "version": 1, "files": {}, "frame": NaN}',
     "NaN is not a number JSON allows"),
    ('{"format": "whitted-bundle", "format": "whitted-bundle", "version": 1, "files": {}}',
     "key 'format' is given twice"),
    ('{"format": "whitted-bundle", "version": 1, "files": {}, "frame": "abc"}',
     "frame: 'abc' is not of type 'integer', 'null'"),
    ("[" * 100_000, "nested too deep"),
    ("{not json", "not valid JSON"),
])
def test_a_bad_manifest_is_one_clear_scene_error(bundle, text, message):
    (bundle / "bundle.json").write_text(text)
    for read in (core.load_bundle, bundle_bytes, read_manifest):
        with pytest.raises(core.SceneError) as err:
            read(bundle)
        assert message in str(err.value), str(err.value)


def test_every_manifest_error_is_reported_at_once(bundle):
    doc = manifest_of(bundle)
    doc["frame"] = "abc"
    doc["files"]["scene.json"]["sha256"] = "nothex"
    doc["files"]["arrays.npz"]["bytes"] = 8 * 2**30
    doc["files"]["../x"] = {"bytes": 1, "sha256": "0" * 64}
    del doc["files"][texture_member(bundle)]["bytes"]
    set_manifest(bundle, doc)
    with pytest.raises(core.SceneError) as err:
        core.load_bundle(bundle)
    lines = str(err.value).splitlines()
    assert lines[0].endswith("5 errors (export the bundle again or copy the whole folder):")
    text = str(err.value)
    for part in ("frame: 'abc' is not of type", "'nothex' is not a SHA-256",
                 "8,589,934,592 bytes, more than the 4,294,967,296",
                 "member '../x' is not allowed", "missing key 'bytes'"):
        assert part in text, text


def test_the_schema_states_the_limits_of_core_io_manifest():
    s = schema()
    files = s["properties"]["files"]
    assert files["maxProperties"] == MAX_BUNDLE_FILES
    assert s["properties"]["frame"]["maximum"] == MAX_FRAME == -s["properties"]["frame"]["minimum"]
    assert s["properties"]["triangles"]["maximum"] == MAX_TRIANGLES
    for ref, kind in (("scene_member", "scene.json"), ("arrays_member", "arrays.npz"),
                      ("texture_member", "textures")):
        assert s["$defs"][ref]["properties"]["bytes"]["maximum"] == MEMBER_LIMITS[kind]


# -- member names and links --------------------------------------------------------------------
@pytest.mark.parametrize("name", ["../x", "/etc/passwd", "textures/../../x", "textures/a/b",
                                  "textures/..", "scene.json/", "C:\\x", "textures/\u00e9"])
def test_members_outside_the_folder_are_refused_before_opening(bundle, name):
    record_entry = {"bytes": 1, "sha256": "0" * 64}
    doc = manifest_of(bundle)
    doc["files"][name] = record_entry
    set_manifest(bundle, doc)
    for read in (core.load_bundle, bundle_bytes):
        with pytest.raises(core.SceneError, match="is not allowed: a member is scene.json"):
            read(bundle)


def test_a_member_that_is_a_symlink_is_refused_and_not_shipped(tmp_path, bundle):
    secret = tmp_path / "secret.png"
    secret.write_bytes(b"private")
    name = texture_member(bundle)
    (bundle / name).unlink()
    (bundle / name).symlink_to(secret)
    record(bundle, name)
    for read in (core.load_bundle, bundle_bytes):
        with pytest.raises(core.SceneError, match=f"{name}: is a symlink, not a regular file"):
            read(bundle)


def test_a_textures_folder_that_is_a_symlink_is_refused(tmp_path, bundle):
    (bundle / "textures").rename(tmp_path / "elsewhere")
    (bundle / "textures").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(core.SceneError, match="textures is a symlink, not a folder"):
        core.load_bundle(bundle)
    with pytest.raises(core.SceneError, match="textures: is a symlink, not a folder"):
        core.save_bundle(small_scene(tmp_path), bundle)
    assert sorted(p.name for p in (tmp_path / "elsewhere").iterdir()) == sorted(
        n.split("/")[1] for n in manifest_of(bundle)["files"] if n.startswith("textures/"))


@pytest.mark.timeout(60)
def test_a_fifo_as_the_manifest_or_a_member_is_refused_without_waiting(bundle):
    (bundle / "scene.json").unlink()
    os.mkfifo(bundle / "scene.json")
    with pytest.raises(core.SceneError, match="scene.json: is a FIFO"):
        core.load_bundle(bundle)
    (bundle / "bundle.json").unlink()
    os.mkfifo(bundle / "bundle.json")
    with pytest.raises(core.SceneError, match="bundle.json: is a FIFO"):
        core.load_bundle(bundle)


def test_a_texture_the_manifest_does_not_list_is_not_read(tmp_path, bundle):
    doc = json.loads((bundle / "scene.json").read_text())
    image_file = tmp_path / "b.whitted" / "extra.png"
    write_image(np.zeros((2, 2, 4), np.float32), image_file)
    doc["materials"]["t"]["texture"]["path"] = "extra.png"
    (bundle / "scene.json").write_text(json.dumps(doc))
    record(bundle, "scene.json")
    with pytest.raises(core.SceneError, match="'extra.png' is not a file of this bundle"):
        core.load_bundle(bundle)


def test_write_bundle_bytes_refuses_names_outside_the_folder(tmp_path):
    for name in ("../x", "/tmp/x", "textures/../../x", "a/b/c", ""):
        with pytest.raises(core.SceneError, match="is not a member name"):
            write_bundle_bytes({name: b"x"}, tmp_path / "copy")
        assert not (tmp_path / "x").exists() and not (tmp_path / "copy").exists()
    with pytest.raises(core.SceneError, match="expected bytes"):
        write_bundle_bytes({"scene.json": "text"}, tmp_path / "copy")


def test_bundle_bytes_ships_only_what_the_manifest_lists(bundle):
    (bundle / "notes.txt").write_text("mine")
    files = bundle_bytes(bundle)
    assert set(files) == {"bundle.json", *manifest_of(bundle)["files"]}


# -- sizes before reading and inflating --------------------------------------------------------
def test_a_member_larger_than_its_manifest_says_is_not_read(bundle):
    os.truncate(bundle / "arrays.npz", 8 * 2**30)               # sparse: costs no disk
    with pytest.raises(core.SceneError, match=r"arrays.npz does not match its recorded size "
                                              r"\(8,589,934,592 bytes"):
        bundle_bytes(bundle)
    doc = manifest_of(bundle)
    doc["files"]["arrays.npz"]["bytes"] = 8 * 2**30
    set_manifest(bundle, doc)
    with pytest.raises(core.SceneError, match="more than the 4,294,967,296 a bundle member"):
        core.load_bundle(bundle)


def patched_sizes(path, size):
    """The zip's central directory rewritten so that every member claims `size` bytes."""
    data = bytearray(path.read_bytes())
    at = data.find(b"PK\x01\x02")
    while at >= 0:
        data[at + 24:at + 28] = struct.pack("<I", size)
        at = data.find(b"PK\x01\x02", at + 4)
    path.write_bytes(bytes(data))


def test_zip_members_that_claim_gigabytes_are_refused_before_inflating(bundle):
    patched_sizes(bundle / "arrays.npz", 0xF0000000)               # 4 GB each, 8 GB in all
    record(bundle, "arrays.npz")
    with pytest.raises(core.SceneError, match=r"inflate to [\d,]+ bytes, more than the "
                                              r"4,294,967,296"):
        core.load_bundle(bundle)


def forged_arrays(bundle, arrays):
    np.savez(bundle / "arrays.npz", **arrays)
    record(bundle, "arrays.npz")


def test_an_npy_header_claiming_a_billion_rows_is_refused_before_allocating(bundle):
    """A sound zip (its CRCs right) whose member's .npy header claims 24 GB of vertices."""
    path = bundle / "arrays.npz"
    with zipfile.ZipFile(path) as z:
        kept = {n: z.read(n) for n in z.namelist() if n != "mesh0.vertices.npy"}
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (1_000_000_000, 3)})
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("mesh0.vertices.npy", header.getvalue() + bytes(96))
        for name, data in kept.items():
            z.writestr(name, data)
    record(bundle, "arrays.npz")
    with pytest.raises(core.SceneError, match=r"mesh0.vertices.npy claims shape "
                                              r"\(1000000000, 3\)"):
        core.load_bundle(bundle)


@pytest.mark.parametrize("arrays, message", [
    ({"mesh0.vertices": np.array([["a", "b", "c"]] * 4)}, "holds <U1 values; a mesh's vertices"),
    ({"mesh0.triangles": np.array([[0.5, 1, 2]])}, "a mesh's triangles are integers"),
    ({"../../x": np.zeros(3)}, "'../../x.npy' is not a mesh array"),
    ({"mesh0.material_indices": np.array([-1, 0])}, "material_indices: -1 is not an index"),
    ({"mesh0.material_indices": np.array([2**63, 0], np.uint64)},
     "material_indices: 9223372036854775808 is not an index"),
])
def test_mesh_arrays_of_the_wrong_kind_are_refused(bundle, arrays, message):
    with zipfile.ZipFile(bundle / "arrays.npz") as z:
        kept = {n[:-4]: np.lib.format.read_array(z.open(n)) for n in z.namelist()}
    forged_arrays(bundle, {**kept, **arrays})
    with pytest.raises(core.SceneError, match=message):
        core.load_bundle(bundle)


def test_arrays_that_are_not_a_zip_are_refused(bundle):
    np.save(bundle / "arrays.npz", np.zeros(3))
    os.replace(bundle / "arrays.npz.npy", bundle / "arrays.npz")
    record(bundle, "arrays.npz")
    with pytest.raises(core.SceneError, match="is not a .npz \\(zip\\) archive"):
        core.load_bundle(bundle)


# -- nothing but SceneError --------------------------------------------------------------------
@pytest.mark.parametrize("folder", [5, None, b"bytes", "nowhere", "x" * 300, "f.txt"])
def test_load_bundle_of_something_that_is_not_a_bundle_folder(tmp_path, monkeypatch, folder):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.txt").write_text("")
    with pytest.raises(core.SceneError):
        core.load_bundle(folder)


@pytest.mark.parametrize("kwargs, message", [
    ({"frame": "abc"}, "frame must be a whole number"),
    ({"frame": [1]}, "frame must be a whole number"),
    ({"frame": 10**300}, "frame must be a whole number"),
    ({"frame": True}, "frame must be a whole number"),
    ({"settings": "fast"}, "settings must be a core.RenderSettings"),
])
def test_save_bundle_arguments_are_checked(tmp_path, kwargs, message):
    with pytest.raises(core.SceneError, match=message):
        core.save_bundle(small_scene(tmp_path), tmp_path / "b", **kwargs)
    assert not (tmp_path / "b").exists()


def test_save_bundle_into_a_file_or_a_loop_is_a_scene_error(tmp_path):
    (tmp_path / "file").write_text("mine")
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    for folder, message in (("file", "is a regular file, not a folder"),
                            ("loop", "a symlink on the path loops"), ("x" * 300, "shorter")):
        with pytest.raises(core.SceneError, match=message):
            core.save_bundle(small_scene(tmp_path), tmp_path / folder)
    assert (tmp_path / "file").read_text() == "mine"
    with pytest.raises(core.SceneError, match="scene must be a core.Scene"):
        core.save_bundle("scene", tmp_path / "b")


# -- what save_bundle may remove ---------------------------------------------------------------
def test_save_bundle_keeps_a_users_files_and_removes_only_its_own(tmp_path, bundle):
    (bundle / "notes.txt").write_text("mine")
    (bundle / "textures" / "my.png").write_text("mine too")
    old = set(manifest_of(bundle)["files"])
    scene = small_scene(tmp_path)
    scene.materials[0].texture = core.ImageTexture(np.full((2, 2, 3), 0.1, np.float32))
    core.save_bundle(scene, bundle)
    new = set(manifest_of(bundle)["files"])
    gone = old - new
    assert gone and not any((bundle / name).exists() for name in gone)   # stale, removed
    assert (bundle / "notes.txt").read_text() == "mine"
    assert (bundle / "textures" / "my.png").read_text() == "mine too"
    assert "notes.txt" not in new and "textures/my.png" not in new
    assert core.load_bundle(bundle).camera.width == 8


def test_save_bundle_touches_nothing_in_a_folder_with_a_foreign_manifest(tmp_path):
    folder = tmp_path / "f"
    folder.mkdir()
    (folder / "scene.json").write_text("mine")
    for manifest in ('{"files": {"scene.json": {}}}', "[]", "{oops",
                     '{"format": "whitted-bundle", "files": {"../scene.json": {}}}'):
        (folder / "bundle.json").write_text(manifest)
        with pytest.raises(core.SceneError, match="give a new or empty folder"):
            core.save_bundle(small_scene(tmp_path), folder)
        assert (folder / "scene.json").read_text() == "mine"
        assert sorted(p.name for p in folder.iterdir()) == ["bundle.json", "scene.json"]


def test_save_bundle_writes_over_a_planted_link_not_through_it(tmp_path, bundle):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (bundle / "scene.json").unlink()
    (bundle / "scene.json").symlink_to(victim)
    core.save_bundle(small_scene(tmp_path), bundle)
    assert victim.read_text() == "precious"
    assert not (bundle / "scene.json").is_symlink()


def test_save_bundle_refuses_to_write_over_a_texture_it_reads(tmp_path):
    folder = tmp_path / "b"
    folder.mkdir()
    scene = small_scene(tmp_path)
    os.replace(tmp_path / "tex.png", folder / "arrays.npz")
    # a texture whose file is where the bundle writes its arrays (pixels given: a PNG
    # named .npz is refused on reading now, its name and content disagreeing)
    scene.materials[0].texture = core.ImageTexture(pixels=np.full((2, 2, 3), 0.5),
                                                   path=str(folder / "arrays.npz"))
    (folder / "bundle.json").write_text(json.dumps(
        {"format": "whitted-bundle", "version": 1, "files": {}}))
    with pytest.raises(core.SceneError, match="would be written over by the bundle's arrays.npz"):
        core.save_bundle(scene, folder)


# -- fuzzing: whatever a bundle holds, SceneError or a scene -----------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

FUZZ = settings(deadline=None, derandomize=True, database=None, max_examples=60,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
json_value = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(),
              st.text(max_size=8), st.sampled_from(["../x", "/etc/passwd", "textures/..",
                                                    "0" * 64, "scene.json"])),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=8)


def sound_bundle_copy(tmp_path_factory, source) -> "os.PathLike":
    import shutil
    target = tmp_path_factory.mktemp("fuzz") / "b.whitted"
    shutil.copytree(source, target, symlinks=True)
    return target


@pytest.fixture(scope="module")
def fuzz_source(tmp_path_factory):
    folder = tmp_path_factory.mktemp("source")
    return core.save_bundle(small_scene(folder), folder / "b.whitted", frame=1)


def must_load_or_refuse(folder) -> None:
    """A scene (a damaged texture is magenta, with a warning) or a SceneError: nothing else."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.SceneWarning)
            core.load_bundle(folder)
    except core.SceneError as exc:
        assert str(exc)


@FUZZ
@given(path=st.lists(st.sampled_from(["files", "frame", "format", "version", "triangles",
                                      "scene.json", "arrays.npz", "bytes", "sha256"]),
                     min_size=1, max_size=3),
       value=json_value)
def test_fuzzed_manifests_load_or_raise_scene_error(tmp_path_factory, fuzz_source, path, value):
    folder = sound_bundle_copy(tmp_path_factory, fuzz_source)
    doc = manifest_of(folder)
    node = doc
    for key in path[:-1]:
        child = node.get(key) if isinstance(node, dict) else None
        if not isinstance(child, dict):
            break
        node = child
    node[path[-1]] = value
    set_manifest(folder, doc)
    must_load_or_refuse(folder)


@FUZZ
@given(member=st.sampled_from(["arrays.npz", "scene.json", "texture"]),
       edits=st.lists(st.tuples(st.floats(0, 1), st.binary(min_size=1, max_size=8)),
                      min_size=1, max_size=4))
def test_fuzzed_member_bytes_load_or_raise_scene_error(tmp_path_factory, fuzz_source, member,
                                                       edits):
    """Bytes overwritten anywhere in a member, its manifest entry forged to match."""
    folder = sound_bundle_copy(tmp_path_factory, fuzz_source)
    name = texture_member(folder) if member == "texture" else member
    data = bytearray((folder / name).read_bytes())
    for where, patch in edits:
        at = int(where * (len(data) - 1))
        data[at:at + len(patch)] = patch
    (folder / name).write_bytes(bytes(data))
    record(folder, name)
    must_load_or_refuse(folder)
