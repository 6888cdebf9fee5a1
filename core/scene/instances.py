"""Instances: one mesh drawn again and again, each copy a 4x4 transform and a few values.

A scene's memory grows with its unique meshes, not with how often they are drawn: an
instance holds its mesh's index, an object-to-world matrix, the per-instance values Blender
gives (Object Info Random, the object colour, the pass index) and, optionally, materials
that replace the mesh's own. Instances are kept as columns (one array per value), so that
200,000 of them cost a few tens of megabytes, not 200,000 Python objects.

A mesh that an instance refers to is a prototype: it is drawn only through its instances,
never by itself where its vertices lie. A mirroring transform keeps "outside" where it
was (the winding is turned back, as the Blender exporter always did), so the geometric
normal of an instanced triangle is the inverse transpose of the matrix times its own.

The material override: a mesh's materials, in increasing order of index (np.unique of
Mesh.materials, the palette a scene file writes), are its slots; an instance's `materials`
gives one scene material per slot.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SceneError
from ..limits import MAX_COORDINATE

# |det| of the linear part, relative to the cube of its largest entry, below which a
# transform squashes the mesh flat (its normals could not be transformed).
SINGULAR = 1e-12


@dataclass
class InstanceColumns:
    """Every instance of a scene as arrays, in the order they were added."""
    mesh: np.ndarray            # (K,) int32 index into Scene.meshes
    matrix: np.ndarray          # (K, 4, 4) float64 object → world
    random: np.ndarray          # (K,) float64 Object Info Random
    color: np.ndarray           # (K, 4) float64 object colour (RGBA)
    pass_index: np.ndarray      # (K,) int32
    material_start: np.ndarray  # (K,) int64 first row in material_table, -1 for none
    material_table: np.ndarray  # (R,) int32 scene materials, one per slot, instance after instance
    material_count: np.ndarray  # (K,) int32 its rows there (0 for none)
    names: list                 # (K,) str, "" when unnamed

    def __len__(self) -> int:
        return len(self.mesh)

    def materials_of(self, k: int) -> np.ndarray | None:
        start = int(self.material_start[k])
        if start < 0:
            return None
        return self.material_table[start:start + int(self.material_count[k])]


def _matrices(value, first: int) -> np.ndarray:
    """(K, 4, 4) float64 from one 4x4 matrix or a stack of them, every one checked."""
    count_hint = f"instances[{first}]"
    try:
        m = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError(f"{count_hint}: matrix must be numbers in 4 rows of 4") from None
    if m.shape == (4, 4):
        m = m[None]
    if m.ndim != 3 or m.shape[1:] != (4, 4):
        raise SceneError(f"{count_hint}: matrix must have shape (4, 4) or (K, 4, 4), got "
                         f"{m.shape}")
    bad = ~np.isfinite(m).reshape(len(m), -1).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise SceneError(f"instances[{first + k}]: matrix is not finite: {m[k].tolist()}")
    affine = np.all(np.abs(m[:, 3] - (0.0, 0.0, 0.0, 1.0)) < 1e-9, axis=1)
    if not affine.all():
        k = int(np.flatnonzero(~affine)[0])
        raise SceneError(f"instances[{first + k}]: matrix's last row must be (0, 0, 0, 1) (an "
                         f"affine transform), got {m[k, 3].tolist()}")
    linear = m[:, :3, :3]
    scale = np.abs(linear).reshape(len(m), -1).max(axis=1)
    det = np.abs(np.linalg.det(linear))
    flat = ~(det > SINGULAR * np.maximum(scale, 1e-300) ** 3) | (scale == 0)
    if flat.any():
        k = int(np.flatnonzero(flat)[0])
        raise SceneError(f"instances[{first + k}]: matrix is singular (determinant "
                         f"{float(np.linalg.det(linear[k])):g}): it squashes the mesh flat")
    far = np.abs(m[:, :3, 3]).max(axis=1) > MAX_COORDINATE
    if far.any():
        k = int(np.flatnonzero(far)[0])
        raise SceneError(f"instances[{first + k}]: translation {m[k, :3, 3].tolist()} lies "
                         f"beyond ±{MAX_COORDINATE:g}, where float32 geometry breaks down")
    return np.ascontiguousarray(m)


def _column(value, count: int, width: int, default, where: str, dtype) -> np.ndarray:
    """One value for every instance, or one per instance: (count,) or (count, width)."""
    shape = (count,) if width == 1 else (count, width)
    if value is None:
        return np.full(shape, default, dtype=dtype)
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise SceneError(f"{where}: expected numbers, got {arr.dtype.name} elements")
    arr = arr.astype(dtype)
    one = () if width == 1 else (width,)
    if arr.shape == one:
        return np.broadcast_to(arr, shape).copy()
    if arr.shape != shape:
        raise SceneError(f"{where}: expected shape {one or '()'} or {shape}, got {arr.shape}")
    if dtype != np.int32 and not np.isfinite(arr).all():
        raise SceneError(f"{where}: values must be finite")
    return arr


class Instances:
    """The scene's instances, appended in groups and read as InstanceColumns."""

    def __init__(self):
        self._groups: list[dict] = []
        self._columns: InstanceColumns | None = None

    def __len__(self) -> int:
        return sum(len(g["mesh"]) for g in self._groups)

    def __bool__(self) -> bool:
        return bool(self._groups)

    def add(self, scene, mesh, matrices, materials=None, *, random=None, color=None,
            pass_index=None, names=None, label: int | None = None) -> None:
        """Instances of scene.meshes[mesh] (an index or a mesh name), one per matrix;
        errors name them instances[label] on (default: their place in the scene)."""
        first = len(self) if label is None else label
        where = f"instances[{first}]"
        index = self._mesh_index(scene, mesh, where)
        m = _matrices(matrices, first)
        k = len(m)
        table = self._materials(scene, index, materials, where)
        group = {"mesh": np.full(k, index, np.int32), "matrix": m,
                 "random": _column(random, k, 1, 0.0, f"{where}: random", np.float64),
                 "color": _column(color, k, 4, 1.0, f"{where}: color", np.float64),
                 "pass_index": _column(pass_index, k, 1, 0, f"{where}: pass_index", np.int32),
                 "materials": table,
                 "names": list(names) if names is not None else [""] * k}
        if len(group["names"]) != k:
            raise SceneError(f"{where}: {len(group['names'])} names for {k} matrices")
        self._groups.append(group)
        self._columns = None

    @staticmethod
    def _mesh_index(scene, mesh, where: str) -> int:
        if isinstance(mesh, str):
            found = [i for i, m in enumerate(scene.meshes) if m.name == mesh]
            if not found:
                raise SceneError(f"{where}: mesh {mesh!r} is not one of the scene's meshes "
                                 f"({', '.join(repr(m.name) for m in scene.meshes) or 'none'})")
            return found[0]
        if isinstance(mesh, (int, np.integer)) and not isinstance(mesh, bool) and \
                0 <= mesh < len(scene.meshes):
            return int(mesh)
        raise SceneError(f"{where}: mesh {mesh!r} is not one of the {len(scene.meshes)} "
                         f"meshes added so far")

    @staticmethod
    def _materials(scene, mesh: int, materials, where: str) -> np.ndarray | None:
        if materials is None:
            return None
        slots = len(np.unique(scene.meshes[mesh].materials))
        ids = np.asarray([scene._material_index(m, f"{where}: materials") for m in materials]
                         if not isinstance(materials, np.ndarray) else materials)
        if ids.dtype.kind not in "iu" or ids.shape != (slots,):
            raise SceneError(f"{where}: materials must give one material per slot of mesh "
                             f"{mesh} ({slots} slots), got shape {ids.shape}")
        bad = (ids < 0) | (ids >= len(scene.materials))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SceneError(f"{where}: materials[{i}] = {int(ids[i])} is not one of the "
                             f"{len(scene.materials)} materials")
        return ids.astype(np.int32)

    @property
    def columns(self) -> InstanceColumns:
        if self._columns is None:
            self._columns = self._join()
        return self._columns

    def _join(self) -> InstanceColumns:
        g = self._groups
        cat = (lambda key, shape, dtype: np.concatenate([x[key] for x in g]) if g
               else np.zeros(shape, dtype))
        starts, counts, table, row = [], [], [], 0
        for x in g:
            k = len(x["mesh"])
            counts.append(np.full(k, 0 if x["materials"] is None else len(x["materials"]),
                                  np.int32))
            if x["materials"] is None:
                starts.append(np.full(k, -1, np.int64))
                continue
            s = len(x["materials"])
            starts.append(row + s * np.arange(k, dtype=np.int64))
            table.append(np.tile(x["materials"], k))
            row += s * k
        return InstanceColumns(
            mesh=cat("mesh", (0,), np.int32), matrix=cat("matrix", (0, 4, 4), np.float64),
            random=cat("random", (0,), np.float64), color=cat("color", (0, 4), np.float64),
            pass_index=cat("pass_index", (0,), np.int32),
            material_start=np.concatenate(starts) if starts else np.zeros(0, np.int64),
            material_table=np.concatenate(table) if table else np.zeros(0, np.int32),
            material_count=np.concatenate(counts) if counts else np.zeros(0, np.int32),
            names=[n for x in g for n in x["names"]])

    def moved(self, matrices: np.ndarray) -> "Instances":
        """The same instances drawn by `matrices` (K, 4, 4) instead (core/scene/motion.py):
        a new Instances; this one is unchanged."""
        out = Instances()
        row = 0
        for x in self._groups:
            k = len(x["mesh"])
            out._groups.append(dict(x, matrix=np.ascontiguousarray(matrices[row:row + k])))
            row += k
        return out

    def groups(self):
        """(mesh, matrices, materials or None, random, color, pass_index, names) per group."""
        for x in self._groups:
            yield (int(x["mesh"][0]), x["matrix"], x["materials"], x["random"], x["color"],
                   x["pass_index"], x["names"])


