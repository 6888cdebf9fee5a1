"""Deterministic random numbers: a counter-based hash of (sample key, dimension, seed).

Each camera sample has a global key (pixel · spp + sample). Every random decision along
its path hashes that key with a dimension number, so the image depends neither on how the
work is split into chunks nor on how many threads run it.
"""
from __future__ import annotations

import math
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


def stratum_stride(total: int) -> int:
    """The stride that deals a pixel's `total` strata out to its samples in an order that
    walks all over the pixel: the whole number nearest total / φ that is coprime to total
    (a Fibonacci-lattice order). Sample i takes stratum i · stride mod total, so that a
    shutter slice's block of consecutive samples is spread over the pixel, not one row of
    it: the sample's time is not its place in the pixel."""
    if total <= 2:
        return 1
    best = max(1, round(total * 0.6180339887498949))
    for offset in range(total):
        for candidate in (best - offset, best + offset):
            if 1 < candidate < total and math.gcd(candidate, total) == 1:
                return candidate
    return 1


# Dimension numbers: camera jitter uses 0-1; each bounce and light gets its own block.
DIM_PIXEL_X, DIM_PIXEL_Y = 0, 1


def light_dimension(depth: int, light: int, axis: int) -> int:
    return 16 + (depth * 4096 + light) * 2 + axis


# -- low-discrepancy light samples: Owen-scrambled Sobol (Burley 2020) -------------------------
# A pixel's camera samples have consecutive keys, so the light samples of one pixel
# (key · count + j) are consecutive points of one (0, 2)-sequence: stratified jointly over
# all of the pixel's samples, not only within one shading point's grid.
LIGHT_SAMPLERS = ("sobol", "jitter")
_U32 = np.uint64(0xFFFFFFFF)


def _u32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.uint64) & _U32


def reverse_bits(x: np.ndarray) -> np.ndarray:
    """The 32 bits of each value in reverse order (as uint64 holding 32 bits)."""
    x = _u32(x)
    for shift, mask in ((1, 0x55555555), (2, 0x33333333), (4, 0x0F0F0F0F), (8, 0x00FF00FF)):
        s, m = np.uint64(shift), np.uint64(mask)
        x = ((x >> s) & m) | ((x & m) << s)
    return ((x >> np.uint64(16)) | (x << np.uint64(16))) & _U32


def owen_scramble(x: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """Nested uniform (Owen) scramble of 32-bit fixed-point values: Laine & Karras'
    hash on the reversed bits, as in Burley's "Practical Hash-based Owen Scrambling"."""
    x = reverse_bits(x)
    x = (x + _u32(seed)) & _U32
    for m in (0x6C50B47C, 0xB82F1E52, 0xC7AFE638, 0x8D22F6E6):
        x ^= (x * np.uint64(m)) & _U32
    return reverse_bits(x)


def sobol_2d(index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first two Sobol dimensions (32-bit fixed point) of each index."""
    index = _u32(index)
    x1 = np.zeros_like(index)
    v = np.uint64(1 << 31)
    for bit in range(32):
        x1 ^= np.where((index >> np.uint64(bit)) & np.uint64(1), v, np.uint64(0))
        v ^= v >> np.uint64(1)
    return reverse_bits(index), x1


def _unit(x: np.ndarray) -> np.ndarray:
    return (x >> np.uint64(8)).astype(np.float64) * (1.0 / (1 << 24))


def sobol_light_samples(keys: np.ndarray, which: np.ndarray, count: int, salt0: int,
                        salt1: int) -> tuple[np.ndarray, np.ndarray]:
    """Sample `which` of `count` at each sample key, in [0, 1)²: point key·count + which of
    the scrambled sequence. The key's high half (the adaptive stage) varies the scramble."""
    k = np.asarray(keys, dtype=np.uint64)
    index = (k & _U32) * np.uint64(count) + np.asarray(which, np.uint64)
    high = hash_u32((k >> np.uint64(32)).astype(np.uint32)).astype(np.uint64)
    x0, x1 = sobol_2d(index)
    return (_unit(owen_scramble(x0, high ^ np.uint64(salt0))),
            _unit(owen_scramble(x1, high ^ np.uint64(salt1))))
