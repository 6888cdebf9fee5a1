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
"""
from __future__ import annotations

import hashlib
import json
import shutil
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from ..errors import SceneError
from ..scene.image import read_image
from ..scene.material import ImageTexture
from ..scene.scene import Mesh, Scene
from ..settings import RenderSettings
from .scenefile import RENDER_KEYS, _Loader, scene_document

FORMAT = "whitted-bundle"
VERSION = 1
MANIFEST, SCENE, ARRAYS, TEXTURES = "bundle.json", "scene.json", "arrays.npz", "textures"
MESH_ARRAYS = ("vertices", "triangles", "normals", "uvs", "material_indices")
_PLACEHOLDER_PIXELS = np.zeros((1, 1, 3), np.float32)


def save_bundle(scene: Scene, folder, settings: RenderSettings | None = None, *,
                frame: int | None = None) -> Path:
    """Write `scene` (and the render settings, if given) as a bundle folder; returns it."""
    folder = Path(folder)
    scene.validate()
    _clear(folder)
    arrays = _mesh_arrays(scene)
    doc = scene_document(_skeleton(scene))
    textures = _save_textures(scene, folder / TEXTURES)
    for material_doc, path in zip(doc["materials"].values(), textures):
        if path is not None:
            material_doc["texture"]["path"] = path
    if scene.world.texture is not None:         # the environment image, saved the same way
        doc["world"]["texture"]["path"] = _save_texture(scene.world.texture.image,
                                                        folder / TEXTURES)
    if settings is not None:
        doc["render"] = _render_section(settings)
    (folder / SCENE).write_text(json.dumps(doc, indent=1) + "\n")
    np.savez(folder / ARRAYS, **arrays)
    manifest = {"format": FORMAT, "version": VERSION, "frame": frame,
                "triangles": scene.triangle_count, "files": _file_table(folder)}
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
    return folder


def load_bundle(folder) -> Scene:
    return load_bundle_with_settings(folder)[0]


def load_bundle_with_settings(folder) -> tuple[Scene, dict]:
    """The scene and its "render" section (RenderSettings fields), after checking that
    every file the manifest lists is there with its recorded hash."""
    folder = Path(folder)
    read_manifest(folder)
    with np.load(folder / ARRAYS) as arrays:
        return _BundleLoader(folder / SCENE, arrays).load()


def read_manifest(folder) -> dict:
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise SceneError(f"{folder}: not a scene bundle (no {MANIFEST}); write one with "
                         f"core.save_bundle")
    try:
        manifest = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SceneError(f"{path}: cannot be read ({exc})") from None
    if manifest.get("format") != FORMAT or manifest.get("version") != VERSION:
        raise SceneError(f"{path}: format {manifest.get('format')!r} version "
                         f"{manifest.get('version')!r} is not a {FORMAT} version {VERSION}")
    for name, expected in manifest["files"].items():
        actual = _file_entry(folder / name) if (folder / name).is_file() else None
        if actual != expected:
            what = "is missing" if actual is None else "does not match its recorded hash"
            raise SceneError(f"{folder}: {name} {what}; copy the whole bundle folder again")
    return manifest


def bundle_bytes(folder) -> dict[str, bytes]:
    """Every file of a bundle, by relative path: what ships to a worker without a shared
    file system."""
    folder = Path(folder)
    read_manifest(folder)
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def write_bundle_bytes(files: dict[str, bytes], folder) -> Path:
    folder = Path(folder)
    for name, data in files.items():
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    return folder


# -- saving ----------------------------------------------------------------------------------
def _clear(folder: Path) -> None:
    """An empty folder, or one an earlier save_bundle wrote (stale textures go)."""
    if folder.exists() and any(folder.iterdir()):
        if not (folder / MANIFEST).is_file():
            raise SceneError(f"{folder}: exists and is not a scene bundle; give a new or "
                             f"empty folder")
        shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)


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
                                       if len(used) > 1 else None)}
        arrays.update({f"mesh{k}.{name}": value for name, value in values.items()
                       if value is not None})
    return arrays


def _save_textures(scene: Scene, folder: Path) -> list[str | None]:
    """Each material's texture file inside the bundle (None: no image texture)."""
    paths = []
    for material in scene.materials:
        texture = material.texture
        paths.append(_save_texture(texture, folder) if isinstance(texture, ImageTexture)
                     else None)
    return paths


def _save_texture(texture: ImageTexture, folder: Path) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    source = Path(texture.path) if texture.path else None
    if source is not None and source.is_file():
        name = f"{_sha256(source.read_bytes())[:32]}{source.suffix.lower()}"
        target = folder / name
        if not target.exists():
            shutil.copyfile(source, target)
        if np.array_equal(ImageTexture(read_image(target, texture.colorspace)).pixels,
                          texture.pixels):
            return f"{TEXTURES}/{name}"
    pixels = np.ascontiguousarray(texture.pixels, dtype=np.float32)
    name = f"{_sha256(pixels.tobytes() + str(pixels.shape).encode())[:32]}.npy"
    np.save(folder / name, pixels)
    return f"{TEXTURES}/{name}"


def _render_section(settings: RenderSettings) -> dict:
    return {f.name: getattr(settings, f.name) for f in fields(settings)
            if f.name in RENDER_KEYS}


def _file_table(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): _file_entry(p)
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != MANIFEST}


def _file_entry(path: Path) -> dict:
    data = path.read_bytes()
    return {"bytes": len(data), "sha256": _sha256(data)}


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# -- loading ---------------------------------------------------------------------------------
class _BundleLoader(_Loader):
    """core/io/scenefile.py's loader, with each mesh's arrays taken from the .npz."""

    def __init__(self, path: Path, arrays):
        super().__init__(path)
        self.arrays = arrays

    def mesh(self, scene, obj, where, names, name):
        k = len(scene.meshes)       # meshes are added in the order they were saved
        filled = dict(obj)
        for field_name in MESH_ARRAYS:
            key = f"mesh{k}.{field_name}"
            if key in self.arrays.files:
                filled[field_name] = self.arrays[key]
        super().mesh(scene, filled, where, names, name)
