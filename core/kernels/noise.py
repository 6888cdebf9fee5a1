"""Cycles' Perlin noise and its fractals, hit by hit, for the compiled interpreter: the
same formulas as core/nodes/noise.py (the reference), on up to four scalar coordinates."""
import math

import numpy as np

from ..nodes.noise import MAX_DETAIL, REPEAT, offset_table
from . import kernel
from .hashing import hash_words

OFFSETS = offset_table()
SCALE = np.array([0.0, 0.2500, 0.6616, 0.9820, 0.8344])
FBM, MULTIFRACTAL, HYBRID, RIDGED, HETERO = 1, 0, 2, 3, 4   # codes.NOISE_TYPES


@kernel
def fade(t):
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


@kernel
def _signed(x, bit):
    return -x if bit != 0 else x


@kernel
def gradient(d, h, x, y, z, w):
    if d == 1:
        h = h & 15
        return _signed(1.0 + (h & 7), h & 8) * x
    if d == 2:
        h = h & 7
        u, v = (x, 2.0 * y) if h < 4 else (y, 2.0 * x)
        return _signed(u, h & 1) + _signed(v, h & 2)
    if d == 3:
        h = h & 15
        u = x if h < 8 else y
        v = y if h < 4 else (x if h == 12 or h == 14 else z)
        return _signed(u, h & 1) + _signed(v, h & 2)
    h = h & 31
    u = x if h < 24 else y
    v = y if h < 16 else z
    s = z if h < 8 else w
    return _signed(u, h & 1) + _signed(v, h & 2) + _signed(s, h & 4)


@kernel
def perlin(d, x, y, z, w):
    """Gradients at the cell's 2^d corners summed with multilinear fade weights."""
    cx, cy, cz, cw = math.floor(x), math.floor(y), math.floor(z), math.floor(w)
    fx, fy, fz, fw = x - cx, y - cy, z - cz, w - cw
    ux, uy, uz, uw = fade(fx), fade(fy), fade(fz), fade(fw)
    ix, iy, iz, iw = np.int64(cx), np.int64(cy), np.int64(cz), np.int64(cw)
    total = 0.0
    for corner in range(1 << d):
        bx, by, bz, bw = corner & 1, (corner >> 1) & 1, (corner >> 2) & 1, (corner >> 3) & 1
        weight = ux if bx else 1.0 - ux
        if d >= 2:
            weight *= uy if by else 1.0 - uy
        if d >= 3:
            weight *= uz if bz else 1.0 - uz
        if d == 4:
            weight *= uw if bw else 1.0 - uw
        h = hash_words(d, ix + bx, iy + by, iz + bz, iw + bw)
        total += weight * gradient(d, h, fx - bx, fy - by, fz - bz, fw - bw)
    return total


@kernel
def snoise(d, x, y, z, w):
    return SCALE[d] * perlin(d, np.fmod(x, REPEAT), np.fmod(y, REPEAT),
                             np.fmod(z, REPEAT), np.fmod(w, REPEAT))


@kernel
def fbm(d, x, y, z, w, detail, roughness, lacunarity, normalize):
    fscale, amp, maxamp, total = 1.0, 1.0, 0.0, 0.0
    for _ in range(int(detail) + 1):
        total += snoise(d, fscale * x, fscale * y, fscale * z, fscale * w) * amp
        maxamp += amp
        amp *= roughness
        fscale *= lacunarity
    rmd = detail - math.floor(detail)
    low = 0.5 * total / maxamp + 0.5 if normalize else total
    if rmd == 0.0:
        return low
    total2 = total + snoise(d, fscale * x, fscale * y, fscale * z, fscale * w) * amp
    high = 0.5 * total2 / (maxamp + amp) + 0.5 if normalize else total2
    return low + (high - low) * rmd


@kernel
def multi_fractal(d, x, y, z, w, detail, roughness, lacunarity):
    value, pwr = 1.0, 1.0
    for _ in range(int(detail) + 1):
        value *= pwr * snoise(d, x, y, z, w) + 1.0
        pwr *= roughness
        x, y, z, w = x * lacunarity, y * lacunarity, z * lacunarity, w * lacunarity
    rmd = detail - math.floor(detail)
    if rmd != 0.0:
        value *= rmd * pwr * snoise(d, x, y, z, w) + 1.0
    return value


