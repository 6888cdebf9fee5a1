"""White Noise, Gradient, Wave and Magic hit by hit for the compiled interpreter: the
formulas of core/nodes/patterns.py (the reference)."""
import math

import numpy as np

from ..nodes.patterns import TWO_PI_F
from . import kernel
from .bits import float_bits as bitcast_float
from .hashing import hash_words
from .noise import fbm

INV_U32 = np.float32(1.0 / np.float32(0xFFFFFFFF))


@kernel
def float_bits(x):
    """__float_as_uint of x rounded to float32 (a bitcast: a scratch array per hash made
    Voronoi's 27-cell search slower than the NumPy back end)."""
    return np.int64(bitcast_float(np.float32(x))) & 0xFFFFFFFF


@kernel
def hash_to_unit(n, a, b, c, d):
    """hash_float{,2,3,4}_to_float of the first n of a, b, c, d: [0, 1] in float32."""
    h = hash_words(n, float_bits(a), float_bits(b), float_bits(c), float_bits(d))
    return np.float64(np.float32(h) * INV_U32)


@kernel
def white_noise(dims, want_color, x, y, z, w, out):
    if dims == 1:
        first = hash_to_unit(1, w, 0.0, 0.0, 0.0)
    elif dims == 2:
        first = hash_to_unit(2, x, y, 0.0, 0.0)
    elif dims == 3:
        first = hash_to_unit(3, x, y, z, 0.0)
    else:
        first = hash_to_unit(4, x, y, z, w)
    out[0] = out[1] = out[2] = first
    if not want_color:
        return
    for ch in range(1, 3):
        s = float(ch)
        if dims == 1:
            out[ch] = hash_to_unit(2, w, s, 0.0, 0.0)
        elif dims == 2:
            out[ch] = hash_to_unit(3, x, y, s, 0.0)
        elif dims == 3:
            out[ch] = hash_to_unit(4, x, y, z, s)
        elif ch == 1:
            out[ch] = hash_to_unit(4, z, x, w, y)
        else:
            out[ch] = hash_to_unit(4, w, z, y, x)


@kernel
def gradient(kind, x, y, z):
    if kind == 0:          # LINEAR
        f = x
    elif kind == 1:        # QUADRATIC
        f = max(x, 0.0) ** 2
    elif kind == 2:        # EASING
        r = min(max(x, 0.0), 1.0)
        f = 3.0 * r * r - 2.0 * r * r * r
    elif kind == 3:        # DIAGONAL
        f = (x + y) * 0.5
    elif kind == 6:        # RADIAL
        f = math.atan2(y, x) / TWO_PI_F + 0.5
    else:                  # SPHERICAL, QUADRATIC_SPHERE
        r = max(0.999999 - math.sqrt(x * x + y * y + z * z), 0.0)
        f = r * r if kind == 5 else r
    return min(max(f, 0.0), 1.0)


@kernel
def wave(kind, direction, profile, vx, vy, vz, scale, distortion, detail, dscale,
         droughness, phase):
    x = (vx * scale + 0.000001) * 0.999999
    y = (vy * scale + 0.000001) * 0.999999
    z = (vz * scale + 0.000001) * 0.999999
    if kind == 0:          # BANDS
        if direction == 0:
            n = x * 20.0
        elif direction == 1:
            n = y * 20.0
        elif direction == 2:
            n = z * 20.0
        else:
            n = (x + y + z) * 10.0
    else:                  # RINGS about an axis, or SPHERICAL
        rx = 0.0 if direction == 0 else x
        ry = 0.0 if direction == 1 else y
        rz = 0.0 if direction == 2 else z
        n = math.sqrt(rx * rx + ry * ry + rz * rz) * 20.0
    n += phase
    if distortion != 0.0:
        detail = min(max(detail, 0.0), 15.0)
        n += distortion * (fbm(3, x * dscale, y * dscale, z * dscale, 0.0, detail, droughness,
                               2.0, True) * 2.0 - 1.0)
    if profile == 0:       # SIN
        return 0.5 + 0.5 * math.sin(n - math.pi / 2.0)
    n /= TWO_PI_F
    if profile == 1:       # SAW
        return n - math.floor(n)
    return abs(n - math.floor(n + 0.5)) * 2.0


@kernel
def magic(depth, vx, vy, vz, scale, d, out):
    px, py, pz = np.fmod(vx, TWO_PI_F), np.fmod(vy, TWO_PI_F), np.fmod(vz, TWO_PI_F)
    x = math.sin((px + py + pz) * 5.0 * scale)
    y = math.cos((-px + py - pz) * 5.0 * scale)
    z = -math.cos((-px - py + pz) * 5.0 * scale)
    if depth > 0:
        x, y, z = x * d, y * d, z * d
        y = -math.cos(x - y + z) * d
    if depth > 1:
        x = math.cos(x - y - z) * d
    if depth > 2:
        z = math.sin(-x - y - z) * d
    if depth > 3:
        x = -math.cos(-x + y - z) * d
    if depth > 4:
        y = -math.sin(-x + y + z) * d
    if depth > 5:
        y = -math.cos(-x + y + z) * d
    if depth > 6:
        x = math.cos(x + y + z) * d
    if depth > 7:
        z = math.sin(x + y - z) * d
    if depth > 8:
        x = -math.cos(-x - y + z) * d
    if depth > 9:
        y = -math.sin(x - y + z) * d
    if d != 0.0:
        x, y, z = x / (2.0 * d), y / (2.0 * d), z / (2.0 * d)
    out[0], out[1], out[2] = 0.5 - x, 0.5 - y, 0.5 - z


@kernel
def brick_noise(n):
    m = 0xFFFFFFFF
    n = (n & m) + 1013 & 0x7FFFFFFF
    n = (n >> 13) ^ n
    t = (((n * n) & m) * 60493 + 19990303) & m
    nn = ((n * t) & m) + 1376312589 & 0x7FFFFFFF
    return 0.5 * np.float64(np.float32(nn) / np.float32(1073741824.0))


@kernel
def brick(consts, k, regs, a, c1, c2, mortar, b, cc):
    """svm_brick into (tint, mortar factor); k: (offset, its frequency, squash, its
    frequency) in the constant table."""
    offset_amount, offset_freq = consts[k], int(consts[k + 1])
    squash_amount, squash_freq = consts[k + 2], int(consts[k + 3])
    scale, mortar_size, mortar_smooth = regs[b, 0], regs[b, 1], regs[b, 2]
    bias, width, height = regs[cc, 0], regs[cc, 1], regs[cc, 2]
    px, py = regs[a, 0] * scale, regs[a, 1] * scale
    row = np.int64(math.floor(py / height))
    shift = 0.0
    if offset_freq != 0 and squash_freq != 0:
        if row % squash_freq == 0:
            width *= squash_amount
        shift = 0.0 if row % offset_freq != 0 else width * offset_amount
    number = np.int64(math.floor((px + shift) / width))
    x = px + shift - width * number
    y = py - height * row
    tint = min(max(brick_noise((row << 16) + (number & 0xFFFF)) + bias, 0.0), 1.0)
    edge = min(min(x, y), min(width - x, height - y))
    if edge >= mortar_size:
        f = 0.0
    elif mortar_smooth == 0.0:
        f = 1.0
    else:
        t = (1.0 - edge / mortar_size) / mortar_smooth
        f = 0.0 if t <= 0.0 else (1.0 if t >= 1.0 else 3.0 * t * t - 2.0 * t * t * t)
    return tint, f
