"""Scalar shader-node operations for the compiled interpreter (core/kernels/nodes.py);
the same formulas as the NumPy reference in core/nodes/ (Cycles' svm/*.h)."""
import math

import numpy as np

from . import kernel

FLT_EPSILON = 1.1920929e-07
# Math op numbers: the index in core/nodes/codes.MATH_OPS.
(ADD, SUBTRACT, MULTIPLY, DIVIDE, MULTIPLY_ADD, POWER, LOGARITHM, SQRT, INVERSE_SQRT,
 ABSOLUTE, EXPONENT, MINIMUM, MAXIMUM, LESS_THAN, GREATER_THAN, SIGN, COMPARE, SMOOTH_MIN,
 SMOOTH_MAX, ROUND, FLOOR, CEIL, TRUNC, FRACT, MODULO, FLOORED_MODULO, WRAP, SNAP, PINGPONG,
 SINE, COSINE, TANGENT, ARCSINE, ARCCOSINE, ARCTANGENT, ARCTAN2, SINH, COSH, TANH, RADIANS,
 DEGREES) = range(41)


@kernel
def safe_divide(a, b):
    return a / b if b != 0.0 else 0.0


@kernel
def safe_pow(a, b):
    if a < 0.0 and b != math.floor(b):
        return 0.0
    if a == 0.0 and b < 0.0:
        return math.inf
    return a ** b


@kernel
def wrap(value, high, low):
    span = high - low
    return value - span * math.floor(safe_divide(value - low, span)) if span != 0.0 else low


@kernel
def smooth_min(a, b, k):
    if k == 0.0:
        return min(a, b)
    h = max(k - abs(a - b), 0.0) / k
    return min(a, b) - h * h * h * k / 6.0


@kernel
def sign(a):
    return 1.0 if a > 0.0 else (-1.0 if a < 0.0 else 0.0)


@kernel
def fmod(a, b):
    return np.fmod(a, b) if b != 0.0 else 0.0


@kernel
def math_op(op, a, b, c):
    """Math node: one operation of codes.MATH_OPS."""
    if op == ADD:
        return a + b
    if op == SUBTRACT:
        return a - b
    if op == MULTIPLY:
        return a * b
    if op == DIVIDE:
        return safe_divide(a, b)
    if op == MULTIPLY_ADD:
        return a * b + c
    if op == POWER:
        return safe_pow(a, b)
    if op == LOGARITHM:
        return safe_divide(math.log(a), math.log(b)) if a > 0.0 and b > 0.0 else 0.0
    if op == SQRT:
        return math.sqrt(max(a, 0.0))
    if op == INVERSE_SQRT:
        return 1.0 / math.sqrt(a) if a > 0.0 else 0.0
    if op == ABSOLUTE:
        return abs(a)
    if op == EXPONENT:
        return math.exp(min(a, 700.0))
    if op == MINIMUM:
        return min(a, b)
    if op == MAXIMUM:
        return max(a, b)
    if op == LESS_THAN:
        return 1.0 if a < b else 0.0
    if op == GREATER_THAN:
        return 1.0 if a > b else 0.0
    if op == SIGN:
        return sign(a)
    if op == COMPARE:
        return 1.0 if a == b or abs(a - b) <= max(c, FLT_EPSILON) else 0.0
    if op == SMOOTH_MIN:
        return smooth_min(a, b, c)
    if op == SMOOTH_MAX:
        return -smooth_min(-a, -b, c)
    if op == ROUND:
        return math.floor(a + 0.5)
    if op == FLOOR:
        return math.floor(a)
    if op == CEIL:
        return math.ceil(a)
    if op == TRUNC:
        return float(math.trunc(a))
    if op == FRACT:
        return a - math.floor(a)
    if op == MODULO:
        return fmod(a, b)
    if op == FLOORED_MODULO:
        return a - math.floor(safe_divide(a, b)) * b if b != 0.0 else 0.0
    if op == WRAP:
        return wrap(a, b, c)
    if op == SNAP:
        return math.floor(safe_divide(a, b)) * b
    if op == PINGPONG:
        if b == 0.0:
            return 0.0
        x = safe_divide(a - b, b * 2.0)
        return abs((x - math.floor(x)) * b * 2.0 - b)
    return _trig(op, a, b)


@kernel
def _trig(op, a, b):
    if op == SINE:
        return math.sin(a)
    if op == COSINE:
        return math.cos(a)
    if op == TANGENT:
        return math.tan(a)
    if op == ARCSINE:
        return math.asin(min(max(a, -1.0), 1.0))
    if op == ARCCOSINE:
        return math.acos(min(max(a, -1.0), 1.0))
    if op == ARCTANGENT:
        return math.atan(a)
    if op == ARCTAN2:
        return math.atan2(a, b)
    if op == SINH:
        return math.sinh(min(max(a, -700.0), 700.0))
    if op == COSH:
        return math.cosh(min(max(a, -700.0), 700.0))
    if op == TANH:
        return math.tanh(a)
    if op == RADIANS:
        return a * (math.pi / 180.0)
    if op == DEGREES:
        return a * (180.0 / math.pi)
    return 0.0


