"""Scene bundles: one folder per scene (a frame) that moves between machines as it is.

    frame_0001.whitted/
      bundle.json     manifest: format, version, frame, each file's size and SHA-256
      scene.json      the scene file of core/io/scenefile.py, its meshes' arrays left empty
      arrays.npz      the meshes' arrays, uncompressed ("mesh<k>.vertices", …)
      textures/       image textures, named by content hash

The JSON is written and read by core/io/scenefile.py, so a bundle means exactly what a scene
file does; only the bulk moves to the .npz, because a million triangles as JSON lists take
tens of seconds to write and read. A texture read from a file is copied in as that file
when decoding the copy gives the texture's pixels back exactly; any other (a Blender image,
pixels made in code) is stored as its linear float32 pixels (.npy). So a bundle renders bit
for bit what the scene it was saved from renders.

A bundle is untrusted input. Its manifest is checked against bundle.schema.json
(core/io/manifest.py); each member is a plain file inside the folder, checked with lstat
before it is opened and opened without following a link; its size is checked against the
manifest (and so a limit) before it is read, and the arrays' sizes inside the .npz before
they are inflated. load_bundle and save_bundle raise core.SceneError and nothing else.
save_bundle replaces and removes only the files its own earlier manifest recorded: a user's
other files in the folder stay.
"""
from __future__ import annotations

import hashlib
import io
import json
import math
import os
import re
import stat
import zipfile
import zlib
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from ..checks import is_whole, short
from ..errors import SceneError
from ..scene.image import MAX_TEXTURE_FILE_BYTES, read_image, write_atomically
from ..scene.material import ImageTexture
from ..scene.scene import Mesh, Scene
from ..settings import RenderSettings
from .manifest import (
    ARRAYS,
    FORMAT,
    MANIFEST,
    MAX_ARRAYS_BYTES,
    MAX_ARRAYS_DIRECTORY_BYTES,
    MAX_FRAME,
    MAX_MANIFEST_BYTES,
    MEMBER_HINT,
    MEMBER_NAME,
    SCENE,
    TEXTURES,
    VERSION,
    many,
    member_limit,
    parse,
    previous_members,
)
from .pathcheck import (
    PathRefused,
    check_output_folder,
    file_kind,
    identity,
    name_problem,
    open_inside,
    open_regular,
    os_phrase,
    scene_inputs,
    shown,
)
from .scenefile import RENDER_KEYS, _Loader, scene_document

__all__ = ["FORMAT", "VERSION", "MANIFEST", "SCENE", "ARRAYS", "TEXTURES", "save_bundle",
           "load_bundle", "load_bundle_with_settings", "read_manifest", "bundle_bytes",
           "write_bundle_bytes"]

# pass_index: the Object Index per triangle; uv_mask: which triangles have a UV map
MESH_ARRAYS = ("vertices", "triangles", "normals", "uvs", "material_indices", "pass_index",
               "uv_mask")
# An .npz member: "mesh<k>.<array>.npy", and the kinds of number each array may hold.
ARRAY_MEMBER = re.compile(r"mesh(\d{1,9})\.(vertices|triangles|normals|uvs|material_indices|"
                          r"pass_index|uv_mask)\.npy")
ARRAY_KINDS = {"vertices": "f", "normals": "f", "uvs": "f", "triangles": "iu",
               "material_indices": "iu", "pass_index": "iu", "uv_mask": "b"}
_KIND_WORDS = {"f": "floats", "iu": "integers", "b": "booleans"}
_PLACEHOLDER_PIXELS = np.zeros((1, 1, 3), np.float32)
_CHUNK = 1 << 20
FOLDER_FIX = "give a new or empty folder, or one that an earlier save_bundle wrote"
COPY_FIX = "copy the whole bundle folder again"


# -- the API ---------------------------------------------------------------------------------
def save_bundle(scene: Scene, folder, settings: RenderSettings | None = None, *,
                frame: int | None = None) -> Path:
    """Write `scene` (and the render settings, if given) as a bundle folder; returns it.

    The folder is new or empty, or holds a bundle an earlier save wrote: then only the
    files its manifest records are replaced or removed."""
    _check_save_arguments(scene, folder, settings, frame)
    folder = check_output_folder(folder, FOLDER_FIX)
    try:
        return _save(scene, folder, settings, None if frame is None else int(frame))
    except OSError as exc:
        raise SceneError(f"{shown(folder)}: the bundle cannot be written "
                         f"({os_phrase(exc)})") from None


