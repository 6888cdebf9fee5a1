"""Bob Jenkins' lookup3 hashes as Cycles' util/hash.h uses them for procedural textures,
vectorised over uint32 arrays (NumPy wraps uint32 arithmetic modulo 2³², as C does)."""
from __future__ import annotations

import numpy as np

_U32 = np.uint32
_SEED = 0xDEADBEEF + 13          # lookup3's initial value, plus 4 bytes per key word


def _rot(x, k: int):
    return (x << _U32(k)) | (x >> _U32(32 - k))


def _mix(a, b, c):
    a = a - c; a = a ^ _rot(c, 4); c = c + b
    b = b - a; b = b ^ _rot(a, 6); a = a + c
    c = c - b; c = c ^ _rot(b, 8); b = b + a
    a = a - c; a = a ^ _rot(c, 16); c = c + b
    b = b - a; b = b ^ _rot(a, 19); a = a + c
    c = c - b; c = c ^ _rot(b, 4); b = b + a
    return a, b, c


def _final(a, b, c):
    c = c ^ b; c = c - _rot(b, 14)
    a = a ^ c; a = a - _rot(c, 11)
    b = b ^ a; b = b - _rot(a, 25)
    c = c ^ b; c = c - _rot(b, 16)
    a = a ^ c; a = a - _rot(c, 4)
    b = b ^ a; b = b - _rot(a, 14)
    c = c ^ b; c = c - _rot(b, 24)
    return c


def as_uint(k) -> np.ndarray:
    """Integers (negative ones too) as the uint32 words C's int → uint cast gives."""
    return (np.asarray(k, dtype=np.int64) & 0xFFFFFFFF).astype(np.uint32)


def float_bits(x) -> np.ndarray:
    """__float_as_uint: the bits of x rounded to float32 (Cycles hashes float32 values)."""
    return np.asarray(x, dtype=np.float32).view(np.uint32)


def hash_uint(*keys) -> np.ndarray:
    """hash_uint .. hash_uint4 of 1 to 4 uint32 key arrays."""
    n = len(keys)
    keys = [np.asarray(k, dtype=np.uint32) for k in keys]
    shape = np.broadcast(*keys).shape
    a = b = c = np.full(shape, (_SEED + (n << 2)) & 0xFFFFFFFF, dtype=np.uint32)
    with np.errstate(over="ignore"):
        if n == 4:
            a, b, c = a + keys[0], b + keys[1], c + keys[2]
            a, b, c = _mix(a, b, c)
            a = a + keys[3]
        else:
            a = a + keys[0]
            if n >= 2:
                b = b + keys[1]
            if n == 3:
                c = c + keys[2]
        return _final(a, b, c)


def to_unit_float(h) -> np.ndarray:
    """uint_to_float_incl: [0, 2³²−1] → [0, 1], computed in float32 as Cycles does."""
    return (np.asarray(h).astype(np.float32)
            * np.float32(1.0 / np.float32(0xFFFFFFFF))).astype(np.float64)


def hash_floats(*values) -> np.ndarray:
    """hash_float_to_float .. hash_float4_to_float: 1 to 4 float arrays → [0, 1]."""
    return to_unit_float(hash_uint(*(float_bits(v) for v in values)))
