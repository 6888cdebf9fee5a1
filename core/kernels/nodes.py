"""The compiled shader-program interpreter (core/nodes/reference.py is the reference):
hit by hit, a register file of RGB rows, the op codes of core/nodes/codes.py.

The dispatch is inlined into the loop over hits; the ops themselves are separate (not
inlined) functions, which keeps the cold compile short (everything inlined into one
function took minutes to compile here)."""
import math

import numpy as np

from ..nodes import codes as c
from . import allocating, helper, kernel
from .node_ops import (
    blend_channel,
    blend_hsv,
    fmod,
    hsv_to_rgb,
    lookup_1d,
    map_range,
    math_op,
    rgb_to_hsv,
    safe_divide,
    safe_pow,
    sign,
    wrap,
)
from .noise import noise_texture
from .patterns import brick, gradient, magic, wave, white_noise
from .texture import bilinear
from .voronoi import voronoi_texture

OP, SUB, DST, A, B, C, D, E, F, K = c.OP, c.SUB, c.DST, c.A, c.B, c.C, c.D, c.E, c.F, c.K
LUMA = c.LUMINANCE


def hit_values_of(values, n: int) -> np.ndarray:
    """The (n, codes.HIT_WIDTH) per-hit values array `evaluate` reads (its INPUT ops index
    every column without bounds checks): `values` as given when full, zeros elsewhere."""
    if values is not None and values.shape == (n, c.HIT_WIDTH) and \
            values.dtype == np.float64 and values.flags.c_contiguous:
        return values
    full = np.zeros((n, c.HIT_WIDTH))
    if values is not None:
        full[:, :values.shape[1]] = values
    return full


@allocating
def evaluate(material, which, uv, p, n, attr, code, consts, registers, output, pixels, images,
             rho):
    """rho[i] = the program's result at each hit i of material `which`."""
    _evaluate(material, which, uv, p, n, attr, code, consts, np.zeros((registers, 3)), output,
              pixels, images, rho)


@kernel
def _evaluate(material, which, uv, p, n, attr, code, consts, regs, output, pixels, images,
              rho):
    for i in range(len(material)):
        if material[i] != which:
            continue
        for row in range(code.shape[0]):
            step(code, row, regs, consts, pixels, images, uv, p, n, attr, i)
        for k in range(3):
            rho[i, k] = regs[output, k]


@helper
def _put(regs, dst, x, y, z):
    regs[dst, 0], regs[dst, 1], regs[dst, 2] = x, y, z


