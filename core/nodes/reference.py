"""The NumPy reference interpreter of shader programs: one op over all hits at a time,
in float64 (core/kernels/nodes.py is the compiled one, hit by hit)."""
from __future__ import annotations

import numpy as np

from . import codes as c
from .blend import BLEND, lerp
from .colour import hsv_to_rgb, rgb_to_hsv
from .math_ops import MATH, VMATH, safe_divide, safe_normalize
from .noise import noise_texture
from .patterns import brick, gradient, magic, wave, white_noise
from .voronoi import voronoi_texture

MATH_FN = [MATH[name] for name in c.MATH_OPS]
VMATH_FN = [VMATH[name] for name in c.VMATH_OPS]
BLEND_FN = [BLEND[name] for name in c.BLEND_MODES]


def broadcast(x: np.ndarray) -> np.ndarray:
    """A float per hit (N,) as the (N, 3) rows every register holds."""
    return np.repeat(x[:, None], 3, axis=1)


def hit_inputs(uv, position, normal, values) -> tuple:
    """What each INPUT sub-code reads, (N, 3) each: uv, position, normal, then the columns
    of the per-hit values array (codes.HIT_COLUMNS: the mesh colour, the object's values)."""
    n = len(uv)
    full = np.zeros((n, c.HIT_WIDTH))
    if values is not None:
        full[:, :values.shape[1]] = values
    columns = [None] * (max(c.HIT_COLUMNS) + 1)
    for sub, (first, width) in c.HIT_COLUMNS.items():
        part = full[:, first:first + width]
        columns[sub] = part if width == 3 else np.repeat(part, 3, axis=1)
    columns[c.IN_UV] = np.column_stack([uv[:, :2], np.zeros(n)])
    columns[c.IN_POSITION], columns[c.IN_NORMAL] = position, normal
    return tuple(columns)


def run(program, uv: np.ndarray, position: np.ndarray, normal: np.ndarray,
        attribute: np.ndarray | None = None) -> np.ndarray:
    """The program's output (N, 3) at N hits; `attribute` is the per-hit values array
    there (codes.HIT_COLUMNS; the mesh colour alone, (N, 3), as before, is fine)."""
    n = len(uv)
    inputs = hit_inputs(uv, position, normal, attribute)
    regs = [None] * program.registers
    for row in program.code:
        regs[row[c.DST]] = apply(row, regs, program, inputs, n)
    return regs[program.output]


