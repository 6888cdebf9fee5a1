"""Cycles' Perlin noise and its fractals (svm/noise.h, fractal_noise.h, noisetex.h),
vectorised over hits in float64: the Noise Texture node in 1D to 4D, every noise type of
Blender 4.1+, distortion and the Color output. Points are (N, d) arrays."""
from __future__ import annotations

import numpy as np

from .codes import NOISE_TYPES
from .hashing import as_uint, hash_floats, hash_uint
# OSL's measured factors that bring each dimension's Perlin noise to about [-1, 1].
NOISE_SCALE = {1: 0.2500, 2: 0.6616, 3: 0.9820, 4: 0.8344}
# Noise repeats every REPEAT units: Cycles wraps coordinates before float32 runs out.
REPEAT = 100000.0
MAX_DETAIL = 15.0


def fade(t):
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def _signed(x, bit):
    return np.where(bit != 0, -x, x)


def gradient(h, f):
    """Cycles' grad1 .. grad4: the dot product of a hashed gradient with the offset f."""
    d = f.shape[1]
    x = f[:, 0]
    if d == 1:
        h = h & 15
        return _signed(1.0 + (h & 7), h & 8) * x
    y = f[:, 1]
    if d == 2:
        h = h & 7
        u, v = np.where(h < 4, x, y), 2.0 * np.where(h < 4, y, x)
        return _signed(u, h & 1) + _signed(v, h & 2)
    z = f[:, 2]
    if d == 3:
        h = h & 15
        u = np.where(h < 8, x, y)
        v = np.where(h < 4, y, np.where((h == 12) | (h == 14), x, z))
        return _signed(u, h & 1) + _signed(v, h & 2)
    w = f[:, 3]
    h = h & 31
    u, v, s = np.where(h < 24, x, y), np.where(h < 16, y, z), np.where(h < 8, z, w)
    return _signed(u, h & 1) + _signed(v, h & 2) + _signed(s, h & 4)


def perlin(p: np.ndarray) -> np.ndarray:
    """Perlin noise at (N, d) points: gradients at the cell's 2^d corners, blended by the
    quintic fade (a sum over corners of the multilinear weights, which is the nested
    mix of Cycles' bi_mix/tri_mix/quad_mix written out)."""
    d = p.shape[1]
    cell = np.floor(p)
    f = p - cell
    cell = cell.astype(np.int64)
    u = fade(f)
    total = np.zeros(len(p))
    for corner in range(1 << d):
        bits = np.array([(corner >> k) & 1 for k in range(d)])
        weight = np.prod(np.where(bits == 1, u, 1.0 - u), axis=1)
        h = hash_uint(*(as_uint(cell[:, k] + bits[k]) for k in range(d))).astype(np.int64)
        total += weight * gradient(h, f - bits)
    return total


def snoise(p: np.ndarray) -> np.ndarray:
    """Signed noise, about [-1, 1]."""
    return NOISE_SCALE[p.shape[1]] * perlin(np.fmod(p, REPEAT))


def random_offset(seed: float, d: int) -> np.ndarray:
    """random_float{,2,3,4}_offset: a (d,) shift in [100, 200] that acts as a seed."""
    if d == 1:
        h = hash_floats(np.float32(seed))
        return np.array([np.float32(100.0) + np.float32(h) * np.float32(100.0)], np.float64)
    return np.array([np.float32(100.0) + np.float32(hash_floats(np.float32(seed),
                                                                 np.float32(k)))
                     * np.float32(100.0) for k in range(d)], np.float64)


def _octaves(detail):
    return np.floor(detail).astype(np.int64)


def fbm(p, detail, roughness, lacunarity, normalize: bool):
    n = _octaves(detail)
    fscale, amp = np.ones(len(p)), np.ones(len(p))
    maxamp, total = np.zeros(len(p)), np.zeros(len(p))
    for i in range(int(n.max(initial=0)) + 1):
        on = i <= n
        t = snoise(fscale[:, None] * p)
        total = np.where(on, total + t * amp, total)
        maxamp = np.where(on, maxamp + amp, maxamp)
        amp = np.where(on, amp * roughness, amp)
        fscale = np.where(on, fscale * lacunarity, fscale)
    rmd = detail - np.floor(detail)
    total2 = total + snoise(fscale[:, None] * p) * amp
    if normalize:
        low = 0.5 * total / maxamp + 0.5
        high = 0.5 * total2 / (maxamp + amp) + 0.5
        return np.where(rmd != 0.0, low + (high - low) * rmd, low)
    return np.where(rmd != 0.0, total + (total2 - total) * rmd, total)


