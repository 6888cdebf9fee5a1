"""What a viewport keeps between exports, and which depsgraph updates invalidate what.

The viewport re-exports after every change, but only reads again what the change touched:
a moved object re-instances its cached mesh arrays (a matrix product, no mesh read), an
edited material re-exports that material, a light edit the lights, a world edit the world.
`counts` says what the last export really read, so tests and the benchmark can check it.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import bpy

from .mesh import MeshCollector

# depsgraph ID kinds whose change can alter a material or the world (node groups,
# images): such an update drops every cached material and the world.
SHADING_KINDS = {"NODETREE", "IMAGE", "TEXTURE"}
GEOMETRY_KINDS = {"MESH", "CURVE", "CURVES", "FONT", "META", "METABALL", "SURFACE"}


@dataclass
class Changes:
    """What a batch of depsgraph updates touched; `full` re-exports everything."""
    full: bool = False
    geometry: set = field(default_factory=set)     # pointers of meshes / objects to re-read
    materials: set = field(default_factory=set)    # pointers of materials to re-export
    all_materials: bool = False
    lights: bool = False
    world: bool = False
    settings: bool = False                         # scene.whitted or render settings
    instances: bool = False                        # transforms, visibility, objects added

    @property
    def empty(self) -> bool:
        return not (self.full or self.geometry or self.materials or self.all_materials
                    or self.lights or self.world or self.settings or self.instances)


def _pointers(idblock) -> set:
    """An ID's own pointer and its original's: updates hand over evaluated copies."""
    original = getattr(idblock, "original", None) or idblock
    return {idblock.as_pointer(), original.as_pointer()}


# ID.id_type is missing in Blender 3.4: the kind by class there (subclasses included).
_KIND_OF_TYPE = (("Object", "OBJECT"), ("Mesh", "MESH"), ("Curve", "CURVE"),
                 ("MetaBall", "META"), ("Material", "MATERIAL"), ("Light", "LIGHT"),
                 ("World", "WORLD"), ("Scene", "SCENE"), ("Collection", "COLLECTION"),
                 ("NodeTree", "NODETREE"), ("Image", "IMAGE"), ("Texture", "TEXTURE"))


def id_kind(idblock) -> str:
    kind = getattr(idblock, "id_type", None)
    if kind:
        return kind
    for type_name, name in _KIND_OF_TYPE:
        cls = getattr(bpy.types, type_name, None)
        if cls is not None and isinstance(idblock, cls):
            return name
    return ""


def read_changes(updates) -> Changes:
    """Classify depsgraph.updates (read in view_update, on the main thread)."""
    changes = Changes()
    for update in updates:
        idblock = update.id
        kind = id_kind(idblock)
        if kind == "OBJECT":
            changes.instances = True
            if idblock.type == "LIGHT":
                changes.lights = True
            elif update.is_updated_geometry:
                changes.geometry |= _pointers(idblock)
                if idblock.data is not None:
                    changes.geometry |= _pointers(idblock.data)
        elif kind == "NODETREE" and getattr(idblock, "is_embedded_data", False):
            continue          # a material's or world's own tree: its owner is updated too
        elif kind in GEOMETRY_KINDS:
            # A material edit updates the mesh too, for its shading only: no re-read.
            if update.is_updated_geometry:
                changes.geometry |= _pointers(idblock)
        elif kind == "MATERIAL":
            changes.materials |= _pointers(idblock)
        elif kind in SHADING_KINDS:
            changes.all_materials = changes.world = True
        elif kind == "LIGHT":
            changes.lights = True
        elif kind == "WORLD":
            changes.world = True
        elif kind == "SCENE":
            changes.settings = changes.world = True
        elif kind == "COLLECTION":
            changes.instances = True
    return changes


class ExportCache:
    """Exported pieces kept across viewport updates, keyed by Blender pointers."""

    def __init__(self):
        self.meshes: dict = {}        # mesh key (as MeshCollector makes it) → LocalMesh
        self.materials: dict = {}     # material pointer → core.Material
        self.lights: dict = {}        # (object pointer, matrix) → core light or None
        self.world = None             # (world pointer, core.World, lights it brings)
        self.attribute_names: list = []   # colour attributes materials read (export/__init__)
        self.counts = Counter()       # what the last export read: meshes, materials, …

    def forget(self, changes: Changes) -> None:
        if changes.full:
            self.__init__()
            return
        for key in changes.geometry:
            self.meshes.pop(key, None)
        if changes.all_materials:
            self.materials.clear()
        for key in changes.materials:
            self.materials.pop(key, None)
        if changes.lights:
            self.lights.clear()
        if changes.world:
            self.world = None


class CachedMeshCollector(MeshCollector):
    """MeshCollector whose per-mesh arrays outlive one export (the viewport's cache)."""

    def __init__(self, poll, cache: ExportCache):
        super().__init__(poll)
        self._cache = cache.meshes      # MeshCollector reads and fills this dict
        self._known = set(cache.meshes)
        self._owner = cache

    def merged(self):
        # Count what this export read, and drop meshes no instance uses any more.
        read = len(set(self._cache) - self._known)
        if read:
            self._owner.counts["meshes"] += read
        for key in set(self._cache) - set(self._instances) - {m[0] for m in self.moving}:
            del self._cache[key]
        return super().merged()