def apply(row, regs, program, inputs, n: int) -> np.ndarray:
    op, sub, k = int(row[c.OP]), int(row[c.SUB]), int(row[c.K])
    a, b, cc, d, e, f = (regs[i] if i >= 0 else None for i in row[c.A:c.K])
    consts = program.consts
    if op == c.CONST:
        return np.tile(consts[k:k + 3], (n, 1))
    if op == c.INPUT:
        return np.array(inputs[sub], dtype=np.float64)
    if op == c.MATH:
        x = MATH_FN[sub](a[:, 0], b[:, 0], cc[:, 0])
        return broadcast(np.clip(x, 0.0, 1.0) if k else x)
    if op == c.VMATH:
        return VMATH_FN[sub](a, b, cc, d[:, :1])
    if op == c.MIX:
        t = a[:, :1]
        out = BLEND_FN[sub](t, b, cc)
        return np.clip(out, 0.0, 1.0) if k & c.MIX_CLAMP else out
    if op == c.LERP:
        return lerp(b, cc, a)
    if op == c.TABLE:
        return table_lookup(consts, k, sub, a)
    if op == c.HSV:
        return hue_saturation_value(a, b[:, :1], cc)
    if op == c.BRIGHT:
        return np.maximum((1.0 + cc[:, :1]) * a + (b[:, :1] - cc[:, :1] * 0.5), 0.0)
    if op == c.GAMMA:
        g = b[:, :1]
        with np.errstate(all="ignore"):
            powered = np.power(np.where(a > 0.0, a, 1.0), g)
        return np.where(g == 0.0, 1.0, np.where(a > 0.0, powered, a))
    if op == c.INVERT:
        return a[:, :1] * (1.0 - b) + (1.0 - a[:, :1]) * b
    if op == c.SEPARATE:
        source = rgb_to_hsv(a) if k else a
        return broadcast(source[:, sub])
    if op == c.COMBINE:
        joined = np.column_stack([a[:, 0], b[:, 0], cc[:, 0]])
        return hsv_to_rgb(joined) if k else joined
    if op == c.CLAMP:
        lo, hi = b[:, :1], cc[:, :1]
        if sub == 1:          # RANGE: either order
            lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
        return np.minimum(np.maximum(a, lo), hi)
    if op == c.MAP_RANGE:
        return broadcast(map_range(sub, a[:, 0], b[:, 0], cc[:, 0], d[:, 0], e[:, 0], f[:, 0]))
    if op == c.MAPPING:
        return mapping(sub, a, b, cc, d)
    if op == c.CHECKER:
        odd = checker(a * d[:, :1])
        return broadcast(odd) if sub else np.where(odd[:, None] == 1.0, b, cc)
    if op == c.IMAGE:
        return program.images[k].lookup(a[:, :2])
    if op == c.AFFINE:
        m = consts[k:k + 12].reshape(3, 4)
        return a @ m[:, :3].T + m[:, 3]
    if op == c.TO_FLOAT:
        if sub == c.COLOR_TO_FLOAT:
            return broadcast(a @ np.array(c.LUMINANCE))
        return broadcast(a.mean(axis=1))
    if op == c.NOISE:
        return noise(sub, k, a, b, cc, d)
    if op == c.WHITE_NOISE:
        return white_noise(sub, bool(k & c.NOISE_COLOR), a, b[:, 0])
    if op == c.GRADIENT:
        return gradient(sub, a)
    if op == c.WAVE:
        step = c.WAVE_STEP
        return wave(sub // (step * step), (sub // step) % step, sub % step, a, b[:, 0],
                    b[:, 1], b[:, 2], cc[:, 0], cc[:, 1], cc[:, 2])
    if op == c.MAGIC:
        return magic(sub, bool(k & c.MAGIC_FAC), a, b[:, 0], b[:, 1])
    if op == c.BRICK:
        return brick(bool(sub), consts[k:k + 4], a, b, cc, d, e[:, 0], e[:, 1], e[:, 2],
                     f[:, 0], f[:, 1], f[:, 2])
    if op == c.VORONOI:
        return voronoi(sub, k, a, b, cc, d)
    raise ValueError(f"shader program: unknown op code {op}")


