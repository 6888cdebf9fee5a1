"""Math and Vector Math node operations, vectorised: Cycles' svm/math_util.h, float64."""
from __future__ import annotations

import numpy as np

FLT_EPSILON = 1.1920929e-07


def safe_divide(a, b):
    return np.where(b != 0.0, a / np.where(b != 0.0, b, 1.0), 0.0)


def safe_pow(a, b):
    bad = (a < 0.0) & (b != np.floor(b))
    with np.errstate(all="ignore"):
        return np.where(bad, 0.0, np.power(np.where(bad, 1.0, a), b))


def safe_log(a, b):
    ok = (a > 0.0) & (b > 0.0)
    with np.errstate(all="ignore"):
        return np.where(ok, safe_divide(np.log(np.where(ok, a, 1.0)),
                                        np.log(np.where(ok, b, 2.0))), 0.0)


def safe_modulo(a, b):
    return np.where(b != 0.0, np.fmod(a, np.where(b != 0.0, b, 1.0)), 0.0)


def floored_modulo(a, b):
    return np.where(b != 0.0, a - np.floor(safe_divide(a, b)) * b, 0.0)


def wrap(value, high, low):
    span = high - low
    return np.where(span != 0.0, value - span * np.floor(safe_divide(value - low, span)), low)


def pingpong(a, b):
    frac = lambda x: x - np.floor(x)
    return np.where(b != 0.0, np.abs(frac(safe_divide(a - b, b * 2.0)) * b * 2.0 - b), 0.0)


def smooth_min(a, b, k):
    h = np.maximum(k - np.abs(a - b), 0.0) / np.where(k != 0.0, k, 1.0)
    return np.where(k != 0.0, np.minimum(a, b) - h * h * h * k / 6.0, np.minimum(a, b))


def inverse_sqrt(a):
    return np.where(a > 0.0, 1.0 / np.sqrt(np.where(a > 0.0, a, 1.0)), 0.0)


def _compare(a, b, c):
    return ((a == b) | (np.abs(a - b) <= np.maximum(c, FLT_EPSILON))).astype(np.float64)


MATH = {
    "ADD": lambda a, b, c: a + b,
    "SUBTRACT": lambda a, b, c: a - b,
    "MULTIPLY": lambda a, b, c: a * b,
    "DIVIDE": lambda a, b, c: safe_divide(a, b),
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "POWER": lambda a, b, c: safe_pow(a, b),
    "LOGARITHM": lambda a, b, c: safe_log(a, b),
    "SQRT": lambda a, b, c: np.sqrt(np.maximum(a, 0.0)),
    "INVERSE_SQRT": lambda a, b, c: inverse_sqrt(a),
    "ABSOLUTE": lambda a, b, c: np.abs(a),
    "EXPONENT": lambda a, b, c: np.exp(np.minimum(a, 700.0)),
    "MINIMUM": lambda a, b, c: np.minimum(a, b),
    "MAXIMUM": lambda a, b, c: np.maximum(a, b),
    "LESS_THAN": lambda a, b, c: (a < b).astype(np.float64),
    "GREATER_THAN": lambda a, b, c: (a > b).astype(np.float64),
    "SIGN": lambda a, b, c: np.sign(a),
    "COMPARE": _compare,
    "SMOOTH_MIN": smooth_min,
    "SMOOTH_MAX": lambda a, b, c: -smooth_min(-a, -b, c),
    "ROUND": lambda a, b, c: np.floor(a + 0.5),
    "FLOOR": lambda a, b, c: np.floor(a),
    "CEIL": lambda a, b, c: np.ceil(a),
    "TRUNC": lambda a, b, c: np.trunc(a),
    "FRACT": lambda a, b, c: a - np.floor(a),
    "MODULO": lambda a, b, c: safe_modulo(a, b),
    "FLOORED_MODULO": lambda a, b, c: floored_modulo(a, b),
    "WRAP": wrap,
    "SNAP": lambda a, b, c: np.floor(safe_divide(a, b)) * b,
    "PINGPONG": lambda a, b, c: pingpong(a, b),
    "SINE": lambda a, b, c: np.sin(a),
    "COSINE": lambda a, b, c: np.cos(a),
    "TANGENT": lambda a, b, c: np.tan(a),
    "ARCSINE": lambda a, b, c: np.arcsin(np.clip(a, -1.0, 1.0)),
    "ARCCOSINE": lambda a, b, c: np.arccos(np.clip(a, -1.0, 1.0)),
    "ARCTANGENT": lambda a, b, c: np.arctan(a),
    "ARCTAN2": lambda a, b, c: np.arctan2(a, b),
    "SINH": lambda a, b, c: np.sinh(np.clip(a, -700.0, 700.0)),
    "COSH": lambda a, b, c: np.cosh(np.clip(a, -700.0, 700.0)),
    "TANH": lambda a, b, c: np.tanh(a),
    "RADIANS": lambda a, b, c: a * (np.pi / 180.0),
    "DEGREES": lambda a, b, c: a * (180.0 / np.pi),
}


