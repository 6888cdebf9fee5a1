"""The Voronoi Texture as Cycles' svm/voronoi.h computes it (Blender 4.1+, with the
fractal octaves), vectorised over hits, in 1D–4D: features F1, F2, Smooth F1, Distance to
Edge and N-Sphere Radius; metrics Euclidean, Manhattan, Chebychev and Minkowski.
Coordinates are (N, 4) rows (x, y, z, w), the unused ones zero: 1D reads w alone."""
from __future__ import annotations

import numpy as np

from .hashing import hash_floats

FEATURES = ("F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE", "N_SPHERE_RADIUS")
METRICS = ("EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI")
OUTPUTS = ("Distance", "Color", "Position", "W", "Radius")
MAX_DETAIL = 15.0
FAR = 8.0            # Cycles' starting "no point yet" distance
AXES = {1: (3,), 2: (0, 1), 3: (0, 1, 2), 4: (0, 1, 2, 3)}


def cell_point(cell, dims: int):
    """hash_float_to_float .. hash_float4_to_float4 of a cell's corner: its point."""
    x, y, z, w = cell.T
    one, two = np.ones_like(x), np.full_like(x, 2.0)
    zero = np.zeros_like(x)
    if dims == 1:
        return np.column_stack([zero, zero, zero, hash_floats(w)])
    if dims == 2:
        return np.column_stack([hash_floats(x, y), hash_floats(x, y, one), zero, zero])
    if dims == 3:
        return np.column_stack([hash_floats(x, y, z), hash_floats(x, y, z, one),
                                hash_floats(x, y, z, two), zero])
    return np.column_stack([hash_floats(x, y, z, w), hash_floats(w, x, y, z),
                            hash_floats(z, w, x, y), hash_floats(y, z, w, x)])