def voronoi(sub, k, vector, b, cc, d):
    step = c.VORONOI_STEP
    return voronoi_texture(sub % step, (sub // step) % step, sub // (step * step),
                           bool(k & c.VORONOI_NORMALIZE), k >> 1, vector, d[:, 1], b[:, 0],
                           b[:, 1], b[:, 2], cc[:, 0], cc[:, 1], cc[:, 2], d[:, 0])


def noise(sub, flags, vector, b, cc, d):
    dims, kind = sub % c.NOISE_TYPE_STEP, sub // c.NOISE_TYPE_STEP
    return noise_texture(dims, kind, bool(flags & c.NOISE_NORMALIZE),
                         bool(flags & c.NOISE_COLOR), vector, b[:, 0], b[:, 1], b[:, 2],
                         cc[:, 0], cc[:, 1], cc[:, 2], d[:, 0], d[:, 1])


def table_lookup(consts, k: int, flags: int, x: np.ndarray) -> np.ndarray:
    """Cycles' rgb_ramp_lookup over a baked (TABLE_SIZE, 3) table, column by column: a
    ramp reads the factor (channel 0), RGB Curves read each channel's own value."""
    table = consts[k:k + c.TABLE_SIZE * 3].reshape(c.TABLE_SIZE, 3)
    per_channel = flags & c.TABLE_PER_CHANNEL
    return np.column_stack([_lookup_1d(table[:, ch], x[:, ch if per_channel else 0], flags)
                            for ch in range(3)])


def _lookup_1d(column, f, flags):
    last = len(column) - 1
    scaled = np.clip(np.nan_to_num(f), 0.0, 1.0) * last
    i = np.clip(scaled.astype(np.int64), 0, last)
    result = column[i]
    if flags & c.TABLE_INTERPOLATE:
        result = result + (scaled - i) * (column[np.minimum(i + 1, last)] - result)
    if flags & c.TABLE_EXTRAPOLATE:
        below = column[0] + (column[0] - column[1]) * (-f * last)
        above = column[last] + (column[last] - column[last - 1]) * ((f - 1.0) * last)
        result = np.where(f < 0.0, below, np.where(f > 1.0, above, result))
    return result


def hue_saturation_value(hsv_in, fac, color):
    hsv = rgb_to_hsv(color)
    hsv[:, 0] = np.mod(hsv[:, 0] + hsv_in[:, 0] + 0.5, 1.0)
    hsv[:, 1] = np.clip(hsv[:, 1] * hsv_in[:, 1], 0.0, 1.0)
    hsv[:, 2] = hsv[:, 2] * hsv_in[:, 2]
    return np.maximum(fac * hsv_to_rgb(hsv) + (1.0 - fac) * color, 0.0)


def _smoothstep(e0, e1, x):
    t = np.clip(safe_divide(x - e0, e1 - e0), 0.0, 1.0)
    return np.where(x < e0, 0.0, np.where(x >= e1, 1.0, t * t * (3.0 - 2.0 * t)))


def _smootherstep(e0, e1, x):
    t = np.clip(safe_divide(x - e0, e1 - e0), 0.0, 1.0)
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def map_range(kind, value, from_min, from_max, to_min, to_max, steps):
    span = from_max - from_min
    factor = safe_divide(value - from_min, span)
    if kind == 1:
        factor = np.where(steps > 0.0, safe_divide(np.floor(factor * (steps + 1.0)), steps), 0.0)
    elif kind in (2, 3):
        step = _smoothstep if kind == 2 else _smootherstep
        factor = np.where(from_min > from_max, 1.0 - step(from_max, from_min, value),
                          step(from_min, from_max, value))
    return np.where(span != 0.0, to_min + factor * (to_max - to_min), 0.0)


def euler_matrices(r: np.ndarray) -> np.ndarray:
    """Blender's XYZ Euler rotations Rz·Ry·Rx of (N, 3) angles, as (N, 3, 3)."""
    (cx, cy, cz), (sx, sy, sz) = np.cos(r).T, np.sin(r).T
    return np.stack([np.stack([cy * cz, sy * sx * cz - cx * sz, sy * cx * cz + sx * sz], 1),
                     np.stack([cy * sz, sy * sx * sz + cx * cz, sy * cx * sz - sx * cz], 1),
                     np.stack([-sy, cy * sx, cy * cx], 1)], axis=1)


def mapping(kind, vector, location, rotation, scale):
    rot = euler_matrices(rotation)
    turn = lambda v: np.einsum("nij,nj->ni", rot, v)
    if kind == 0:      # POINT
        return turn(vector * scale) + location
    if kind == 1:      # TEXTURE: the inverse of POINT
        return safe_divide(np.einsum("nji,nj->ni", rot, vector - location), scale)
    if kind == 2:      # VECTOR
        return turn(vector * scale)
    return safe_normalize(turn(safe_divide(vector, scale)))


def checker(p: np.ndarray) -> np.ndarray:
    """Cycles' svm_checker: 1 where the cell's parity says color1, else 0."""
    q = (p + 0.000001) * 0.999999
    xi, yi, zi = (np.abs(np.floor(q[:, k])).astype(np.int64) for k in range(3))
    return ((xi % 2 == yi % 2) == (zi % 2 == 1)).astype(np.float64)
