"""Mix Color blend modes as Cycles' svm/color_util.h computes them, over (N, 3) rows;
`t` is the (N, 1) factor, already clamped where the node asks for it."""
from __future__ import annotations

import numpy as np

from .colour import hsv_to_rgb, rgb_to_hsv


def lerp(a, b, t):
    return a * (1.0 - t) + b * t


def _overlay(t, a, b):
    tm = 1.0 - t
    return np.where(a < 0.5, a * (tm + 2.0 * t * b), 1.0 - (tm + 2.0 * t * (1.0 - b)) * (1.0 - a))


def _divide(t, a, b):
    ok = b != 0.0
    return np.where(ok, (1.0 - t) * a + t * a / np.where(ok, b, 1.0), a)


def _dodge(t, a, b):
    tmp = 1.0 - t * b
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(tmp > 0.0, np.minimum(a / np.where(tmp > 0.0, tmp, 1.0), 1.0), 1.0)
    return np.where(a != 0.0, ratio, a)


def _burn(t, a, b):
    tmp = (1.0 - t) + t * b
    with np.errstate(divide="ignore", invalid="ignore"):
        value = np.clip(1.0 - (1.0 - a) / np.where(tmp > 0.0, tmp, 1.0), 0.0, 1.0)
    return np.where(tmp <= 0.0, 0.0, value)


def _hsv_blend(t, a, b, take, needs_saturation_of):
    """Replace the HSV components `take` of a by b's; only where the named side is
    saturated (Cycles leaves grey inputs alone)."""
    ha, hb = rgb_to_hsv(a), rgb_to_hsv(b)
    mixed = ha.copy()
    for k in take:
        mixed[:, k] = hb[:, k]
    grey = (hb if needs_saturation_of == "b" else ha)[:, 1] == 0.0
    return np.where(grey[:, None], a, lerp(a, hsv_to_rgb(mixed), t))


def _saturation(t, a, b):
    ha, hb = rgb_to_hsv(a), rgb_to_hsv(b)
    mixed = ha.copy()
    mixed[:, 1] = (1.0 - t[:, 0]) * ha[:, 1] + t[:, 0] * hb[:, 1]
    return np.where((ha[:, 1] == 0.0)[:, None], a, hsv_to_rgb(mixed))


def _value(t, a, b):
    ha, hb = rgb_to_hsv(a), rgb_to_hsv(b)
    ha[:, 2] = (1.0 - t[:, 0]) * ha[:, 2] + t[:, 0] * hb[:, 2]
    return hsv_to_rgb(ha)


def _soft_light(t, a, b):
    screen = 1.0 - (1.0 - b) * (1.0 - a)
    return (1.0 - t) * a + t * ((1.0 - a) * b * a + a * screen)


BLEND = {
    "MIX": lambda t, a, b: lerp(a, b, t),
    "ADD": lambda t, a, b: a + t * b,
    "MULTIPLY": lambda t, a, b: a * ((1.0 - t) + t * b),
    "SCREEN": lambda t, a, b: 1.0 - ((1.0 - t) + t * (1.0 - b)) * (1.0 - a),
    "OVERLAY": _overlay,
    "SUBTRACT": lambda t, a, b: a - t * b,
    "DIVIDE": _divide,
    "DIFFERENCE": lambda t, a, b: lerp(a, np.abs(a - b), t),
    "EXCLUSION": lambda t, a, b: np.maximum(lerp(a, a + b - 2.0 * a * b, t), 0.0),
    "DARKEN": lambda t, a, b: lerp(a, np.minimum(a, b), t),
    "LIGHTEN": lambda t, a, b: lerp(a, np.maximum(a, b), t),
    "DODGE": _dodge,
    "BURN": _burn,
    "HUE": lambda t, a, b: _hsv_blend(t, a, b, (0,), "b"),
    "SATURATION": _saturation,
    "VALUE": _value,
    "COLOR": lambda t, a, b: _hsv_blend(t, a, b, (0, 1), "b"),
    "SOFT_LIGHT": _soft_light,
    "LINEAR_LIGHT": lambda t, a, b: a + t * (2.0 * b - 1.0),
}