def load_bundle(folder) -> Scene:
    return load_bundle_with_settings(folder)[0]


def load_bundle_with_settings(folder) -> tuple[Scene, dict]:
    """The scene and its "render" section (RenderSettings fields), after checking the
    manifest and that every file it lists is there: a plain file of its recorded size
    and hash. SceneError, and nothing else, for any bundle that is not sound."""
    folder = _bundle_folder(folder)
    try:
        manifest = read_manifest(folder)
        arrays = _read_arrays(folder)
        return _BundleLoader(folder / SCENE, arrays, set(manifest["files"])).load()
    except SceneError:
        raise
    except (OSError, ValueError, TypeError, KeyError, IndexError, OverflowError, EOFError,
            zipfile.BadZipFile, zlib.error) as exc:
        # The last net: whatever a hostile bundle gets past the checks before still ends
        # in one clear error rather than a traceback.
        raise SceneError(f"{shown(folder)}: is not a readable scene bundle "
                         f"({type(exc).__name__}: {short(str(exc), 120)}); {COPY_FIX}") from None


def read_manifest(folder, *, verify: bool = True) -> dict:
    """The manifest, checked, with every member it lists checked to be a plain file of its
    recorded size; with `verify`, of its recorded hash too (which reads every byte)."""
    folder = _bundle_folder(folder)
    manifest, _ = _manifest(folder)
    problems = [problem for name, entry in manifest["files"].items()
                if (problem := _member(folder, name, entry, verify=verify)[1])]
    if problems:
        raise many(shown(folder), problems, COPY_FIX)
    return manifest


def bundle_bytes(folder) -> dict[str, bytes]:
    """The manifest and every file it lists, by member name, each checked as it is read:
    what ships to a worker without a shared file system. Files it does not list (a user's
    notes, say) stay behind."""
    folder = _bundle_folder(folder)
    manifest, raw = _manifest(folder)
    files, problems = {MANIFEST: raw}, []
    for name, entry in manifest["files"].items():
        data, problem = _member(folder, name, entry, verify=True, keep=True)
        if problem:
            problems.append(problem)
        else:
            files[name] = data
    if problems:
        raise many(shown(folder), problems, COPY_FIX)
    return files


def write_bundle_bytes(files: dict[str, bytes], folder) -> Path:
    """bundle_bytes' files written into `folder`, refused unless every name is a member
    name (no '..', no absolute path) and every size within its limit; the folder is
    checked on loading, as any bundle is."""
    if not isinstance(files, dict):
        raise SceneError(f"bundle files: expected a dict of name to bytes, got "
                         f"{type(files).__name__}")
    problems = [p for name, data in files.items() if (p := _sent_file_problem(name, data))]
    if problems:
        raise many("bundle files", problems, "send what bundle_bytes gives")
    folder = check_output_folder(folder, FOLDER_FIX)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            _write_member(folder, name, data)
    except OSError as exc:
        raise SceneError(f"{shown(folder)}: the bundle cannot be written "
                         f"({os_phrase(exc)})") from None
    return folder


# -- saving ----------------------------------------------------------------------------------
def _check_save_arguments(scene, folder, settings, frame) -> None:
    if not isinstance(scene, Scene):
        raise SceneError(f"save_bundle: scene must be a core.Scene, got {type(scene).__name__}")
    if not isinstance(folder, (str, os.PathLike)):
        raise SceneError(f"save_bundle: folder must be a path, got {type(folder).__name__}")
    if settings is not None and not isinstance(settings, RenderSettings):
        raise SceneError(f"save_bundle: settings must be a core.RenderSettings or None, got "
                         f"{type(settings).__name__}")
    if frame is not None and not (is_whole(frame) and -MAX_FRAME <= frame <= MAX_FRAME):
        raise SceneError(f"save_bundle: frame must be a whole number from {-MAX_FRAME:,} to "
                         f"{MAX_FRAME:,}, or None; got {short(frame)}")


