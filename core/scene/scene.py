"""The scene: materials, shapes (meshes, spheres, planes), lights, camera and world.

Shapes are plain NumPy arrays. Everything is checked as it is added, so that a bad input
raises a SceneError naming the shape, the array and the first bad element.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..checks import colour, flag, is_whole, number, unit3, vec3, whole
from ..errors import SceneError
from ..limits import MAX_COORDINATE, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, MIN_SCENE_SCALE
from .camera import Camera
from .environment import EnvironmentTexture
from .instances import Instances
from .lights import AreaLight, Light, PointLight, SpotLight, SunLight
from .material import Material
from .motion import Motion
from .sun_disc import SunDisc
from .object_info import checked_objects
from .volume import Volume, checked_volume

LIGHT_TYPES = (PointLight, SpotLight, SunLight, AreaLight)
MAX_VERTICES = 2**31 - 1
MAX_PASS_INDEX = 2**31 - 1


WORLD_LIGHTING = ("ambient", "light")
# Blender's mist falloffs, as Cycles' exponent of the linear ramp (Cycles' film sync)
MIST_FALLOFFS = {"quadratic": 2.0, "linear": 1.0, "inverse_quadratic": 0.5}
WORLD_VISIBILITY = ("visible_camera", "visible_diffuse", "visible_glossy",
                    "visible_transmission")


@dataclass
class World:
    """Background radiance seen by rays that escape, and the world's light on surfaces.

    With a texture (core.scene.environment), escaped rays see the texture instead of the
    colour. `lighting` says how the world lights surfaces: "ambient" (the classic Whitted
    term: the colour × each material's ambient albedo, unshadowed; a texture lights
    nothing) or "light" (the colour, or the texture, is a light sampled with shadow rays,
    core/scene/world_light.py: what Blender's world does). The visibility switches are
    Cycles' world Ray Visibility: camera, reflection (glossy) and refraction (transmission)
    rays that escape see the world only where theirs is on; visible_diffuse off leaves
    the world light out. `sun_disc` (a Nishita sky's) is added to what escaped camera,
    mirror and refraction rays see.
    The mist settings are Blender's World → Mist Pass (start and
    depth in scene units from the camera; falloff one of MIST_FALLOFFS): they shape only
    the Mist pass (core/wavefront/data_passes.py), never the image; ao_distance likewise
    shapes only the AO pass."""
    color: tuple = (0.0, 0.0, 0.0)
    texture: EnvironmentTexture | None = None
    lighting: str = "ambient"
    visible_camera: bool = True
    visible_diffuse: bool = True
    visible_glossy: bool = True
    visible_transmission: bool = True
    volume: Volume | None = None    # the medium the camera sits in, bounded by the scene
    sun_disc: SunDisc | None = None  # a Sky Texture's sun as escaped rays see it
    mist_start: float = 5.0
    mist_depth: float = 25.0
    mist_falloff: str = "quadratic"
    ao_distance: float = 10.0     # World → Ambient Occlusion → Distance: the AO pass's reach

    def __post_init__(self):
        self.color = colour(self.color, "world: color")
        self.mist_start = number(self.mist_start, "world: mist_start", low=0,
                                 high=MAX_COORDINATE)
        self.mist_depth = number(self.mist_depth, "world: mist_depth", low=0,
                                 high=MAX_COORDINATE)
        self.ao_distance = number(self.ao_distance, "world: ao_distance", low=0,
                                  high=MAX_COORDINATE)
        if self.mist_falloff not in MIST_FALLOFFS:
            raise SceneError(f"world: mist_falloff must be one of {list(MIST_FALLOFFS)}, got "
                             f"{self.mist_falloff!r}")
        self.volume = checked_volume(self.volume, "world")
        if self.texture is not None and not isinstance(self.texture, EnvironmentTexture):
            raise SceneError(f"world: texture must be a core.EnvironmentTexture, got "
                             f"{type(self.texture).__name__}")
        if self.sun_disc is not None and not isinstance(self.sun_disc, SunDisc):
            raise SceneError(f"world: sun_disc must be a core.scene.sun_disc.SunDisc, got "
                             f"{type(self.sun_disc).__name__}")
        if self.lighting not in WORLD_LIGHTING:
            raise SceneError(f"world: lighting must be one of {list(WORLD_LIGHTING)}, got "
                             f"{self.lighting!r}")
        for name in WORLD_VISIBILITY:
            setattr(self, name, flag(getattr(self, name), f"world: {name}"))

    @property
    def ambient_color(self) -> np.ndarray:
        """The colour the ambient term multiplies (black when the world is a light)."""
        return self.color if self.lighting == "ambient" else np.zeros(3)

    @property
    def all_visible(self) -> bool:
        return self.visible_camera and self.visible_glossy and self.visible_transmission


@dataclass
class Mesh:
    vertices: np.ndarray            # (N, 3) float64
    triangles: np.ndarray           # (M, 3) int32
    materials: np.ndarray           # (M,) int32, index into Scene.materials
    normals: np.ndarray | None      # (N, 3) float64, per vertex
    uvs: np.ndarray | None          # (N, 2) float64, per vertex
    name: str
    source: dict | None = None      # generator and params, when a scene file asked for one
    colors: np.ndarray | None = None  # (N, 3) float64 per vertex: a colour attribute that
                                      # shader programs read (core/nodes, IN_ATTRIBUTE)
    # (M,) int32 per triangle: the Object Index pass of what it covers (one mesh may hold
    # several Blender objects, merged); None is 0 everywhere
    pass_index: np.ndarray | None = None
    # (M,) bool per triangle: which triangles' uvs come from a UV map (the UV pass's third
    # channel), where a merged mesh holds objects with and without one; None: all of them
    # where uvs are given
    uv_mask: np.ndarray | None = None
    # Object Info of the objects merged into the mesh (core/scene/object_info.py): (J, 9)
    # rows and each triangle's row (None: the first row for all); None: defaults.
    objects: np.ndarray | None = None
    triangle_objects: np.ndarray | None = None

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) corner of its vertices' box. Kept on the mesh while its vertex
        array is the same object (whatever changes a mesh's vertices gives it a new array;
        nothing edits one in place): each of a pilot's dozen renders took 28 ms to find
        a 1M-vertex terrain's anew (adaptive anti-aliasing's small objects)."""
        cached = self.__dict__.get("_bounds")
        if cached is None or cached[0] is not self.vertices:
            cached = (self.vertices, self.vertices.min(axis=0), self.vertices.max(axis=0))
            self.__dict__["_bounds"] = cached
        return cached[1], cached[2]


@dataclass
class Sphere:
    center: np.ndarray
    radius: float
    material: int
    name: str
    pass_index: int = 0     # its Object Index pass


@dataclass
class Plane:
    point: np.ndarray
    normal: np.ndarray
    material: int
    name: str
    pass_index: int = 0


def _pass_indices(value, count: int, where: str) -> np.ndarray | None:
    """A mesh's Object Index per triangle from one whole number or one per triangle
    (None where all are 0, so that scenes without indices carry no array)."""
    if is_whole(value):
        index = whole(value, f"{where}: pass_index", low=0, high=MAX_PASS_INDEX)
        return None if index == 0 else np.full(count, index, np.int32)
    arr = _numeric(value, f"{where}: pass_index")
    if arr.shape != (count,) or arr.dtype.kind not in "iu":
        raise SceneError(f"{where}: pass_index must be one whole number or {count} (one per "
                         f"triangle), got shape {arr.shape} of {arr.dtype.name}")
    bad = (arr < 0) | (arr > MAX_PASS_INDEX)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SceneError(f"{where}: pass_index[{i}] = {int(arr[i])} lies outside "
                         f"0..{MAX_PASS_INDEX}")
    return np.ascontiguousarray(arr.astype(np.int32)) if arr.any() else None


def _first_bad_row(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask.reshape(len(mask), -1).any(axis=1))[0])