def _dot(a, b):
    return np.sum(a * b, axis=1, keepdims=True)


def safe_normalize(a):
    length = np.sqrt(_dot(a, a))
    return np.where(length > 0.0, a / np.where(length > 0.0, length, 1.0), 0.0)


def _project(a, b):
    return safe_divide(_dot(a, b), _dot(b, b)) * b


def _reflect(a, b):
    n = safe_normalize(b)
    return a - 2.0 * _dot(n, a) * n


def _refract(a, b, ior):
    n = safe_normalize(b)
    d = _dot(n, a)
    k = 1.0 - ior * ior * (1.0 - d * d)
    return np.where(k < 0.0, 0.0, ior * a - (ior * d + np.sqrt(np.maximum(k, 0.0))) * n)


def _broadcast(x):
    return np.repeat(x, 3, axis=1)


VMATH = {
    "ADD": lambda a, b, c, s: a + b,
    "SUBTRACT": lambda a, b, c, s: a - b,
    "MULTIPLY": lambda a, b, c, s: a * b,
    "DIVIDE": lambda a, b, c, s: safe_divide(a, b),
    "MULTIPLY_ADD": lambda a, b, c, s: a * b + c,
    "CROSS_PRODUCT": lambda a, b, c, s: np.cross(a, b),
    "PROJECT": lambda a, b, c, s: _project(a, b),
    "REFLECT": lambda a, b, c, s: _reflect(a, b),
    "REFRACT": lambda a, b, c, s: _refract(a, b, s),
    "FACEFORWARD": lambda a, b, c, s: np.where(_dot(c, b) < 0.0, a, -a),
    "DOT_PRODUCT": lambda a, b, c, s: _broadcast(_dot(a, b)),
    "DISTANCE": lambda a, b, c, s: _broadcast(np.sqrt(_dot(a - b, a - b))),
    "LENGTH": lambda a, b, c, s: _broadcast(np.sqrt(_dot(a, a))),
    "SCALE": lambda a, b, c, s: a * s,
    "NORMALIZE": lambda a, b, c, s: safe_normalize(a),
    "ABSOLUTE": lambda a, b, c, s: np.abs(a),
    "POWER": lambda a, b, c, s: safe_pow(a, b),
    "SIGN": lambda a, b, c, s: np.sign(a),
    "MINIMUM": lambda a, b, c, s: np.minimum(a, b),
    "MAXIMUM": lambda a, b, c, s: np.maximum(a, b),
    "FLOOR": lambda a, b, c, s: np.floor(a),
    "CEIL": lambda a, b, c, s: np.ceil(a),
    "FRACTION": lambda a, b, c, s: a - np.floor(a),
    "MODULO": lambda a, b, c, s: safe_modulo(a, b),
    "WRAP": lambda a, b, c, s: wrap(a, b, c),
    "SNAP": lambda a, b, c, s: np.floor(safe_divide(a, b)) * b,
    "SINE": lambda a, b, c, s: np.sin(a),
    "COSINE": lambda a, b, c, s: np.cos(a),
    "TANGENT": lambda a, b, c, s: np.tan(a),
}
