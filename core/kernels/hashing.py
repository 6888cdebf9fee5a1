"""lookup3 hashes for the compiled texture ops (core/nodes/hashing.py is the reference):
uint32 words held in int64 and masked after each step, which Numba compiles to plain
integer code."""
from . import kernel

M32 = 0xFFFFFFFF
SEED = 0xDEADBEEF + 13


@kernel
def rot(x, k):
    return ((x << k) | (x >> (32 - k))) & M32


@kernel
def final(a, b, c):
    c = ((c ^ b) - rot(b, 14)) & M32
    a = ((a ^ c) - rot(c, 11)) & M32
    b = ((b ^ a) - rot(a, 25)) & M32
    c = ((c ^ b) - rot(b, 16)) & M32
    a = ((a ^ c) - rot(c, 4)) & M32
    b = ((b ^ a) - rot(a, 14)) & M32
    return ((c ^ b) - rot(b, 24)) & M32


@kernel
def hash_words(n, kx, ky, kz, kw):
    """hash_uint .. hash_uint4 of the first n of (kx, ky, kz, kw), any int64 values."""
    a = b = c = (SEED + (n << 2)) & M32
    a = (a + kx) & M32
    if n >= 2:
        b = (b + ky) & M32
    if n >= 3:
        c = (c + kz) & M32
    if n == 4:
        a = ((a - c) & M32) ^ rot(c, 4)
        c = (c + b) & M32
        b = ((b - a) & M32) ^ rot(a, 6)
        a = (a + c) & M32
        c = ((c - b) & M32) ^ rot(b, 8)
        b = (b + a) & M32
        a = ((a - c) & M32) ^ rot(c, 16)
        c = (c + b) & M32
        b = ((b - a) & M32) ^ rot(a, 19)
        a = (a + c) & M32
        c = ((c - b) & M32) ^ rot(b, 4)
        b = (b + a) & M32
        a = (a + kw) & M32
    return final(a, b, c)