@helper
def step(code, row, regs, consts, pixels, images, uv, p, n, attr, i):
    op, sub, dst, k = code[row, OP], code[row, SUB], code[row, DST], code[row, K]
    a, b, cc, d = code[row, A], code[row, B], code[row, C], code[row, D]
    if op == c.CONST:
        _put(regs, dst, consts[k], consts[k + 1], consts[k + 2])
    elif op == c.INPUT:
        if sub == c.IN_UV:
            _put(regs, dst, uv[i, 0], uv[i, 1], 0.0)
        elif sub == c.IN_POSITION:
            _put(regs, dst, p[i, 0], p[i, 1], p[i, 2])
        elif sub == c.IN_NORMAL:
            _put(regs, dst, n[i, 0], n[i, 1], n[i, 2])
        elif sub == c.IN_OBJECT_RANDOM or sub == c.IN_OBJECT_ALPHA or \
                sub == c.IN_OBJECT_INDEX:
            # one float (codes.HIT_COLUMNS: random at 3, alpha at 7, index at 8), as grey
            col = 3 if sub == c.IN_OBJECT_RANDOM else (7 if sub == c.IN_OBJECT_ALPHA else 8)
            _put(regs, dst, attr[i, col], attr[i, col], attr[i, col])
        else:
            # the colour attribute (0..2), the object colour (4..6) or location (9..11)
            col = 0 if sub == c.IN_ATTRIBUTE else (4 if sub == c.IN_OBJECT_COLOR else 9)
            _put(regs, dst, attr[i, col], attr[i, col + 1], attr[i, col + 2])
    elif op == c.MATH:
        x = math_op(sub, regs[a, 0], regs[b, 0], regs[cc, 0])
        if k:
            x = min(max(x, 0.0), 1.0)
        _put(regs, dst, x, x, x)
    elif op == c.VMATH:
        vector_math(sub, regs, dst, a, b, cc, regs[d, 0])
    elif op == c.MIX:
        t = regs[a, 0]
        if sub >= 13 and sub <= 16:
            blend_hsv(sub, t, regs[b], regs[cc], regs[dst])
        else:
            for ch in range(3):
                regs[dst, ch] = blend_channel(sub, t, regs[b, ch], regs[cc, ch])
        if k & c.MIX_CLAMP:
            for ch in range(3):
                regs[dst, ch] = min(max(regs[dst, ch], 0.0), 1.0)
    elif op == c.LERP:
        for ch in range(3):
            regs[dst, ch] = regs[b, ch] * (1.0 - regs[a, ch]) + regs[cc, ch] * regs[a, ch]
    elif op == c.TABLE:
        per = sub & c.TABLE_PER_CHANNEL
        for ch in range(3):
            regs[dst, ch] = lookup_1d(consts, k, ch, regs[a, ch if per else 0], sub)
    elif op == c.HSV:
        hue_saturation_value(regs, dst, a, b, cc)
    elif op == c.BRIGHT:
        for ch in range(3):
            regs[dst, ch] = max((1.0 + regs[cc, 0]) * regs[a, ch]
                                + (regs[b, 0] - regs[cc, 0] * 0.5), 0.0)
    elif op == c.GAMMA:
        g = regs[b, 0]
        for ch in range(3):
            x = regs[a, ch]
            regs[dst, ch] = 1.0 if g == 0.0 else (safe_pow(x, g) if x > 0.0 else x)
    elif op == c.INVERT:
        for ch in range(3):
            regs[dst, ch] = regs[a, 0] * (1.0 - regs[b, ch]) + (1.0 - regs[a, 0]) * regs[b, ch]
    elif op == c.SEPARATE:
        x, y, z = regs[a, 0], regs[a, 1], regs[a, 2]
        if k:
            x, y, z = rgb_to_hsv(x, y, z)
        v = x if sub == 0 else (y if sub == 1 else z)
        _put(regs, dst, v, v, v)
    elif op == c.COMBINE:
        x, y, z = regs[a, 0], regs[b, 0], regs[cc, 0]
        if k:
            x, y, z = hsv_to_rgb(x, y, z)
        _put(regs, dst, x, y, z)
    elif op == c.CLAMP:
        lo, hi = regs[b, 0], regs[cc, 0]
        if sub == 1 and lo > hi:
            lo, hi = hi, lo
        for ch in range(3):
            regs[dst, ch] = min(max(regs[a, ch], lo), hi)
    elif op == c.MAP_RANGE:
        x = map_range(sub, regs[a, 0], regs[b, 0], regs[cc, 0], regs[d, 0],
                      regs[code[row, E], 0], regs[code[row, F], 0])
        _put(regs, dst, x, x, x)
    elif op == c.MAPPING:
        mapping(sub, regs, dst, a, b, cc, d)
    elif op == c.CHECKER:
        s = regs[d, 0]
        on = checker(regs[a, 0] * s, regs[a, 1] * s, regs[a, 2] * s)
        for ch in range(3):
            regs[dst, ch] = on if sub else (regs[b, ch] if on == 1.0 else regs[cc, ch])
    elif op == c.IMAGE:
        bilinear(pixels, images[k, 0], images[k, 1], images[k, 2], regs[a, 0], regs[a, 1],
                 regs[dst])
    elif op == c.AFFINE:
        x, y, z = regs[a, 0], regs[a, 1], regs[a, 2]
        for ch in range(3):
            m = k + 4 * ch
            regs[dst, ch] = consts[m] * x + consts[m + 1] * y + consts[m + 2] * z + consts[m + 3]
    elif op == c.TO_FLOAT:
        if sub == c.COLOR_TO_FLOAT:
            v = LUMA[0] * regs[a, 0] + LUMA[1] * regs[a, 1] + LUMA[2] * regs[a, 2]
        else:
            v = (regs[a, 0] + regs[a, 1] + regs[a, 2]) / 3.0
        _put(regs, dst, v, v, v)
    elif op == c.NOISE:
        noise_texture(sub % c.NOISE_TYPE_STEP, sub // c.NOISE_TYPE_STEP,
                      (k & c.NOISE_NORMALIZE) != 0, (k & c.NOISE_COLOR) != 0,
                      regs[a, 0], regs[a, 1], regs[a, 2], regs[b, 0], regs[b, 1], regs[b, 2],
                      regs[cc, 0], regs[cc, 1], regs[cc, 2], regs[d, 0], regs[d, 1], regs[dst])
    elif op == c.WHITE_NOISE:
        white_noise(sub, (k & c.NOISE_COLOR) != 0, regs[a, 0], regs[a, 1], regs[a, 2],
                    regs[b, 0], regs[dst])
    elif op == c.GRADIENT:
        x = gradient(sub, regs[a, 0], regs[a, 1], regs[a, 2])
        _put(regs, dst, x, x, x)
    elif op == c.WAVE:
        step = c.WAVE_STEP
        x = wave(sub // (step * step), (sub // step) % step, sub % step, regs[a, 0],
                 regs[a, 1], regs[a, 2], regs[b, 0], regs[b, 1], regs[b, 2], regs[cc, 0],
                 regs[cc, 1], regs[cc, 2])
        _put(regs, dst, x, x, x)
    elif op == c.MAGIC:
        magic(sub, regs[a, 0], regs[a, 1], regs[a, 2], regs[b, 0], regs[b, 1], regs[dst])
        if k & c.MAGIC_FAC:
            x = (regs[dst, 0] + regs[dst, 1] + regs[dst, 2]) / 3.0
            _put(regs, dst, x, x, x)
    elif op == c.BRICK:
        tint, f = brick(consts, k, regs, a, b, cc, d, code[row, E], code[row, F])
        if sub:
            _put(regs, dst, f, f, f)
        else:
            for ch in range(3):
                inside = regs[b, ch]
                if f != 1.0:
                    inside = (1.0 - tint) * regs[b, ch] + tint * regs[cc, ch]
                regs[dst, ch] = inside * (1.0 - f) + regs[d, ch] * f
    elif op == c.VORONOI:
        vs = c.VORONOI_STEP
        voronoi_texture(sub % vs, (sub // vs) % vs, sub // (vs * vs),
                        (k & c.VORONOI_NORMALIZE) != 0, k >> 1, regs[a, 0], regs[a, 1],
                        regs[a, 2], regs[d, 1], regs[b, 0], regs[b, 1], regs[b, 2],
                        regs[cc, 0], regs[cc, 1], regs[cc, 2], regs[d, 0], regs[dst])


@kernel
def checker(x, y, z):
    xi = abs(np.int64(math.floor((x + 0.000001) * 0.999999)))
    yi = abs(np.int64(math.floor((y + 0.000001) * 0.999999)))
    zi = abs(np.int64(math.floor((z + 0.000001) * 0.999999)))
    return 1.0 if (xi % 2 == yi % 2) == (zi % 2 == 1) else 0.0


@kernel
def hue_saturation_value(regs, dst, hsv, fac, color):
    h, s, v = rgb_to_hsv(regs[color, 0], regs[color, 1], regs[color, 2])
    h = h + regs[hsv, 0] + 0.5
    h = h - math.floor(h)
    s = min(max(s * regs[hsv, 1], 0.0), 1.0)
    x, y, z = hsv_to_rgb(h, s, v * regs[hsv, 2])
    f = regs[fac, 0]
    regs[dst, 0] = max(f * x + (1.0 - f) * regs[color, 0], 0.0)
    regs[dst, 1] = max(f * y + (1.0 - f) * regs[color, 1], 0.0)
    regs[dst, 2] = max(f * z + (1.0 - f) * regs[color, 2], 0.0)


@kernel
def mapping(kind, regs, dst, vec, loc, rot, scale):
    cx, cy, cz = math.cos(regs[rot, 0]), math.cos(regs[rot, 1]), math.cos(regs[rot, 2])
    sx, sy, sz = math.sin(regs[rot, 0]), math.sin(regs[rot, 1]), math.sin(regs[rot, 2])
    m = ((cy * cz, sy * sx * cz - cx * sz, sy * cx * cz + sx * sz),
         (cy * sz, sy * sx * sz + cx * cz, sy * cx * sz - sx * cz),
         (-sy, cy * sx, cy * cx))
    if kind == 1:
        v = (regs[vec, 0] - regs[loc, 0], regs[vec, 1] - regs[loc, 1],
             regs[vec, 2] - regs[loc, 2])
    elif kind == 3:
        v = (safe_divide(regs[vec, 0], regs[scale, 0]), safe_divide(regs[vec, 1], regs[scale, 1]),
             safe_divide(regs[vec, 2], regs[scale, 2]))
    else:
        v = (regs[vec, 0] * regs[scale, 0], regs[vec, 1] * regs[scale, 1],
             regs[vec, 2] * regs[scale, 2])
    if kind == 1:        # the transposed rotation undoes POINT's
        out = (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
               m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
               m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])
    else:
        out = (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
               m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
               m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])
    for ch in range(3):
        regs[dst, ch] = out[ch]
    if kind == 0:
        for ch in range(3):
            regs[dst, ch] += regs[loc, ch]
    elif kind == 1:
        for ch in range(3):
            regs[dst, ch] = safe_divide(regs[dst, ch], regs[scale, ch])
    elif kind == 3:
        length = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2)
        for ch in range(3):
            regs[dst, ch] = out[ch] / length if length > 0.0 else 0.0


