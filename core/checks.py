"""Argument checks shared by the scene classes: convert, or raise SceneError naming the place."""
from __future__ import annotations

import numpy as np

from .errors import SceneError


def vec3(value, where: str) -> np.ndarray:
    """A finite 3-vector (float64), or a SceneError that names `where`."""
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: expected 3 numbers, got {value!r}") from None
    if arr.shape != (3,):
        raise SceneError(f"{where}: expected 3 numbers, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise SceneError(f"{where}: must be finite, got {arr.tolist()}")
    return arr


def unit3(value, where: str) -> np.ndarray:
    v = vec3(value, where)
    n = float(np.linalg.norm(v))
    if n == 0.0 or not np.isfinite(1.0 / n):
        raise SceneError(f"{where}: must be a non-zero direction, got {v.tolist()}")
    return v / n


def colour(value, where: str) -> np.ndarray:
    """RGB as 3 finite non-negative numbers; a single number means grey."""
    if np.isscalar(value):
        value = (value, value, value)
    c = vec3(value, where)
    if np.any(c < 0):
        raise SceneError(f"{where}: colour components must be >= 0, got {c.tolist()}")
    return c


def number(value, where: str, *, low=None, high=None, low_open=False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: expected a number, got {value!r}") from None
    if not np.isfinite(x):
        raise SceneError(f"{where}: must be finite, got {x}")
    if low is not None and (x <= low if low_open else x < low):
        raise SceneError(f"{where}: must be {'>' if low_open else '>='} {low}, got {x}")
    if high is not None and x > high:
        raise SceneError(f"{where}: must be <= {high}, got {x}")
    return x


def positive_int(value, where: str) -> int:
    try:
        i = int(value)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: expected a whole number, got {value!r}") from None
    if i != value or i <= 0:
        raise SceneError(f"{where}: must be a whole number > 0, got {value!r}")
    return i