def cell_color(cell, dims: int):
    """hash_float_to_float3 .. hash_float4_to_float3: the cell's colour."""
    x, y, z, w = cell.T
    if dims == 3:
        return cell_point(cell, 3)[:, :3]
    if dims == 4:
        return np.column_stack([hash_floats(x, y, z, w), hash_floats(z, x, w, y),
                                hash_floats(w, z, y, x)])
    key = (w,) if dims == 1 else (x, y)
    return np.column_stack([hash_floats(*key)] + [hash_floats(*key, np.full_like(x, s))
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
    """Cells around the hit's, in Cycles' loop order (x fastest, then y, z, w)."""
    r = [range(-reach, reach + 1) if axis in AXES[dims] else (0,) for axis in range(4)]
    return [np.array([i, j, k, u], dtype=float)
            for u in r[3] for k in r[2] for j in r[1] for i in r[0]]


def _split(coord):
    cell = np.floor(coord)
    return cell, coord - cell


def _measure(d, dims, metric, exponent):
    if dims == 1:                      # 1D Voronoi has no metric
        return np.abs(d[:, 3])
    return distance(d[:, list(AXES[dims])], metric, exponent)


def _active(dims):
    return np.array([axis in AXES[dims] for axis in range(4)], dtype=float)


def f1_f2(coord, dims, second: bool, randomness, metric, exponent):
    """voronoi_f1 / voronoi_f2: the nearest (or second nearest) point's distance, its
    cell's colour and its position."""
    cell, local = _split(coord)
    n = len(coord)
    best = [np.full(n, FAR), np.full(n, FAR)]
    offset = [np.zeros((n, 4)), np.zeros((n, 4))]
    point = [np.zeros((n, 4)), np.zeros((n, 4))]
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
    """voronoi_smooth_f1: F1 blended smoothly over the 5 cells a side around the hit's."""
    cell, local = _split(coord)
    n = len(coord)
    active = _active(dims)
    dist_s, color_s, pos_s = np.full(n, FAR), np.zeros((n, 3)), np.zeros((n, 4))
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
        pos_s = pos_s + ((p - pos_s) * h - correction) * active
    return dist_s, color_s, cell + pos_s


def distance_to_edge(coord, dims, randomness):
    """voronoi_distance_to_edge: to the nearest bisector of the closest point and another
    (in 1D: of the hit's cell's point and its two neighbours)."""
    cell, local = _split(coord)
    n = len(coord)
    vectors = [o + cell_point(cell + o, dims) * randomness[:, None] - local
               for o in offsets(dims, 1)]
    if dims == 1:
        left, mid, right = (v[:, 3] for v in vectors)
        return np.minimum(np.abs((mid + left) / 2.0), np.abs((mid + right) / 2.0))
    best, closest = np.full(n, FAR), np.zeros((n, 4))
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


def n_sphere_radius(coord, dims, randomness):
    """voronoi_n_sphere_radius: half the distance from the nearest point to its own
    nearest neighbour (Euclidean whatever the metric)."""
    cell, local = _split(coord)
    n = len(coord)
    rand = randomness[:, None]
    best, closest, closest_offset = np.full(n, FAR), np.zeros((n, 4)), np.zeros((n, 4))
    for o in offsets(dims, 1):
        p = o + cell_point(cell + o, dims) * rand
        d = np.sqrt(((p - local) ** 2).sum(axis=1))
        nearer = d < best
        best = np.where(nearer, d, best)
        closest = np.where(nearer[:, None], p, closest)
        closest_offset = np.where(nearer[:, None], o, closest_offset)
    best, neighbour = np.full(n, FAR), np.zeros((n, 4))
    for o in offsets(dims, 1):
        if not o.any():
            continue
        at = o + closest_offset
        p = at + cell_point(cell + at, dims) * rand
        d = np.sqrt(((closest - p) ** 2).sum(axis=1))
        nearer = d < best
        best = np.where(nearer, d, best)
        neighbour = np.where(nearer[:, None], p, neighbour)
    return np.sqrt(((neighbour - closest) ** 2).sum(axis=1)) / 2.0


def max_distance(dims, feature, metric, exponent, randomness):
    """What normalize divides by: the distance to (r, r, ...), r = 0.5 + randomness / 2."""
    corner = (0.5 + 0.5 * randomness)[:, None] * _active(dims)
    return _measure(corner, dims, metric, exponent) * (2.0 if FEATURES[feature] == "F2" else 1.0)


def _mix(a, b, t):
    return a + (b - a) * t


def fractal_features(coord, dims, feature, metric, normalize, scale, detail, roughness,
                     lacunarity, smoothness, exponent, randomness):
    """fractal_voronoi_x_fx: octaves of F1 / F2 / Smooth F1, summed by roughness."""
    n = len(coord)
    zero = (detail == 0.0) | (roughness == 0.0) | (lacunarity == 0.0)
    amp, max_amp, octave_scale = np.ones(n), np.zeros(n), np.ones(n)
    dist, color, pos = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 4))
    remainder = detail - np.floor(detail)
    for i in range(int(np.ceil(detail.max())) + 1 if n else 0):
        c = coord * octave_scale[:, None]
        if FEATURES[feature] == "SMOOTH_F1":
            d, col, p = smooth_f1(c, dims, smoothness, randomness, metric, exponent)
        else:
            d, col, p = f1_f2(c, dims, FEATURES[feature] == "F2", randomness, metric,
                              exponent)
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


def voronoi_texture(dims, feature, metric, normalize, output, vector, w, scale, detail,
                    roughness, lacunarity, smoothness, exponent, randomness):
    """svm_node_tex_voronoi for one output (index in OUTPUTS): (N, 3) rows."""
    detail = np.clip(detail, 0.0, MAX_DETAIL)
    roughness = np.clip(roughness, 0.0, 1.0)
    randomness = np.clip(randomness, 0.0, 1.0)
    smoothness = np.clip(smoothness / 2.0, 0.0, 0.5)
    coord = np.column_stack([vector, w]) * scale[:, None] * _active(dims)
    n = len(coord)
    dist = radius = np.zeros(n)
    color, pos = np.zeros((n, 3)), np.zeros((n, 4))
    name = FEATURES[feature]
    if name == "DISTANCE_TO_EDGE":
        dist = fractal_edge(coord, dims, normalize, detail, roughness, lacunarity, randomness)
    elif name == "N_SPHERE_RADIUS":
        radius = n_sphere_radius(coord, dims, randomness)
    else:
        dist, color, pos = fractal_features(coord, dims, feature, metric, normalize, scale,
                                            detail, roughness, lacunarity, smoothness,
                                            exponent, randomness)
    grey = {"Distance": dist, "W": pos[:, 3], "Radius": radius}
    out = OUTPUTS[output]
    if out in grey:
        return np.repeat(grey[out][:, None], 3, axis=1)
    return color if out == "Color" else pos[:, :3]
