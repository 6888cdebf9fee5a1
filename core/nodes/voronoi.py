"""The Voronoi Texture as Cycles' svm/voronoi.h computes it (Blender 4.1+, with the
fractal octaves), vectorised over hits, in 2D and 3D: features F1, F2, Smooth F1 and
Distance to Edge; metrics Euclidean, Manhattan, Chebychev and Minkowski. 1D, 4D and
N-Sphere Radius are not mapped (the add-on names them). Vectors are (N, 3) rows."""
from __future__ import annotations

import numpy as np

from .hashing import hash_floats

FEATURES = ("F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE")
METRICS = ("EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI")
OUTPUTS = ("Distance", "Color", "Position", "W")
MAX_DETAIL = 15.0
FAR = 8.0            # Cycles' starting "no point yet" distance


def cell_point(cell, dims: int):
    """hash_float2_to_float2 / hash_float3_to_float3 of a cell's corner: its point."""
    x, y = cell[:, 0], cell[:, 1]
    if dims == 2:
        return np.column_stack([hash_floats(x, y), hash_floats(x, y, np.ones_like(x)),
                                np.zeros_like(x)])
    z = cell[:, 2]
    return np.column_stack([hash_floats(x, y, z), hash_floats(x, y, z, np.ones_like(x)),
                            hash_floats(x, y, z, np.full_like(x, 2.0))])


def cell_color(cell, dims: int):
    """hash_float2_to_float3 / hash_float3_to_float3: the cell's colour."""
    x, y = cell[:, 0], cell[:, 1]
    if dims == 3:
        return cell_point(cell, 3)
    return np.column_stack([hash_floats(x, y)] + [hash_floats(x, y, np.full_like(x, s))
                                                  for s in (1.0, 2.0)])


def distance(d, metric: int, exponent):
    """voronoi_distance of a difference d (rows; unused components are zero)."""
    name = METRICS[metric]
    if name == "EUCLIDEAN":
        return np.sqrt((d * d).sum(axis=1))
    if name == "MANHATTAN":
        return np.abs(d).sum(axis=1)
    if name == "CHEBYCHEV":
        return np.abs(d).max(axis=1)
    with np.errstate(all="ignore"):
        return (np.abs(d) ** exponent[:, None]).sum(axis=1) ** (1.0 / exponent)


def offsets(dims: int, reach: int):
    """Cells around the hit's, in Cycles' loop order (x fastest, then y, then z)."""
    r = range(-reach, reach + 1)
    if dims == 2:
        return [np.array([i, j, 0.0]) for j in r for i in r]
    return [np.array([i, j, k], dtype=float) for k in r for j in r for i in r]


def _split(coord, dims):
    cell = np.floor(coord)
    if dims == 2:
        cell[:, 2] = 0.0
    return cell, coord - cell


def _measure(d, dims, metric, exponent):
    return distance(d[:, :dims], metric, exponent)


def f1_f2(coord, dims, second: bool, randomness, metric, exponent):
    """voronoi_f1 / voronoi_f2: the nearest (or second nearest) point's distance, its
    cell's colour and its position."""
    cell, local = _split(coord, dims)
    n = len(coord)
    best = [np.full(n, FAR), np.full(n, FAR)]
    offset = [np.zeros((n, 3)), np.zeros((n, 3))]
    point = [np.zeros((n, 3)), np.zeros((n, 3))]
    for o in offsets(dims, 1):
        p = o + cell_point(cell + o, dims) * randomness[:, None]
        dist = _measure(p - local, dims, metric, exponent)
        first = dist < best[0]
        runner = ~first & (dist < best[1])
        if second:
            for slot in (best, offset, point):
                shift = first[:, None] if slot[1].ndim == 2 else first
                slot[1] = np.where(shift, slot[0], slot[1])
        best[0] = np.where(first, dist, best[0])
        offset[0] = np.where(first[:, None], o, offset[0])
        point[0] = np.where(first[:, None], p, point[0])
        if second:
            best[1] = np.where(runner, dist, best[1])
            offset[1] = np.where(runner[:, None], o, offset[1])
            point[1] = np.where(runner[:, None], p, point[1])
    k = 1 if second else 0
    return best[k], cell_color(cell + offset[k], dims), point[k] + cell