@kernel
def hetero_terrain(d, x, y, z, w, detail, roughness, lacunarity, offset):
    pwr = roughness
    value = offset + snoise(d, x, y, z, w)
    x, y, z, w = x * lacunarity, y * lacunarity, z * lacunarity, w * lacunarity
    for _ in range(1, int(detail) + 1):
        value += (snoise(d, x, y, z, w) + offset) * pwr * value
        pwr *= roughness
        x, y, z, w = x * lacunarity, y * lacunarity, z * lacunarity, w * lacunarity
    rmd = detail - math.floor(detail)
    if rmd != 0.0:
        value += rmd * (snoise(d, x, y, z, w) + offset) * pwr * value
    return value


@kernel
def hybrid_multi_fractal(d, x, y, z, w, detail, roughness, lacunarity, offset, gain):
    pwr, value, weight = 1.0, 0.0, 1.0
    i = 0
    while weight > 0.001 and i <= int(detail):
        weight = min(weight, 1.0)
        signal = (snoise(d, x, y, z, w) + offset) * pwr
        pwr *= roughness
        value += weight * signal
        weight *= gain * signal
        x, y, z, w = x * lacunarity, y * lacunarity, z * lacunarity, w * lacunarity
        i += 1
    rmd = detail - math.floor(detail)
    if rmd != 0.0 and weight > 0.001:
        value += rmd * min(weight, 1.0) * (snoise(d, x, y, z, w) + offset) * pwr
    return value


@kernel
def ridged_multi_fractal(d, x, y, z, w, detail, roughness, lacunarity, offset, gain):
    pwr = roughness
    signal = offset - abs(snoise(d, x, y, z, w))
    signal *= signal
    value = signal
    for _ in range(1, int(detail) + 1):
        x, y, z, w = x * lacunarity, y * lacunarity, z * lacunarity, w * lacunarity
        weight = min(max(signal * gain, 0.0), 1.0)
        signal = offset - abs(snoise(d, x, y, z, w))
        signal = signal * signal * weight
        value += signal * pwr
        pwr *= roughness
    return value


@kernel
def noise_select(kind, d, x, y, z, w, detail, roughness, lacunarity, offset, gain,
                 normalize):
    if kind == FBM:
        return fbm(d, x, y, z, w, detail, roughness, lacunarity, normalize)
    if kind == MULTIFRACTAL:
        return multi_fractal(d, x, y, z, w, detail, roughness, lacunarity)
    if kind == HETERO:
        return hetero_terrain(d, x, y, z, w, detail, roughness, lacunarity, offset)
    if kind == HYBRID:
        return hybrid_multi_fractal(d, x, y, z, w, detail, roughness, lacunarity, offset,
                                    gain)
    return ridged_multi_fractal(d, x, y, z, w, detail, roughness, lacunarity, offset, gain)


@kernel
def _shift(k, d, x, y, z, w, distortion):
    """The distortion's shift of coordinate k of d (none beyond the d used)."""
    if k >= d:
        return 0.0
    o = OFFSETS[k, d]
    return snoise(d, x + o[0], y + o[1], z + o[2], w + o[3]) * distortion


@kernel
def noise_texture(d, kind, normalize, want_color, vx, vy, vz, vw, scale, detail,
                  roughness, lacunarity, offset, gain, distortion, out):
    """svm_node_tex_noise into out (3,): the Fac thrice, or the Color."""
    detail = min(max(detail, 0.0), MAX_DETAIL)
    roughness = max(roughness, 0.0)
    if d == 1:
        x, y, z, w = vw * scale, 0.0, 0.0, 0.0
    else:
        x, y, z, w = vx * scale, vy * scale, vz * scale, vw * scale
        if d == 2:
            z = 0.0
        if d < 4:
            w = 0.0
    if distortion != 0.0:
        x, y, z, w = (x + _shift(0, d, x, y, z, w, distortion),
                      y + _shift(1, d, x, y, z, w, distortion),
                      z + _shift(2, d, x, y, z, w, distortion),
                      w + _shift(3, d, x, y, z, w, distortion))
    value = noise_select(kind, d, x, y, z, w, detail, roughness, lacunarity, offset, gain,
                         normalize)
    out[0] = out[1] = out[2] = value
    if want_color:
        for ch in range(1, 3):
            o = OFFSETS[d + ch - 1, d]
            out[ch] = noise_select(kind, d, x + o[0], y + o[1], z + o[2], w + o[3], detail,
                                   roughness, lacunarity, offset, gain, normalize)
