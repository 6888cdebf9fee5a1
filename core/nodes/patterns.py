"""The other procedural textures as Cycles' svm/*.h compute them, vectorised over hits:
White Noise (white_noise.h), Gradient (gradient.h), Wave (wave.h) and Magic (magic.h).
Vectors are (N, 3) rows, other inputs (N,) floats; results (N, 3) rows."""
from __future__ import annotations

import numpy as np

from .hashing import hash_floats
from .noise import MAX_DETAIL, fbm

GRADIENT_TYPES = ("LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "SPHERICAL",
                  "QUADRATIC_SPHERE", "RADIAL")
WAVE_TYPES = ("BANDS", "RINGS")
BANDS_DIRECTIONS = ("X", "Y", "Z", "DIAGONAL")
RINGS_DIRECTIONS = ("X", "Y", "Z", "SPHERICAL")
WAVE_PROFILES = ("SIN", "SAW", "TRI")
TWO_PI_F = float(np.float32(2.0 * np.pi))       # Cycles' M_2PI_F, a float32


def _grey(x):
    return np.repeat(x[:, None], 3, axis=1)


def white_noise(dims: int, want_color: bool, vector, w):
    """The hash of the input's float32 bits: a value, or three (hash_float*_to_float3)."""
    x, y, z = vector[:, 0], vector[:, 1], vector[:, 2]
    key = {1: (w,), 2: (x, y), 3: (x, y, z), 4: (x, y, z, w)}[dims]
    if not want_color:
        return _grey(hash_floats(*key))
    if dims == 4:       # the other two channels hash the components reordered
        return np.column_stack([hash_floats(*key), hash_floats(z, x, w, y),
                                hash_floats(w, z, y, x)])
    return np.column_stack([hash_floats(*key)] + [hash_floats(*key, np.full_like(x, s))
                                                  for s in (1.0, 2.0)])


def gradient(kind: int, vector):
    x, y, z = vector[:, 0], vector[:, 1], vector[:, 2]
    name = GRADIENT_TYPES[kind]
    if name == "LINEAR":
        f = x
    elif name == "QUADRATIC":
        f = np.maximum(x, 0.0) ** 2
    elif name == "EASING":
        r = np.clip(x, 0.0, 1.0)
        f = 3.0 * r * r - 2.0 * r * r * r
    elif name == "DIAGONAL":
        f = (x + y) * 0.5
    elif name == "RADIAL":
        f = np.arctan2(y, x) / TWO_PI_F + 0.5
    else:       # the bias gives exactly zero on a unit vector
        r = np.maximum(0.999999 - np.sqrt(x * x + y * y + z * z), 0.0)
        f = r * r if name == "QUADRATIC_SPHERE" else r
    return _grey(np.clip(f, 0.0, 1.0))


def wave(kind: int, direction: int, profile: int, vector, scale, distortion, detail,
         detail_scale, detail_roughness, phase):
    p = (vector * scale[:, None] + 0.000001) * 0.999999
    if WAVE_TYPES[kind] == "BANDS":
        n = p[:, direction] * 20.0 if direction < 3 else p.sum(axis=1) * 10.0
    else:
        keep = np.ones(3)
        if direction < 3:
            keep[direction] = 0.0
        n = np.sqrt(((p * keep) ** 2).sum(axis=1)) * 20.0
    n = n + phase
    detail = np.clip(detail, 0.0, MAX_DETAIL)
    turbulence = fbm(p * detail_scale[:, None], detail, detail_roughness,
                     np.full(len(p), 2.0), True) * 2.0 - 1.0
    n = np.where(distortion != 0.0, n + distortion * turbulence, n)
    name = WAVE_PROFILES[profile]
    if name == "SIN":
        return _grey(0.5 + 0.5 * np.sin(n - np.pi / 2.0))
    n = n / TWO_PI_F
    if name == "SAW":
        return _grey(n - np.floor(n))
    return _grey(np.abs(n - np.floor(n + 0.5)) * 2.0)


