"""Object Info values: what a shader program reads of the object a hit lies on (Random, the
object colour and alpha, the pass index, the object's world origin).

They are rows of OBJECT_COLUMNS floats. An instance's row comes from its columns
(core/scene/instances.py: random, colour, pass index, and its matrix's translation); a
mesh drawn by itself may hold several objects (an exporter merges the objects drawn once
into one mesh), so it carries a table of rows and the row of each triangle. Spheres and
planes are objects of their own, with default values at their centre or point.
"""
from __future__ import annotations

import numpy as np

from ..errors import SceneError

# random, colour r g b, alpha, pass index, location x y z (codes.HIT_COLUMNS's order)
OBJECT_COLUMNS = 9
DEFAULT_ROW = (0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0)


def object_rows(random, color, pass_index, location) -> np.ndarray:
    """(J, OBJECT_COLUMNS) rows from per-object columns: random (J,), color (J, 4) RGBA,
    pass_index (J,), location (J, 3)."""
    random = np.asarray(random, np.float64).reshape(-1)
    j = len(random)
    return np.column_stack([random, np.asarray(color, np.float64).reshape(j, 4),
                            np.asarray(pass_index, np.float64).reshape(j),
                            np.asarray(location, np.float64).reshape(j, 3)])


def default_rows(locations) -> np.ndarray:
    """Default rows (Random 0, white, index 0) at each of (J, 3) locations."""
    loc = np.asarray(locations, np.float64).reshape(-1, 3)
    rows = np.tile(np.array(DEFAULT_ROW), (len(loc), 1))
    rows[:, 6:9] = loc
    return rows


def checked_objects(objects, triangle_objects, triangles: int, where: str):
    """A mesh's (rows, triangle → row) checked: rows (J, OBJECT_COLUMNS) of finite numbers,
    one whole row index in 0..J-1 per triangle. (None, None) when no rows are given."""
    if objects is None:
        if triangle_objects is not None:
            raise SceneError(f"{where}: triangle_objects given without objects")
        return None, None
    rows = np.asarray(objects)
    if rows.dtype.kind not in "iuf" or rows.ndim != 2 or rows.shape[1] != OBJECT_COLUMNS \
            or len(rows) == 0:
        raise SceneError(f"{where}: objects must be numbers of shape (J, {OBJECT_COLUMNS}) "
                         f"(core.scene.object_info.object_rows), got {rows.shape} "
                         f"{rows.dtype.name}")
    rows = rows.astype(np.float64)
    if not np.isfinite(rows).all():
        raise SceneError(f"{where}: objects[{int(np.flatnonzero(~np.isfinite(rows).all(1))[0])}]"
                         f" is not finite")
    if triangle_objects is None:
        if len(rows) != 1:
            raise SceneError(f"{where}: {len(rows)} objects need triangle_objects, the "
                             f"object of each triangle")
        return np.ascontiguousarray(rows), None
    index = np.asarray(triangle_objects)
    if index.dtype.kind not in "iu" or index.shape != (triangles,):
        raise SceneError(f"{where}: triangle_objects must be {triangles} whole numbers (one "
                         f"per triangle), got shape {index.shape} {index.dtype.name}")
    bad = (index < 0) | (index >= len(rows))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SceneError(f"{where}: triangle_objects[{i}] = {int(index[i])} is not one of "
                         f"the {len(rows)} objects")
    return np.ascontiguousarray(rows), index.astype(np.int32)


def instance_rows(columns) -> np.ndarray:
    """One row per instance (InstanceColumns)."""
    return object_rows(columns.random, columns.color, columns.pass_index,
                       columns.matrix[:, :3, 3])


def mesh_rows(mesh) -> tuple[np.ndarray, np.ndarray | None]:
    """A mesh's rows and each triangle's (None: all the first's); a mesh without any has
    one default row at the origin."""
    if mesh.objects is None:
        return default_rows(np.zeros((1, 3))), None
    return mesh.objects, mesh.triangle_objects