def _save(scene: Scene, folder: Path, settings, frame) -> Path:
    """Members first, then the manifest, then what the earlier manifest listed and this
    one does not: until the new manifest is in place the old one still names every file
    a save here may remove, so an interrupted save can be repeated."""
    scene.validate()
    earlier = _previous_members(folder)
    _refuse_inputs_as_members(scene, folder)
    doc = scene_document(_skeleton(scene))
    folder.mkdir(parents=True, exist_ok=True)
    written: dict[str, dict] = {}
    for material_doc, name in zip(doc["materials"].values(),
                                  _save_textures(scene, folder, written)):
        if name is not None:
            material_doc["texture"]["path"] = name
    if scene.world.texture is not None:         # the environment image, saved the same way
        doc["world"]["texture"]["path"] = _save_texture(scene.world.texture.image, folder,
                                                        written)
    if settings is not None:
        doc["render"] = _render_section(settings)
    written[SCENE] = _write_member(folder, SCENE, (json.dumps(doc, indent=1) + "\n").encode())
    written[ARRAYS] = _write_arrays(folder, _mesh_arrays(scene))
    manifest = {"format": FORMAT, "version": VERSION, "frame": frame,
                "triangles": scene.triangle_count, "files": dict(sorted(written.items()))}
    _write_member(folder, MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())
    _remove_members(folder, earlier - set(written))
    return folder


def _previous_members(folder: Path) -> set[str]:
    """The members an earlier save_bundle recorded here; empty for a new or empty folder.
    SceneError for a folder that holds anything else, which is left as it is."""
    try:
        entries = os.listdir(folder)
    except FileNotFoundError:
        return set()
    if not entries:
        return set()
    if MANIFEST not in entries:
        raise SceneError(f"{shown(folder)}: exists and is not a scene bundle; give a new or "
                         f"empty folder")
    try:
        stream, _ = open_inside(folder, MANIFEST)
    except PathRefused as exc:
        raise SceneError(f"{shown(folder)}: {exc}; {FOLDER_FIX}") from None
    with stream:
        raw = stream.read(MAX_MANIFEST_BYTES + 1)
    if len(raw) > MAX_MANIFEST_BYTES:
        raise SceneError(f"{shown(folder / MANIFEST)}: more than {MAX_MANIFEST_BYTES:,} bytes, "
                         f"not a manifest save_bundle wrote; {FOLDER_FIX}")
    return previous_members(raw, shown(folder / MANIFEST))


def _refuse_inputs_as_members(scene: Scene, folder: Path) -> None:
    """A texture the scene was read from must not be a file the bundle writes over."""
    members = {identity(folder / name): name for name in (SCENE, ARRAYS, MANIFEST)}
    for what, path in scene_inputs(scene):
        name = members.get(identity(path))
        if name is not None:
            raise SceneError(f"{shown(path)}: is {what} and would be written over by the "
                             f"bundle's {name}; save the bundle to another folder")


def _remove_members(folder: Path, names: set[str]) -> None:
    """Remove members an earlier save wrote that this one did not: plain files only, in
    the folder or its plain textures/ folder, never through a link."""
    textures = folder / TEXTURES
    plain_textures = textures.is_dir() and not textures.is_symlink()
    for name in sorted(names):
        if name.startswith(f"{TEXTURES}/") and not plain_textures:
            continue
        try:
            if stat.S_ISREG(os.lstat(folder / name).st_mode):
                os.unlink(folder / name)
        except FileNotFoundError:
            continue
    if plain_textures and not any(textures.iterdir()):
        textures.rmdir()


def _skeleton(scene: Scene) -> Scene:
    """The scene with empty mesh arrays and stand-in textures, for scene_document: the
    arrays go to the .npz and the textures to textures/ instead of into the JSON."""
    meshes = [Mesh(np.empty((0, 3)), np.empty((0, 3), np.int32), np.unique(m.materials),
                   None if m.normals is None else np.empty((0, 3)),
                   None if m.uvs is None else np.empty((0, 2)), m.name)
              for m in scene.meshes]
    materials = [replace(m, texture=ImageTexture(_PLACEHOLDER_PIXELS, path="texture"))
                 if isinstance(m.texture, ImageTexture) else m for m in scene.materials]
    world = scene.world
    if world.texture is not None:
        world = replace(world, texture=replace(
            world.texture, image=ImageTexture(_PLACEHOLDER_PIXELS, path="texture")))
    return replace(scene, meshes=meshes, materials=materials, world=world)


def _mesh_arrays(scene: Scene) -> dict[str, np.ndarray]:
    arrays = {}
    for k, mesh in enumerate(scene.meshes):
        used = np.unique(mesh.materials)
        values = {"vertices": mesh.vertices, "triangles": mesh.triangles,
                  "normals": mesh.normals, "uvs": mesh.uvs,
                  # scene_document names the used materials in sorted order: index that list
                  "material_indices": (np.searchsorted(used, mesh.materials).astype(np.int32)
                                       if len(used) > 1 else None),
                  "pass_index": mesh.pass_index, "uv_mask": mesh.uv_mask}
        arrays.update({f"mesh{k}.{name}": value for name, value in values.items()
                       if value is not None})
    return arrays