def magic(depth: int, want_fac: bool, vector, scale, distortion):
    """svm_magic: sines and cosines of the coordinates folded into each other `depth`
    times; the Fac is the colour's average."""
    px, py, pz = (np.fmod(vector[:, k], TWO_PI_F) for k in range(3))
    d = distortion
    x = np.sin((px + py + pz) * 5.0 * scale)
    y = np.cos((-px + py - pz) * 5.0 * scale)
    z = -np.cos((-px - py + pz) * 5.0 * scale)
    if depth > 0:
        x, y, z = x * d, y * d, z * d
        y = -np.cos(x - y + z) * d
    steps = ("x", lambda: np.cos(x - y - z)), ("z", lambda: np.sin(-x - y - z)), \
        ("x", lambda: -np.cos(-x + y - z)), ("y", lambda: -np.sin(-x + y + z)), \
        ("y", lambda: -np.cos(-x + y + z)), ("x", lambda: np.cos(x + y + z)), \
        ("z", lambda: np.sin(x + y - z)), ("x", lambda: -np.cos(-x - y + z)), \
        ("y", lambda: -np.sin(x - y + z))
    for which, step in steps[:max(depth - 1, 0)]:
        value = step() * d
        if which == "x":
            x = value
        elif which == "y":
            y = value
        else:
            z = value
    twice = np.where(d != 0.0, 2.0 * d, 1.0)
    color = np.column_stack([0.5 - x / twice, 0.5 - y / twice, 0.5 - z / twice])
    return _grey(color.mean(axis=1)) if want_fac else color


def brick_noise(n):
    """Cycles' fast integer noise of the brick's number, in uint32 arithmetic: [0, 1)."""
    n = np.asarray(n, dtype=np.int64).astype(np.uint32)
    with np.errstate(over="ignore"):
        n = (n + np.uint32(1013)) & np.uint32(0x7FFFFFFF)
        n = (n >> np.uint32(13)) ^ n
        nn = (n * (n * n * np.uint32(60493) + np.uint32(19990303)) + np.uint32(1376312589)) \
            & np.uint32(0x7FFFFFFF)
    return 0.5 * (nn.astype(np.float32) / np.float32(1073741824.0)).astype(np.float64)


def brick(want_fac: bool, settings, vector, color1, color2, mortar, scale, mortar_size,
          mortar_smooth, bias, brick_width, row_height):
    """svm_brick: rows of bricks, every offset_frequency-th row shifted and every
    squash_frequency-th squashed; a tint per brick between the colours; mortar at the
    edges. `settings` = (offset, offset_frequency, squash, squash_frequency)."""
    offset_amount, offset_freq, squash_amount, squash_freq = settings
    p = vector * scale[:, None]
    row = np.floor(p[:, 1] / row_height).astype(np.int64)
    shift = np.zeros(len(p))
    if offset_freq and squash_freq:
        brick_width = np.where(row % int(squash_freq) != 0, brick_width,
                               brick_width * squash_amount)
        shift = np.where(row % int(offset_freq) != 0, 0.0, brick_width * offset_amount)
    number = np.floor((p[:, 0] + shift) / brick_width).astype(np.int64)
    x = p[:, 0] + shift - brick_width * number
    y = p[:, 1] - row_height * row
    tint = np.clip(brick_noise((row << 16) + (number & 0xFFFF)) + bias, 0.0, 1.0)
    edge = np.minimum(np.minimum(x, y), np.minimum(brick_width - x, row_height - y))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (1.0 - edge / mortar_size) / np.where(mortar_smooth != 0.0, mortar_smooth, 1.0)
    smooth = np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, 3.0 * t * t - 2.0 * t * t * t))
    f = np.where(edge >= mortar_size, 0.0, np.where(mortar_smooth == 0.0, 1.0, smooth))
    if want_fac:
        return _grey(f)
    tint, f = tint[:, None], f[:, None]
    inside = np.where(f != 1.0, (1.0 - tint) * color1 + tint * color2, color1)
    return inside * (1.0 - f) + mortar * f
