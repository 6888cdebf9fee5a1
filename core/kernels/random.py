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