def _save_textures(scene: Scene, folder: Path, written: dict) -> list[str | None]:
    """Each material's texture file inside the bundle (None: no image texture)."""
    return [_save_texture(m.texture, folder, written) if isinstance(m.texture, ImageTexture)
            else None for m in scene.materials]


def _decodes_to(path: Path, texture: ImageTexture) -> bool:
    """Whether the copied file reads back as the texture's pixels (a file whose name and
    content disagree, or a format Whitted does not decode, does not read at all)."""
    try:
        return np.array_equal(ImageTexture(read_image(path, texture.colorspace)).pixels,
                              texture.pixels)
    except SceneError:
        return False


def _save_texture(texture: ImageTexture, folder: Path, written: dict) -> str:
    data = _source_bytes(texture.path)
    if data is not None:
        name = f"{TEXTURES}/{_sha256(data)[:32]}{_suffix(texture.path)}"
        there_before = os.path.lexists(folder / name)
        written[name] = _write_member(folder, name, data)
        if _decodes_to(folder / name, texture):
            return name
        del written[name]                   # the file decodes to other pixels: store those
        if not there_before:
            os.unlink(folder / name)
    pixels = np.ascontiguousarray(texture.pixels, dtype=np.float32)
    name = f"{TEXTURES}/{_sha256(pixels.tobytes() + str(pixels.shape).encode())[:32]}.npy"
    stream = io.BytesIO()
    np.save(stream, pixels)
    written[name] = _write_member(folder, name, stream.getvalue())
    return name


def _source_bytes(path: str | None) -> bytes | None:
    """A texture's file as it is on disk, if it is a regular file within the texture
    limit; None otherwise (its pixels are stored instead)."""
    if not path:
        return None
    try:
        with open_regular(path) as stream:
            data = stream.read(MAX_TEXTURE_FILE_BYTES + 1)
    except (OSError, ValueError):           # PathRefused is a ValueError
        return None
    return data if len(data) <= MAX_TEXTURE_FILE_BYTES else None


def _suffix(path: str) -> str:
    """The source's suffix if it can be part of a member name (textures are decoded by
    content, so nothing is lost without it)."""
    suffix = Path(path).suffix.lower()
    return suffix if re.fullmatch(r"\.[a-z0-9]{1,8}", suffix) else ""


def _write_member(folder: Path, name: str, data: bytes) -> dict:
    """Write one member whole (a temporary file renamed over it, so a link planted in its
    place is replaced, never followed); its manifest entry."""
    if name.startswith(f"{TEXTURES}/"):
        _plain_textures_folder(folder)
    write_atomically(folder / name, lambda stream: stream.write(data))
    return {"bytes": len(data), "sha256": _sha256(data)}


def _write_arrays(folder: Path, arrays: dict) -> dict:
    path = write_atomically(folder / ARRAYS, lambda stream: np.savez(stream, **arrays))
    with open_regular(path) as stream:
        digest, _ = _digest(stream, MAX_ARRAYS_BYTES, keep=False)
    return {"bytes": os.stat(path).st_size, "sha256": digest}


def _plain_textures_folder(folder: Path) -> None:
    path = folder / TEXTURES
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        path.mkdir()
        return
    if not stat.S_ISDIR(mode):
        raise SceneError(f"{shown(path)}: is {file_kind(mode)}, not a folder; a bundle "
                         f"writes its textures into a plain folder; remove it")


def _render_section(settings: RenderSettings) -> dict:
    return {f.name: getattr(settings, f.name) for f in fields(settings)
            if f.name in RENDER_KEYS}


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _digest(stream, size: int, keep: bool) -> tuple[str, bytes | None]:
    """The SHA-256 of at most `size` + 1 bytes of `stream`, read in chunks; the bytes
    too with `keep`."""
    h, parts, left = hashlib.sha256(), [], size + 1
    while left > 0 and (chunk := stream.read(min(_CHUNK, left))):
        h.update(chunk)
        left -= len(chunk)
        if keep:
            parts.append(chunk)
    return h.hexdigest(), (b"".join(parts) if keep else None)