def _numeric(value, where: str) -> np.ndarray:
    """An array of numbers as given: strings and booleans are refused, not converted."""
    try:
        arr = np.asarray(value)
    except ValueError:              # ragged rows
        raise SceneError(f"{where}: rows of different lengths") from None
    if arr.dtype.kind not in "iuf":
        raise SceneError(f"{where}: expected an array of numbers, got {arr.dtype.name} "
                         f"elements")
    return arr


def _float_array(value, columns: int, where: str, limit: float | None = None) -> np.ndarray:
    arr = _numeric(value, where).astype(np.float64)
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise SceneError(f"{where}: expected shape (N, {columns}), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        row = _first_bad_row(bad)
        raise SceneError(f"{where}[{row}] is not finite: {arr[row].tolist()}")
    if limit is not None:
        far = np.abs(arr) > limit
        if far.any():
            row = _first_bad_row(far)
            raise SceneError(f"{where}[{row}] = {arr[row].tolist()} lies beyond ±{limit:g}, "
                             f"where float32 geometry breaks down")
    return np.ascontiguousarray(arr)


def _within_reach(point: np.ndarray, where: str) -> np.ndarray:
    if np.any(np.abs(point) > MAX_COORDINATE):
        raise SceneError(f"{where}: {point.tolist()} lies beyond ±{MAX_COORDINATE:g}, where "
                         f"float32 geometry breaks down")
    return point


@dataclass
class Scene:
    materials: list = field(default_factory=list)
    meshes: list = field(default_factory=list)
    spheres: list = field(default_factory=list)
    planes: list = field(default_factory=list)
    lights: list = field(default_factory=list)
    camera: Camera | None = None
    world: World = field(default_factory=World)
    instances: Instances = field(default_factory=Instances)   # core/scene/instances.py
    motion: Motion | None = None    # what moves over the shutter (core/scene/motion.py)

    # -- materials ---------------------------------------------------------------------------
    def add_material(self, material: Material) -> int:
        if not isinstance(material, Material):
            raise SceneError(f"add_material: expected a core.Material, got "
                             f"{type(material).__name__}")
        self.materials.append(material)
        return len(self.materials) - 1

    def _material_index(self, material, where: str) -> int:
        if material is None:
            return self._default_material()
        if isinstance(material, Material):
            return self.add_material(material)
        if isinstance(material, (int, np.integer)) and 0 <= material < len(self.materials):
            return int(material)
        raise SceneError(f"{where}: material {material!r} is not one of the "
                         f"{len(self.materials)} materials added so far")

    def _default_material(self) -> int:
        for i, m in enumerate(self.materials):
            if m.name == "__default__":
                return i
        return self.add_material(Material(name="__default__"))

    # -- shapes ------------------------------------------------------------------------------
    def add_mesh(self, vertices, triangles, material=None, *, normals=None, uvs=None,
                 name: str = "", colors=None, pass_index=0, uv_mask=None, objects=None,
                 triangle_objects=None) -> int:
        """A triangle mesh; `objects` (object_info.object_rows) and `triangle_objects` give
        the Object Info of the objects it was merged from (default: Random 0, white, index
        0, at the origin)."""
        where = f"mesh {len(self.meshes)}" + (f" ({name!r})" if name else "")
        vertices = _numeric(vertices, f"{where}: vertices")     # an array as it is, no copy
        if vertices.ndim and len(vertices) > MAX_VERTICES:     # before any copy of it
            raise SceneError(f"{where}: {len(vertices):,} vertices, more than the "
                             f"{MAX_VERTICES:,} that Embree's 32-bit indices can address; "
                             f"split the mesh")
        verts = _float_array(vertices, 3, f"{where}: vertices", MAX_COORDINATE)
        tris = self._triangle_indices(triangles, len(verts), where)
        mats = self._triangle_materials(material, len(tris), where)
        if normals is not None:
            normals = _float_array(normals, 3, f"{where}: normals")
            if len(normals) != len(verts):
                raise SceneError(f"{where}: normals has {len(normals)} rows, vertices "
                                 f"{len(verts)}; give one normal per vertex")
        if uvs is not None:
            uvs = _float_array(uvs, 2, f"{where}: uvs")
            if len(uvs) != len(verts):
                raise SceneError(f"{where}: uvs has {len(uvs)} rows, vertices {len(verts)}; "
                                 f"give one uv per vertex")
        if colors is not None:
            colors = _float_array(colors, 3, f"{where}: colors")
            if len(colors) != len(verts):
                raise SceneError(f"{where}: colors has {len(colors)} rows, vertices "
                                 f"{len(verts)}; give one colour per vertex")
        if uv_mask is not None:
            uv_mask = np.asarray(uv_mask)
            if uv_mask.shape != (len(tris),) or uv_mask.dtype != bool or uvs is None:
                raise SceneError(f"{where}: uv_mask must be {len(tris)} booleans (one per "
                                 f"triangle) beside uvs, got shape {uv_mask.shape} of "
                                 f"{uv_mask.dtype.name}" + ("" if uvs is not None else
                                                            " without uvs"))
        objects, triangle_objects = checked_objects(objects, triangle_objects, len(tris), where)
        self.meshes.append(Mesh(verts, tris, mats, normals, uvs, name, colors=colors,
                                pass_index=_pass_indices(pass_index, len(tris), where),
                                uv_mask=uv_mask, objects=objects,
                                triangle_objects=triangle_objects))
        return len(self.meshes) - 1

    @staticmethod
    def _triangle_indices(triangles, vertex_count: int, where: str) -> np.ndarray:
        arr = _numeric(triangles, f"{where}: triangles")
        if arr.size == 0:
            raise SceneError(f"{where}: has no triangles")
        if arr.ndim != 2 or arr.shape[1] != 3:
            raise SceneError(f"{where}: triangles must have shape (M, 3), got {arr.shape}")
        if not np.issubdtype(arr.dtype, np.integer):
            if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
                raise SceneError(f"{where}: triangles must hold whole vertex indices")
        arr = arr.astype(np.int64)
        bad = (arr < 0) | (arr >= vertex_count)
        if bad.any():
            row = _first_bad_row(bad)
            raise SceneError(f"{where}: triangles[{row}] = {arr[row].tolist()} refers to a "
                             f"vertex outside 0..{vertex_count - 1}")
        return np.ascontiguousarray(arr.astype(np.int32))

    def _triangle_materials(self, material, count: int, where: str) -> np.ndarray:
        if material is None or isinstance(material, (int, np.integer, Material)):
            return np.full(count, self._material_index(material, where), dtype=np.int32)
        ids = np.asarray(material)
        if ids.shape != (count,) or not np.issubdtype(ids.dtype, np.integer):
            raise SceneError(f"{where}: material must be one index or {count} indices (one "
                             f"per triangle), got shape {ids.shape}")
        bad = (ids < 0) | (ids >= len(self.materials))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SceneError(f"{where}: material[{i}] = {int(ids[i])} is not one of the "
                             f"{len(self.materials)} materials")
        return ids.astype(np.int32)

    def add_sphere(self, center, radius, material=None, *, name: str = "",
                   pass_index: int = 0) -> int:
        where = f"sphere {len(self.spheres)}" + (f" ({name!r})" if name else "")
        c = _within_reach(vec3(center, f"{where}: center"), f"{where}: center")
        r = number(radius, f"{where}: radius", low=0, low_open=True, high=MAX_COORDINATE)
        index = whole(pass_index, f"{where}: pass_index", low=0, high=MAX_PASS_INDEX)
        self.spheres.append(Sphere(c, r, self._material_index(material, where), name, index))
        return len(self.spheres) - 1

    def add_plane(self, point, normal, material=None, *, name: str = "",
                  pass_index: int = 0) -> int:
        where = f"plane {len(self.planes)}" + (f" ({name!r})" if name else "")
        p = _within_reach(vec3(point, f"{where}: point"), f"{where}: point")
        n = unit3(normal, f"{where}: normal")
        index = whole(pass_index, f"{where}: pass_index", low=0, high=MAX_PASS_INDEX)
        self.planes.append(Plane(p, n, self._material_index(material, where), name, index))
        return len(self.planes) - 1

    # -- instances (core/scene/instances.py) -------------------------------------------------
    def add_instance(self, mesh, matrix, materials=None, *, random: float = 0.0, color=None,
                     pass_index: int = 0, name: str = "", label: int | None = None) -> int:
        """Draw scene.meshes[mesh] (an index or a name) transformed by the 4x4 object-to-
        world `matrix`; `materials` replaces the mesh's, one per slot. The mesh is then drawn
        only through its instances."""
        self.instances.add(self, mesh, matrix, materials, random=random, color=color,
                           pass_index=pass_index, names=[name], label=label)
        return len(self.instances) - 1

    def add_instances(self, mesh, matrices, materials=None, *, random=None, color=None,
                      pass_index=None, names=None) -> None:
        """Many instances of one mesh at once: matrices (K, 4, 4), per-instance values as
        one for all or one each."""
        self.instances.add(self, mesh, matrices, materials, random=random, color=color,
                           pass_index=pass_index, names=names)

    # -- lights ------------------------------------------------------------------------------
    def add_light(self, light: Light) -> int:
        if not isinstance(light, LIGHT_TYPES):
            raise SceneError(f"add_light: expected PointLight, SpotLight, SunLight or AreaLight, "
                             f"got {type(light).__name__}")
        self.lights.append(light)
        return len(self.lights) - 1

    # -- whole-scene checks ------------------------------------------------------------------
    def validate(self) -> None:
        """Raise SceneError if the scene cannot be rendered as it stands."""
        if self.camera is None:
            raise SceneError("scene has no camera: set scene.camera = core.Camera.look_at(...)")
        if not isinstance(self.camera, Camera):
            raise SceneError(f"scene.camera must be a core.Camera, got "
                             f"{type(self.camera).__name__}")
        if not isinstance(self.world, World):
            raise SceneError(f"scene.world must be a core.World, got {type(self.world).__name__}")
        self._check_resolution()
        if self.motion is not None:
            if not isinstance(self.motion, Motion):
                raise SceneError(f"scene.motion must be a core Motion, got "
                                 f"{type(self.motion).__name__}")
            self.motion.check_against(self)
        _within_reach(self.camera.position, "camera: position")
        for i, light in enumerate(self.lights):
            if hasattr(light, "position"):
                _within_reach(light.position, f"lights[{i}] ({type(light).__name__}): position")
        self._check_scale()

    def size(self) -> float:
        """The scene's largest coordinate magnitude: camera, lights, meshes, spheres (planes
        are infinite: their point says nothing of the scene's size)."""
        parts = [np.abs(self.camera.position).max()]
        parts += [np.abs(light.position).max() for light in self.lights
                  if hasattr(light, "position")]
        parts += [np.abs(m.vertices).max(initial=0.0) for m in self.meshes]
        parts += [np.abs(s.center).max() + s.radius for s in self.spheres]
        return float(max(parts))

    def _check_scale(self) -> None:
        size = self.size()
        if 0 < size < MIN_SCENE_SCALE:
            raise SceneError(f"the scene's largest coordinate is {size:.3g}, below the "
                             f"smallest scale Whitted renders, {MIN_SCENE_SCALE:g} (lengths "
                             f"are squared in float64, which ends near 1e-308; "
                             f"docs/robustness.md): scale the scene up, and the power of "
                             f"point, spot and area lights by the square of the factor")

    def _check_resolution(self) -> None:
        w, h = self.camera.width, self.camera.height
        if max(w, h) > MAX_IMAGE_SIDE or w * h > MAX_IMAGE_PIXELS:
            raise SceneError(f"camera: {w}x{h} is beyond the limits of {MAX_IMAGE_SIDE} pixels "
                             f"a side and {MAX_IMAGE_PIXELS:,} pixels in all")

    @property
    def triangle_count(self) -> int:
        """Triangles of the unique meshes: what the renderer stores."""
        return sum(len(m.triangles) for m in self.meshes)

    @property
    def drawn_triangle_count(self) -> int:
        """Triangles as drawn: each instance counts its mesh's again."""
        if not self.instances:
            return self.triangle_count
        drawn = np.ones(len(self.meshes), bool)
        mesh = self.instances.columns.mesh
        drawn[mesh] = False
        per_mesh = np.array([len(m.triangles) for m in self.meshes], np.int64)
        return int(per_mesh[drawn].sum() + per_mesh[mesh].sum())