def prototypes(scene) -> set[int]:
    """The meshes that instances draw (and that are not drawn by themselves)."""
    return set(np.unique(scene.instances.columns.mesh).tolist()) if scene.instances else set()


def slot_of_triangle(mesh) -> np.ndarray:
    """Each triangle's slot: the rank of its material among the mesh's materials."""
    return np.searchsorted(np.unique(mesh.materials), mesh.materials).astype(np.int32)


def instance_triangle_materials(mesh, table: np.ndarray | None) -> np.ndarray:
    return mesh.materials if table is None else table[slot_of_triangle(mesh)]


def normal_matrix(matrix: np.ndarray) -> np.ndarray:
    """(…, 3, 3) inverse transposes of the linear parts: what normals are transformed by."""
    return np.linalg.inv(matrix[..., :3, :3]).swapaxes(-1, -2)


def world_bounds(scene) -> tuple[np.ndarray, np.ndarray]:
    """(K, 3) low and high corners of each instance's world box: its mesh's box's eight
    corners transformed (a box that holds the instance, a little larger when rotated)."""
    cols = scene.instances.columns
    lo_hi = np.array([m.bounds() for m in scene.meshes])
    corners_of = np.array([[(a[0][0] if i & 1 else a[1][0], a[0][1] if i & 2 else a[1][1],
                             a[0][2] if i & 4 else a[1][2]) for i in range(8)]
                           for a in lo_hi]).reshape(-1, 8, 3)
    box = corners_of[cols.mesh]                                    # (K, 8, 3)
    world = np.einsum("kij,kcj->kci", cols.matrix[:, :3, :3], box) + cols.matrix[:, None, :3, 3]
    return world.min(axis=1), world.max(axis=1)