def _sent_file_problem(name, data) -> str | None:
    if not isinstance(name, str) or not (name == MANIFEST or MEMBER_NAME.fullmatch(name)):
        return f"{short(name)} is not a member name ({MEMBER_HINT})"
    if not isinstance(data, bytes):
        return f"{name}: expected bytes, got {type(data).__name__}"
    limit = MAX_MANIFEST_BYTES if name == MANIFEST else member_limit(name)
    if len(data) > limit:
        return f"{name}: {len(data):,} bytes, more than the {limit:,} a member may hold"
    return None


# -- loading ---------------------------------------------------------------------------------
def _bundle_folder(folder) -> Path:
    if not isinstance(folder, (str, os.PathLike)) or not isinstance(os.fspath(folder), str):
        raise SceneError(f"a bundle is a folder path, got {short(folder)}")
    text = os.fspath(folder)
    problem = name_problem(text)
    if problem:
        raise SceneError(f"{shown(text)}: {problem}")
    try:
        mode = os.stat(text).st_mode
    except OSError as exc:
        raise SceneError(f"{shown(text)}: not a scene bundle ({os_phrase(exc)})") from None
    if not stat.S_ISDIR(mode):
        raise SceneError(f"{shown(text)}: is {file_kind(mode)}, not a scene bundle folder")
    return Path(text)


def _manifest(folder: Path) -> tuple[dict, bytes]:
    """The checked manifest and its bytes, read no further than its limit."""
    where = shown(folder / MANIFEST)
    try:
        stream, st = open_inside(folder, MANIFEST)
    except FileNotFoundError:
        raise SceneError(f"{shown(folder)}: not a scene bundle (no {MANIFEST}); write one "
                         f"with core.save_bundle") from None
    except PathRefused as exc:
        raise SceneError(f"{shown(folder)}: {exc}") from None
    except OSError as exc:
        raise SceneError(f"{where}: cannot be read ({os_phrase(exc)})") from None
    with stream:
        if st.st_size > MAX_MANIFEST_BYTES:
            raise SceneError(f"{where}: {st.st_size:,} bytes; a manifest holds at most "
                             f"{MAX_MANIFEST_BYTES:,}")
        raw = stream.read(MAX_MANIFEST_BYTES + 1)
    if len(raw) > MAX_MANIFEST_BYTES:           # it grew since the stat
        raise SceneError(f"{where}: more than {MAX_MANIFEST_BYTES:,} bytes; a manifest holds "
                         f"at most that")
    return parse(raw, where), raw


def _member(folder: Path, name: str, entry: dict, *, verify: bool,
            keep: bool = False) -> tuple[bytes | None, str | None]:
    """(its bytes if `keep`, the problem or None) for one member the manifest lists: a
    plain file, of the recorded size (checked before a byte is read), of the recorded
    hash if `verify`."""
    try:
        stream, st = open_inside(folder, name)
    except FileNotFoundError:
        return None, f"{name} is missing"
    except PathRefused as exc:
        return None, str(exc)
    except OSError as exc:
        return None, f"{name}: cannot be read ({os_phrase(exc)})"
    with stream:
        if st.st_size != entry["bytes"]:
            return None, (f"{name} does not match its recorded size ({st.st_size:,} bytes; "
                          f"the manifest says {entry['bytes']:,})")
        if not verify:
            return None, None
        try:
            digest, data = _digest(stream, entry["bytes"], keep)
        except OSError as exc:
            return None, f"{name}: cannot be read ({os_phrase(exc)})"
    if digest != entry["sha256"]:
        return None, f"{name} does not match its recorded hash"
    return data, None


def _read_arrays(folder: Path) -> dict[str, np.ndarray]:
    """The meshes' arrays from arrays.npz, each member's size checked before it is
    inflated and its .npy header against that size before it is read."""
    where = shown(folder / ARRAYS)
    stream, _ = open_inside(folder, ARRAYS)
    with stream:
        _check_zip_directory(stream, where)
        with zipfile.ZipFile(stream) as archive:
            infos = _checked_array_members(archive.infolist(), where)
            return {info.filename[:-4]: _read_array(archive, info, where) for info in infos}


def _check_zip_directory(stream, where: str) -> None:
    """zipfile parses an archive's whole table of members when it opens one: bound it.
    (_EndRecData is private, but has read the end record this way since Python 2.)"""
    end = zipfile._EndRecData(stream)
    if end is None:
        raise SceneError(f"{where}: is not a .npz (zip) archive; {COPY_FIX}")
    if end[zipfile._ECD_SIZE] > MAX_ARRAYS_DIRECTORY_BYTES:
        raise SceneError(f"{where}: its table of members is {end[zipfile._ECD_SIZE]:,} bytes, "
                         f"more than the {MAX_ARRAYS_DIRECTORY_BYTES:,} a bundle's may be")
    stream.seek(0)