# -- colour ------------------------------------------------------------------------------
@kernel
def rgb_to_hsv(r, g, b):
    cmax = max(r, max(g, b))
    delta = cmax - min(r, min(g, b))
    s = delta / cmax if cmax != 0.0 else 0.0
    if s == 0.0:
        return 0.0, 0.0, cmax
    cr, cg, cb = (cmax - r) / delta, (cmax - g) / delta, (cmax - b) / delta
    if r == cmax:
        h = cb - cg
    elif g == cmax:
        h = 2.0 + cr - cb
    else:
        h = 4.0 + cg - cr
    h /= 6.0
    return (h + 1.0 if h < 0.0 else h), s, cmax


@kernel
def hsv_to_rgb(h, s, v):
    if s == 0.0:
        return v, v, v
    h = (0.0 if h == 1.0 else h) * 6.0
    i = math.floor(h)
    f = h - i
    p, q, t = v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f))
    if i == 0.0:
        return v, t, p
    if i == 1.0:
        return q, v, p
    if i == 2.0:
        return p, v, t
    if i == 3.0:
        return p, q, v
    if i == 4.0:
        return t, p, v
    return v, p, q


@kernel
def blend_channel(mode, t, a, b):
    """The per-channel blend modes (codes.BLEND_MODES 0–12, 17, 18)."""
    tm = 1.0 - t
    if mode == 0:
        return a * tm + b * t
    if mode == 1:
        return a + t * b
    if mode == 2:
        return a * (tm + t * b)
    if mode == 3:
        return 1.0 - (tm + t * (1.0 - b)) * (1.0 - a)
    if mode == 4:
        return a * (tm + 2.0 * t * b) if a < 0.5 else 1.0 - (tm + 2.0 * t * (1.0 - b)) * (1.0 - a)
    if mode == 5:
        return a - t * b
    if mode == 6:
        return tm * a + t * a / b if b != 0.0 else a
    if mode == 7:
        return a * tm + abs(a - b) * t
    if mode == 8:
        return max(a * tm + (a + b - 2.0 * a * b) * t, 0.0)
    if mode == 9:
        return a * tm + min(a, b) * t
    if mode == 10:
        return a * tm + max(a, b) * t
    if mode == 11:
        if a == 0.0:
            return a
        tmp = 1.0 - t * b
        return 1.0 if tmp <= 0.0 else min(a / tmp, 1.0)
    if mode == 12:
        tmp = tm + t * b
        return 0.0 if tmp <= 0.0 else min(max(1.0 - (1.0 - a) / tmp, 0.0), 1.0)
    if mode == 17:
        return tm * a + t * ((1.0 - a) * b * a + a * (1.0 - (1.0 - b) * (1.0 - a)))
    return a + t * (2.0 * b - 1.0)


@kernel
def blend_hsv(mode, t, a, b, out):
    """HUE, SATURATION, VALUE and COLOR (modes 13–16), into out[0:3]."""
    h1, s1, v1 = rgb_to_hsv(a[0], a[1], a[2])
    h2, s2, v2 = rgb_to_hsv(b[0], b[1], b[2])
    for k in range(3):
        out[k] = a[k]
    if mode == 13 or mode == 16:
        if s2 == 0.0:
            return
        x, y, z = hsv_to_rgb(h2, s2 if mode == 16 else s1, v1)
        out[0], out[1], out[2] = a[0] * (1 - t) + x * t, a[1] * (1 - t) + y * t, a[2] * (1 - t) + z * t
    elif mode == 14:
        if s1 == 0.0:
            return
        out[0], out[1], out[2] = hsv_to_rgb(h1, (1.0 - t) * s1 + t * s2, v1)
    else:
        out[0], out[1], out[2] = hsv_to_rgb(h1, s1, (1.0 - t) * v1 + t * v2)


@kernel
def smoothstep(e0, e1, x):
    if x < e0:
        return 0.0
    if x >= e1:
        return 1.0
    t = min(max(safe_divide(x - e0, e1 - e0), 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


@kernel
def smootherstep(e0, e1, x):
    t = min(max(safe_divide(x - e0, e1 - e0), 0.0), 1.0)
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


@kernel
def map_range(kind, value, from_min, from_max, to_min, to_max, steps):
    span = from_max - from_min
    if span == 0.0:
        return 0.0
    factor = (value - from_min) / span
    if kind == 1:
        factor = safe_divide(math.floor(factor * (steps + 1.0)), steps) if steps > 0.0 else 0.0
    elif kind == 2:
        factor = (1.0 - smoothstep(from_max, from_min, value) if from_min > from_max
                  else smoothstep(from_min, from_max, value))
    elif kind == 3:
        factor = (1.0 - smootherstep(from_max, from_min, value) if from_min > from_max
                  else smootherstep(from_min, from_max, value))
    return to_min + factor * (to_max - to_min)


@kernel
def lookup_1d(consts, k, ch, f, flags):
    """codes.TABLE: one column of a baked (256, 3) table at f (Cycles' ramp lookup)."""
    last = 255
    if flags & 2 and (f < 0.0 or f > 1.0):
        if f < 0.0:
            t0, t1, x = consts[k + ch], consts[k + 3 + ch], -f
        else:
            t0, t1, x = consts[k + last * 3 + ch], consts[k + (last - 1) * 3 + ch], f - 1.0
        return t0 + (t0 - t1) * x * last
    if math.isnan(f):
        f = 0.0
    scaled = min(max(f, 0.0), 1.0) * last
    i = min(max(np.int64(scaled), 0), last)
    result = consts[k + i * 3 + ch]
    if flags & 1:
        result += (scaled - i) * (consts[k + min(i + 1, last) * 3 + ch] - result)
    return result
