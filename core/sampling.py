"""Deterministic random numbers: a counter-based hash of (sample key, dimension, seed).

Each camera sample has a global key (pixel · spp + sample). Every random decision along
its path hashes that key with a dimension number, so the image depends neither on how the
work is split into chunks nor on how many threads run it.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

_M1 = np.uint32(0x7FEB352D)
_M2 = np.uint32(0x846CA68B)


def hash_u32(x: np.ndarray) -> np.ndarray:
    """Chris Wellons' lowbias32 integer hash, element-wise on uint32."""
    x = np.asarray(x, dtype=np.uint32).copy()
    x ^= x >> np.uint32(16)
    x *= _M1
    x ^= x >> np.uint32(15)
    x *= _M2
    x ^= x >> np.uint32(16)
    return x


def _scalar_hash(*values: int) -> np.uint32:
    h = np.uint32(0x9E3779B9)
    for v in values:
        h = hash_u32(np.array([np.uint32(v & 0xFFFFFFFF) ^ h]))[0]
    return h


@lru_cache(maxsize=4096)
def dimension_salt(dimension: int, seed: int = 0) -> int:
    """What a sample key is mixed with for one dimension (the compiled kernels take it)."""
    return int(_scalar_hash(dimension, seed))


def uniform(keys: np.ndarray, dimension: int, seed: int = 0) -> np.ndarray:
    """One uniform number in [0, 1) per key for the given dimension."""
    k = np.asarray(keys, dtype=np.uint64)
    folded = (k ^ (k >> np.uint64(32))).astype(np.uint32)
    bits = hash_u32(folded ^ _scalar_hash(dimension, seed))
    return (bits >> np.uint32(8)).astype(np.float64) * (1.0 / (1 << 24))


def grid_shape(n: int) -> tuple[int, int]:
    """The most square cols × rows grid with exactly n cells."""
    cols = int(np.floor(np.sqrt(n)))
    while n % cols:
        cols -= 1
    return n // cols, cols


def stratified(index: np.ndarray, n: int, u1: np.ndarray, u2: np.ndarray):
    """Point `index` of n stratified points in the unit square, jittered by (u1, u2)."""
    cols, rows = grid_shape(n)
    return (index % cols + u1) / cols, (index // cols + u2) / rows


# Dimension numbers: camera jitter uses 0-1; each bounce and light gets its own block.
DIM_PIXEL_X, DIM_PIXEL_Y = 0, 1


def light_dimension(depth: int, light: int, axis: int) -> int:
    return 16 + (depth * 4096 + light) * 2 + axis
