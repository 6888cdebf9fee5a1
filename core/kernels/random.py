"""Counter-based random numbers, bit-identical to core/sampling.py."""
import numpy as np

from . import kernel

_MASK = np.uint64(0xFFFFFFFF)
_M1 = np.uint64(0x7FEB352D)
_M2 = np.uint64(0x846CA68B)
_S8, _S15, _S16, _S32 = np.uint64(8), np.uint64(15), np.uint64(16), np.uint64(32)
_UNIT = 1.0 / (1 << 24)


@kernel
def hash_u32(x):
    """lowbias32 on a uint64 that holds a 32-bit value."""
    x = x & _MASK
    x ^= x >> _S16
    x = (x * _M1) & _MASK
    x ^= x >> _S15
    x = (x * _M2) & _MASK
    x ^= x >> _S16
    return x


@kernel
def uniform(key, salt):
    """One number in [0, 1) for a sample key; `salt` is sampling.dimension_salt(dim, seed)."""
    folded = (key ^ (key >> _S32)) & _MASK
    return np.float64(hash_u32(folded ^ salt) >> _S8) * _UNIT


@kernel
def grid_shape(n):
    """The most square cols x rows grid with exactly n cells (sampling.grid_shape)."""
    cols = int(np.floor(np.sqrt(n)))
    while n % cols:
        cols -= 1
    return n // cols, cols


_ONE = np.uint64(1)
_TOP = np.uint64(1 << 31)
_LK = (np.uint64(0x6C50B47C), np.uint64(0xB82F1E52), np.uint64(0xC7AFE638),
       np.uint64(0x8D22F6E6))
_SWAPS = ((np.uint64(1), np.uint64(0x55555555)), (np.uint64(2), np.uint64(0x33333333)),
          (np.uint64(4), np.uint64(0x0F0F0F0F)), (np.uint64(8), np.uint64(0x00FF00FF)))


@kernel
def reverse_bits(x):
    """sampling.reverse_bits for one value."""
    x = x & _MASK
    for shift, mask in _SWAPS:
        x = ((x >> shift) & mask) | ((x & mask) << shift)
    return ((x >> _S16) | (x << _S16)) & _MASK


@kernel
def owen_scramble(x, seed):
    """sampling.owen_scramble for one value."""
    x = reverse_bits(x)
    x = (x + (seed & _MASK)) & _MASK
    for m in _LK:
        x ^= (x * m) & _MASK
    return reverse_bits(x)


@kernel
def sobol_light_sample(key, which, count, salt0, salt1):
    """sampling.sobol_light_samples for one light sample: (u1, u2) in [0, 1)."""
    index = ((key & _MASK) * np.uint64(count) + np.uint64(which)) & _MASK
    high = hash_u32(key >> _S32)
    x1 = np.uint64(0)
    v = _TOP
    for bit in range(32):
        if (index >> np.uint64(bit)) & _ONE:
            x1 ^= v
        v ^= v >> _ONE
    x0 = reverse_bits(index)
    u1 = np.float64(owen_scramble(x0, high ^ salt0) >> _S8) * _UNIT
    u2 = np.float64(owen_scramble(x1, high ^ salt1) >> _S8) * _UNIT
    return u1, u2