def _smoothstep01(x):
    t = np.clip(x, 0.0, 1.0)
    return np.where(x < 0.0, 0.0, np.where(x >= 1.0, 1.0, t * t * (3.0 - 2.0 * t)))


def smooth_f1(coord, dims, smoothness, randomness, metric, exponent):
    """voronoi_smooth_f1: F1 blended smoothly over the 5×5(×5) nearest cells."""
    cell, local = _split(coord, dims)
    n = len(coord)
    dist_s, color_s, pos_s = np.full(n, FAR), np.zeros((n, 3)), np.zeros((n, 3))
    for o in offsets(dims, 2):
        p = o + cell_point(cell + o, dims) * randomness[:, None]
        dist = _measure(p - local, dims, metric, exponent)
        with np.errstate(all="ignore"):
            h = _smoothstep01(0.5 + 0.5 * (dist_s - dist) / smoothness)
        correction = smoothness * h * (1.0 - h)
        dist_s = dist_s + (dist - dist_s) * h - correction
        correction = (correction / (1.0 + 3.0 * smoothness))[:, None]
        h = h[:, None]
        color_s = color_s + (cell_color(cell + o, dims) - color_s) * h - correction
        pos_s = pos_s + (p - pos_s) * h - correction
    if dims == 2:
        pos_s[:, 2] = 0.0
    return dist_s, color_s, cell + pos_s


def distance_to_edge(coord, dims, randomness):
    """voronoi_distance_to_edge: to the nearest bisector of the closest point and another."""
    cell, local = _split(coord, dims)
    n = len(coord)
    vectors = [o + cell_point(cell + o, dims) * randomness[:, None] - local
               for o in offsets(dims, 1)]
    best, closest = np.full(n, FAR), np.zeros((n, 3))
    for v in vectors:
        d = (v * v).sum(axis=1)
        nearer = d < best
        best = np.where(nearer, d, best)
        closest = np.where(nearer[:, None], v, closest)
    edge = np.full(n, FAR)
    for v in vectors:
        perp = v - closest
        length2 = (perp * perp).sum(axis=1)
        apart = length2 > 0.0001
        with np.errstate(all="ignore"):
            along = ((closest + v) * 0.5 * perp).sum(axis=1) / np.sqrt(length2)
        edge = np.where(apart, np.minimum(edge, along), edge)
    return edge


def max_distance(dims, feature, metric, exponent, randomness):
    """What normalize divides by: the distance to (r, r, r), r = 0.5 + randomness / 2."""
    r = 0.5 + 0.5 * randomness
    corner = np.repeat(r[:, None], 3, axis=1)
    if dims == 2:
        corner[:, 2] = 0.0
    return _measure(corner, dims, metric, exponent) * (2.0 if FEATURES[feature] == "F2" else 1.0)


def _mix(a, b, t):
    return a + (b - a) * t