def _checked_array_members(infos: list, where: str) -> list:
    names = [info.filename for info in infos]
    problems = [f"{short(n)} is not a mesh array (mesh<k>.<vertices|triangles|normals|uvs|"
                f"material_indices|pass_index|uv_mask>.npy)" for n in names
                if not ARRAY_MEMBER.fullmatch(n)]
    problems += [f"{short(n)} is in it twice" for n in sorted(set(names)) if names.count(n) > 1]
    total = sum(info.file_size for info in infos)
    if total > MAX_ARRAYS_BYTES:
        problems.append(f"its members inflate to {total:,} bytes, more than the "
                        f"{MAX_ARRAYS_BYTES:,} a bundle's arrays may hold")
    if problems:
        raise many(where, problems, COPY_FIX)
    return infos


def _read_array(archive: zipfile.ZipFile, info: zipfile.ZipInfo, where: str) -> np.ndarray:
    """One mesh array, after its header has been checked: numbers of the right kind, and
    a shape whose bytes are what the member holds (a header claiming 10⁹ rows in a small
    member is refused before NumPy allocates them)."""
    array = ARRAY_MEMBER.fullmatch(info.filename)[2]
    with archive.open(info) as member:
        shape, dtype, header = _npy_header(member, f"{where}: {info.filename}")
    if dtype.hasobject or dtype.kind not in ARRAY_KINDS[array] or dtype.itemsize > 8:
        raise SceneError(f"{where}: {info.filename} holds {dtype} values; a mesh's {array} "
                         f"are {_KIND_WORDS[ARRAY_KINDS[array]]}")
    claimed = header + math.prod(shape) * dtype.itemsize
    if claimed != info.file_size:
        raise SceneError(f"{where}: {info.filename} claims shape {shape} of {dtype} "
                         f"({claimed:,} bytes) but holds {info.file_size:,}; {COPY_FIX}")
    with archive.open(info) as member:
        return np.lib.format.read_array(member, allow_pickle=False)


def _npy_header(member, where: str) -> tuple[tuple, np.dtype, int]:
    fmt = np.lib.format
    try:
        version = fmt.read_magic(member)
        read = {(1, 0): fmt.read_array_header_1_0, (2, 0): fmt.read_array_header_2_0}[version]
        shape, _, dtype = read(member)
    except (ValueError, KeyError, EOFError, OSError) as exc:
        raise SceneError(f"{where}: is not a NumPy array as np.save writes one "
                         f"({short(str(exc), 80)})") from None
    return shape, dtype, member.tell()


class _BundleLoader(_Loader):
    """core/io/scenefile.py's loader, with each mesh's arrays taken from the .npz and
    textures only from the bundle's own members."""

    def __init__(self, path: Path, arrays: dict, members: set):
        super().__init__(path)
        self.arrays, self.members = arrays, members

    def texture(self, spec: dict, where: str):
        if spec["type"] == "image" and spec["path"] not in self.members:
            raise SceneError(f"path: {short(spec['path'])} is not a file of this bundle (its "
                             f"manifest lists what a bundle may read); {COPY_FIX}")
        return super().texture(spec, where)

    def mesh(self, scene, obj, where, names, name):
        k = len(scene.meshes)       # meshes are added in the order they were saved
        filled = dict(obj)
        for array in MESH_ARRAYS:
            key = f"mesh{k}.{array}"
            if key in self.arrays:
                filled[array] = self.arrays[key]
        if isinstance(filled.get("material_indices"), np.ndarray):
            filled["material_indices"] = _indices(filled["material_indices"])
        super().mesh(scene, filled, where, names, name)


def _indices(values: np.ndarray) -> np.ndarray:
    """Material indices as int64, refusing what a cast would wrap (a negative index, or
    an unsigned one past 2**63) into an index that silently picks another material."""
    if values.size and values.dtype.kind == "i" and values.min() < 0:
        raise SceneError(f"material_indices: {int(values.min())} is not an index into "
                         f"materials; {COPY_FIX}")
    if values.size and values.dtype == np.uint64 and values.max() >= np.uint64(2**63):
        raise SceneError(f"material_indices: {int(values.max())} is not an index into "
                         f"materials; {COPY_FIX}")
    return values.astype(np.int64)
