"""Argument checks shared by the scene classes: convert, or raise SceneError naming the place.

Nothing is quietly converted: a string or a boolean where a number belongs is an error,
and so is a number that float32 (what Embree and the film hold) cannot represent. The
phrases are the scene schema's (core/io/schema.py words its errors with the functions
below), so the Python API and a scene file report the same mistake the same way.
"""
from __future__ import annotations

import numbers

import numpy as np

from .errors import SceneError
from .limits import FLOAT32_MAX


# -- phrases ---------------------------------------------------------------------------------
def short(value, limit: int = 60) -> str:
    if isinstance(value, np.generic):      # numpy 2 writes np.float64(0.5)
        value = value.item()
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + " ..."


def type_phrase(value, *types: str) -> str:
    return f"{short(value)} is not of type {', '.join(repr(t) for t in types)}"


def _bound(x) -> str:
    return f"{x:,}" if isinstance(x, int) else f"{x:g}"


def minimum_phrase(value, low, exclusive: bool) -> str:
    return f"must be {'>' if exclusive else '>='} {_bound(low)}, got {short(value)}"


def maximum_phrase(value, high, exclusive: bool) -> str:
    return f"must be {'<' if exclusive else '<='} {_bound(high)}, got {short(value)}"


def length_phrase(expected: int, got: int) -> str:
    return f"expected {expected} items, got {got}"


def float_phrase(value) -> str | None:
    """Why `value` (a real number) cannot be a float32, or None if it can."""
    try:
        x = float(value)
    except OverflowError:
        return f"{short(value)} is too large for a float"
    if not np.isfinite(x):
        return f"must be finite, got {x}"
    if abs(x) > FLOAT32_MAX:
        return f"{x:g} overflows float32 (largest {FLOAT32_MAX:.4g})"
    return None


# -- checks ----------------------------------------------------------------------------------
def is_real(value) -> bool:
    """A real number, not a boolean and not a string that looks like one."""
    return (isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)))


def _is_sequence(value) -> bool:
    return hasattr(value, "__len__") and hasattr(value, "__getitem__") and not isinstance(
        value, (str, bytes, dict))


def is_whole(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def number(value, where: str, *, low=None, high=None, low_open=False, high_open=False) -> float:
    if not is_real(value):
        raise SceneError(f"{where}: {type_phrase(value, 'number')}")
    problem = float_phrase(value)
    if problem:
        raise SceneError(f"{where}: {problem}")
    x = float(value)
    if low is not None and (x <= low if low_open else x < low):
        raise SceneError(f"{where}: {minimum_phrase(value, low, low_open)}")
    if high is not None and (x >= high if high_open else x > high):
        raise SceneError(f"{where}: {maximum_phrase(value, high, high_open)}")
    return x


def vec3(value, where: str) -> np.ndarray:
    """A 3-vector of float32-representable numbers (kept as float64), or a SceneError."""
    if isinstance(value, np.ndarray):
        items = value.reshape(-1).tolist() if value.dtype.kind in "iuf" else [value]
    elif _is_sequence(value):       # a list, a tuple, Blender's Vector or colour array
        items = list(value)
    else:
        raise SceneError(f"{where}: {type_phrase(value, 'array')}")
    if len(items) != 3:
        raise SceneError(f"{where}: {length_phrase(3, len(items))}")
    return np.array([number(x, f"{where}[{i}]") for i, x in enumerate(items)],
                    dtype=np.float64)


def unit3(value, where: str) -> np.ndarray:
    """A non-zero direction, as a unit vector. Scaled by its largest part before its
    length is taken: the squares of [0, 1e-200, 0] underflow to 0, which called a non-zero
    direction zero (and [1e200, 0, 0] would overflow to inf)."""
    v = vec3(value, where)
    largest = float(np.abs(v).max())
    if largest == 0.0:
        raise SceneError(f"{where}: must be a non-zero direction, got {v.tolist()}")
    scaled = v / largest
    return scaled / float(np.linalg.norm(scaled))


def colour(value, where: str) -> np.ndarray:
    """RGB as 3 non-negative numbers; a single number means grey."""
    if is_real(value):
        return np.full(3, number(value, where, low=0), dtype=np.float64)
    if not (isinstance(value, np.ndarray) or _is_sequence(value)):
        raise SceneError(f"{where}: {type_phrase(value, 'number', 'array')}")
    c = vec3(value, where)
    for i, x in enumerate(c):
        number(float(x), f"{where}[{i}]", low=0)
    return c


def whole(value, where: str, *, low: int, high: int | None = None) -> int:
    """A whole number in [low, high]: an int, never a bool or a float with no fraction."""
    if not is_whole(value):
        raise SceneError(f"{where}: {type_phrase(value, 'integer')}")
    if value < low:
        raise SceneError(f"{where}: {minimum_phrase(value, low, False)}")
    if high is not None and value > high:
        raise SceneError(f"{where}: {maximum_phrase(value, high, False)}")
    return int(value)


def positive_int(value, where: str, high: int | None = None) -> int:
    return whole(value, where, low=1, high=high)


def flag(value, where: str) -> bool:
    """True or False only: the string "false" is not false."""
    if not isinstance(value, (bool, np.bool_)):
        raise SceneError(f"{where}: {type_phrase(value, 'boolean')}")
    return bool(value)


def text(value, where: str) -> str:
    if not isinstance(value, str):
        raise SceneError(f"{where}: {type_phrase(value, 'string')}")
    return value