def multi_fractal(p, detail, roughness, lacunarity):
    n = _octaves(detail)
    value, pwr = np.ones(len(p)), np.ones(len(p))
    for i in range(int(n.max(initial=0)) + 1):
        on = i <= n
        value = np.where(on, value * (pwr * snoise(p) + 1.0), value)
        pwr = np.where(on, pwr * roughness, pwr)
        p = np.where(on[:, None], p * lacunarity[:, None], p)
    rmd = detail - np.floor(detail)
    return np.where(rmd != 0.0, value * (rmd * pwr * snoise(p) + 1.0), value)


def hetero_terrain(p, detail, roughness, lacunarity, offset):
    n = _octaves(detail)
    pwr = roughness.copy()
    value = offset + snoise(p)
    p = p * lacunarity[:, None]
    for i in range(1, int(n.max(initial=0)) + 1):
        on = i <= n
        value = np.where(on, value + (snoise(p) + offset) * pwr * value, value)
        pwr = np.where(on, pwr * roughness, pwr)
        p = np.where(on[:, None], p * lacunarity[:, None], p)
    rmd = detail - np.floor(detail)
    return np.where(rmd != 0.0, value + rmd * (snoise(p) + offset) * pwr * value, value)


def hybrid_multi_fractal(p, detail, roughness, lacunarity, offset, gain):
    n = _octaves(detail)
    pwr, weight, value = np.ones(len(p)), np.ones(len(p)), np.zeros(len(p))
    for i in range(int(n.max(initial=0)) + 1):
        on = (weight > 0.001) & (i <= n)      # the loop stops once the weight dies out
        weight = np.where(on, np.minimum(weight, 1.0), weight)
        signal = (snoise(p) + offset) * pwr
        pwr = np.where(on, pwr * roughness, pwr)
        value = np.where(on, value + weight * signal, value)
        weight = np.where(on, weight * gain * signal, weight)
        p = np.where(on[:, None], p * lacunarity[:, None], p)
    rmd = detail - np.floor(detail)
    last = (rmd != 0.0) & (weight > 0.001)
    signal = (snoise(p) + offset) * pwr
    return np.where(last, value + rmd * np.minimum(weight, 1.0) * signal, value)


def ridged_multi_fractal(p, detail, roughness, lacunarity, offset, gain):
    n = _octaves(detail)
    pwr = roughness.copy()
    signal = (offset - np.abs(snoise(p))) ** 2
    value = signal
    for i in range(1, int(n.max(initial=0)) + 1):
        on = i <= n
        p = np.where(on[:, None], p * lacunarity[:, None], p)
        weight = np.clip(signal * gain, 0.0, 1.0)
        fresh = (offset - np.abs(snoise(p))) ** 2 * weight
        signal = np.where(on, fresh, signal)
        value = np.where(on, value + fresh * pwr, value)
        pwr = np.where(on, pwr * roughness, pwr)
    return value


def noise_select(kind: int, p, detail, roughness, lacunarity, offset, gain, normalize):
    name = NOISE_TYPES[kind]
    if name == "FBM":
        return fbm(p, detail, roughness, lacunarity, normalize)
    if name == "MULTIFRACTAL":
        return multi_fractal(p, detail, roughness, lacunarity)
    if name == "HETERO_TERRAIN":
        return hetero_terrain(p, detail, roughness, lacunarity, offset)
    if name == "HYBRID_MULTIFRACTAL":
        return hybrid_multi_fractal(p, detail, roughness, lacunarity, offset, gain)
    return ridged_multi_fractal(p, detail, roughness, lacunarity, offset, gain)


def noise_texture(dims: int, kind: int, normalize: bool, want_color: bool, vector, w,
                  scale, detail, roughness, lacunarity, offset, gain, distortion):
    """svm_node_tex_noise: (N, 3) rows, the Fac in all three channels or the Color.
    `vector` is (N, 3); the other inputs (N,) floats."""
    detail = np.clip(detail, 0.0, MAX_DETAIL)
    roughness = np.maximum(roughness, 0.0)
    vector, w = vector * scale[:, None], w * scale
    p = {1: w[:, None], 2: vector[:, :2], 3: vector,
         4: np.column_stack([vector, w])}[dims]
    if np.any(distortion != 0.0):
        shift = np.column_stack([snoise(p + random_offset(k, dims)) for k in range(dims)])
        p = p + np.where((distortion != 0.0)[:, None], shift * distortion[:, None], 0.0)
    args = (detail, roughness, lacunarity, offset, gain, normalize)
    value = noise_select(kind, p, *args)
    if not want_color:
        return np.repeat(value[:, None], 3, axis=1)
    return np.column_stack([value] + [noise_select(kind, p + random_offset(seed, dims), *args)
                                      for seed in (dims, dims + 1)])


def offset_table() -> np.ndarray:
    """random_offset(seed, d) for seeds 0..5 and d = 1..4, as a (6, 5, 4) table (unused
    entries zero): the compiled interpreter reads it instead of hashing floats."""
    table = np.zeros((6, 5, 4))
    for seed in range(6):
        for d in range(1, 5):
            table[seed, d, :d] = random_offset(seed, d)
    return table