@kernel
def vector_math(op, regs, dst, a, b, cc, scale):
    """Vector Math: one operation of codes.VMATH_OPS."""
    ax, ay, az = regs[a, 0], regs[a, 1], regs[a, 2]
    bx, by, bz = regs[b, 0], regs[b, 1], regs[b, 2]
    dot = ax * bx + ay * by + az * bz
    if op == 5:            # CROSS_PRODUCT
        _put(regs, dst, ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
        return
    if op == 6:            # PROJECT
        f = safe_divide(dot, bx * bx + by * by + bz * bz)
        _put(regs, dst, f * bx, f * by, f * bz)
        return
    if op == 7 or op == 8:  # REFLECT, REFRACT about the normalised b
        length = math.sqrt(bx * bx + by * by + bz * bz)
        if length > 0.0:
            bx, by, bz = bx / length, by / length, bz / length
        else:
            bx = by = bz = 0.0
        d = ax * bx + ay * by + az * bz
        if op == 7:
            _put(regs, dst, ax - 2.0 * d * bx, ay - 2.0 * d * by, az - 2.0 * d * bz)
            return
        k = 1.0 - scale * scale * (1.0 - d * d)
        if k < 0.0:
            _put(regs, dst, 0.0, 0.0, 0.0)
            return
        f = scale * d + math.sqrt(k)
        _put(regs, dst, scale * ax - f * bx, scale * ay - f * by, scale * az - f * bz)
        return
    if op == 9:            # FACEFORWARD
        s = 1.0 if regs[cc, 0] * bx + regs[cc, 1] * by + regs[cc, 2] * bz < 0.0 else -1.0
        _put(regs, dst, s * ax, s * ay, s * az)
        return
    if op == 10 or op == 11 or op == 12:   # DOT_PRODUCT, DISTANCE, LENGTH: floats
        if op == 11:
            dx, dy, dz = ax - bx, ay - by, az - bz
            v = math.sqrt(dx * dx + dy * dy + dz * dz)
        elif op == 12:
            v = math.sqrt(ax * ax + ay * ay + az * az)
        else:
            v = dot
        _put(regs, dst, v, v, v)
        return
    if op == 14:           # NORMALIZE
        length = math.sqrt(ax * ax + ay * ay + az * az)
        f = 1.0 / length if length > 0.0 else 0.0
        _put(regs, dst, ax * f, ay * f, az * f)
        return
    for ch in range(3):
        regs[dst, ch] = vector_channel(op, regs[a, ch], regs[b, ch], regs[cc, ch], scale)


@kernel
def vector_channel(op, a, b, c3, scale):
    """The component-wise Vector Math operations."""
    if op == 0:
        return a + b
    if op == 1:
        return a - b
    if op == 2:
        return a * b
    if op == 3:
        return safe_divide(a, b)
    if op == 4:
        return a * b + c3
    if op == 13:
        return a * scale
    if op == 15:
        return abs(a)
    if op == 16:
        return safe_pow(a, b)
    if op == 17:
        return sign(a)
    if op == 18:
        return min(a, b)
    if op == 19:
        return max(a, b)
    if op == 20:
        return math.floor(a)
    if op == 21:
        return math.ceil(a)
    if op == 22:
        return a - math.floor(a)
    if op == 23:
        return fmod(a, b)
    if op == 24:
        return wrap(a, b, c3)
    if op == 25:
        return math.floor(safe_divide(a, b)) * b
    if op == 26:
        return math.sin(a)
    if op == 27:
        return math.cos(a)
    return math.tan(a)


@kernel
def hit_colors(kind, index, u, v, triangles, colors, triangle_kind, out):
    """The mesh colour attribute at each hit: barycentric over the triangle's corners;
    zero on spheres and planes."""
    for i in range(len(kind)):
        if kind[i] != triangle_kind:
            out[i, 0] = out[i, 1] = out[i, 2] = 0.0
            continue
        t = index[i]
        w0, w1, w2 = 1.0 - u[i] - v[i], u[i], v[i]
        for k in range(3):
            out[i, k] = (w0 * colors[triangles[t, 0], k] + w1 * colors[triangles[t, 1], k]
                         + w2 * colors[triangles[t, 2], k])