def fractal_features(coord, dims, feature, metric, normalize, scale, detail, roughness,
                     lacunarity, smoothness, exponent, randomness):
    """fractal_voronoi_x_fx: octaves of F1 / F2 / Smooth F1, summed by roughness."""
    n = len(coord)
    zero = (detail == 0.0) | (roughness == 0.0) | (lacunarity == 0.0)
    amp, max_amp, octave_scale = np.ones(n), np.zeros(n), np.ones(n)
    dist, color, pos = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3))
    remainder = detail - np.floor(detail)
    for i in range(int(np.ceil(detail.max())) + 1 if n else 0):
        c = coord * octave_scale[:, None]
        if FEATURES[feature] == "SMOOTH_F1":
            d, col, p = smooth_f1(c, dims, smoothness, randomness, metric, exponent)
        else:
            d, col, p = f1_f2(c, dims, FEATURES[feature] == "F2", randomness, metric, exponent)
        p = p / octave_scale[:, None]
        if i == 0:
            first = (d, col, p * octave_scale[:, None])
        full = (i <= detail) & ~zero
        part = (i > detail) & (i <= np.ceil(detail)) & (remainder != 0.0) & ~zero
        t = np.where(full, 1.0, np.where(part, remainder, 0.0))
        max_amp = _mix(max_amp, max_amp + amp, t)
        dist = _mix(dist, dist + d * amp, t)
        color = _mix(color, color + col * amp[:, None], t[:, None])
        pos = _mix(pos, _mix(pos, p, amp[:, None]), t[:, None])
        octave_scale = np.where(full, octave_scale * lacunarity, octave_scale)
        amp = np.where(full, amp * roughness, amp)
    if n:
        dist, color, pos = (np.where(zero, first[0], dist),
                            np.where(zero[:, None], first[1], color),
                            np.where(zero[:, None], first[2], pos))
        max_amp = np.where(zero, 1.0, max_amp)
    if normalize:
        with np.errstate(all="ignore"):
            dist = dist / (max_amp * max_distance(dims, feature, metric, exponent, randomness))
            color = color / max_amp[:, None]
    with np.errstate(all="ignore"):
        pos = np.where(scale[:, None] != 0.0, pos / scale[:, None], 0.0)
    return dist, color, pos


def fractal_edge(coord, dims, normalize, detail, roughness, lacunarity, randomness):
    """fractal_voronoi_distance_to_edge: the smallest edge distance over the octaves."""
    n = len(coord)
    zero = (detail == 0.0) | (roughness == 0.0) | (lacunarity == 0.0)
    reach = 0.5 + 0.5 * randomness
    amp, max_amp, octave_scale, dist = np.ones(n), reach.copy(), np.ones(n), np.full(n, FAR)
    remainder = detail - np.floor(detail)
    first = None
    for i in range(int(np.ceil(detail.max())) + 1 if n else 0):
        d = distance_to_edge(coord * octave_scale[:, None], dims, randomness)
        first = d if first is None else first
        full = (i <= detail) & ~zero
        part = (i > detail) & (i <= np.ceil(detail)) & (remainder != 0.0) & ~zero
        lerp_amp = _mix(max_amp, reach / octave_scale, amp)
        lerp_dist = _mix(dist, np.minimum(dist, d / octave_scale), amp)
        max_amp = np.where(full, lerp_amp, np.where(part, _mix(max_amp, lerp_amp, remainder),
                                                     max_amp))
        dist = np.where(full, lerp_dist,
                        np.where(part, _mix(dist, np.minimum(dist, lerp_dist), remainder), dist))
        octave_scale = np.where(full, octave_scale * lacunarity, octave_scale)
        amp = np.where(full, amp * roughness, amp)
    if first is not None:
        dist = np.where(zero, first, dist)
    if normalize:
        with np.errstate(all="ignore"):
            dist = dist / max_amp
    return dist


def voronoi_texture(dims, feature, metric, normalize, output, vector, scale, detail,
                    roughness, lacunarity, smoothness, exponent, randomness):
    """svm_node_tex_voronoi for one output (index in OUTPUTS): (N, 3) rows."""
    detail = np.clip(detail, 0.0, MAX_DETAIL)
    roughness = np.clip(roughness, 0.0, 1.0)
    randomness = np.clip(randomness, 0.0, 1.0)
    smoothness = np.clip(smoothness / 2.0, 0.0, 0.5)
    coord = vector * scale[:, None]
    if dims == 2:
        coord = coord.copy()
        coord[:, 2] = 0.0
    n = len(coord)
    if FEATURES[feature] == "DISTANCE_TO_EDGE":
        dist = fractal_edge(coord, dims, normalize, detail, roughness, lacunarity, randomness)
        color = pos = np.zeros((n, 3))
    else:
        dist, color, pos = fractal_features(coord, dims, feature, metric, normalize, scale,
                                            detail, roughness, lacunarity, smoothness,
                                            exponent, randomness)
    name = OUTPUTS[output]
    if name == "Distance":
        return np.repeat(dist[:, None], 3, axis=1)
    if name == "Color":
        return color
    if name == "Position":
        return pos
    return np.zeros((n, 3))       # W: the fourth coordinate, zero below 4D
