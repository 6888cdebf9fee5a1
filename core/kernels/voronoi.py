"""The Voronoi Texture hit by hit for the compiled interpreter: the formulas of
core/nodes/voronoi.py (the reference), in 1D–4D. A point is (x, y, z, w), the axes a
dimension does not use zero (1D uses w alone)."""
import math

from . import kernel
from .patterns import hash_to_unit

FAR = 8.0
EUCLIDEAN, MANHATTAN, CHEBYCHEV, MINKOWSKI = 0, 1, 2, 3
F1, F2, SMOOTH_F1, DISTANCE_TO_EDGE, N_SPHERE_RADIUS = 0, 1, 2, 3, 4
MAX_DETAIL = 15.0


@kernel
def reaches(dims, r):
    """How far the loops over x, y, z, w go for a dimension."""
    return (r if dims >= 2 else 0, r if dims >= 2 else 0, r if dims >= 3 else 0,
            r if dims == 1 or dims == 4 else 0)


@kernel
def cell_point(dims, x, y, z, w):
    """hash_float_to_float .. hash_float4_to_float4 of a cell's corner."""
    if dims == 1:
        return 0.0, 0.0, 0.0, hash_to_unit(1, w, 0.0, 0.0, 0.0)
    if dims == 2:
        return hash_to_unit(2, x, y, 0.0, 0.0), hash_to_unit(3, x, y, 1.0, 0.0), 0.0, 0.0
    if dims == 3:
        return (hash_to_unit(3, x, y, z, 0.0), hash_to_unit(4, x, y, z, 1.0),
                hash_to_unit(4, x, y, z, 2.0), 0.0)
    return (hash_to_unit(4, x, y, z, w), hash_to_unit(4, w, x, y, z),
            hash_to_unit(4, z, w, x, y), hash_to_unit(4, y, z, w, x))


@kernel
def cell_color(dims, x, y, z, w):
    if dims == 1:
        return (hash_to_unit(1, w, 0.0, 0.0, 0.0), hash_to_unit(2, w, 1.0, 0.0, 0.0),
                hash_to_unit(2, w, 2.0, 0.0, 0.0))
    if dims == 2:
        return (hash_to_unit(2, x, y, 0.0, 0.0), hash_to_unit(3, x, y, 1.0, 0.0),
                hash_to_unit(3, x, y, 2.0, 0.0))
    if dims == 3:
        return (hash_to_unit(3, x, y, z, 0.0), hash_to_unit(4, x, y, z, 1.0),
                hash_to_unit(4, x, y, z, 2.0))
    return (hash_to_unit(4, x, y, z, w), hash_to_unit(4, z, x, w, y),
            hash_to_unit(4, w, z, y, x))


@kernel
def metric_distance(dims, metric, exponent, dx, dy, dz, dw):
    if dims == 1:                       # 1D Voronoi has no metric
        return abs(dw)
    ax, ay, az, aw = abs(dx), abs(dy), abs(dz), abs(dw)
    if metric == EUCLIDEAN:
        return math.sqrt(dx * dx + dy * dy + dz * dz + dw * dw)
    if metric == MANHATTAN:
        return ax + ay + az + aw
    if metric == CHEBYCHEV:
        return max(max(ax, ay), max(az, aw))
    total = ax ** exponent + ay ** exponent
    if dims >= 3:
        total += az ** exponent
    if dims == 4:
        total += aw ** exponent
    return total ** (1.0 / exponent)


@kernel
def split(v):
    cell = float(math.floor(v))
    return cell, v - cell


@kernel
def f1_f2(dims, second, x, y, z, w, randomness, metric, exponent):
    """voronoi_f1 / voronoi_f2: distance, colour (3) and position (4) of the nearest point
    (or the second nearest)."""
    (cx, lx), (cy, ly), (cz, lz), (cw, lw) = split(x), split(y), split(z), split(w)
    ri, rj, rk, ru = reaches(dims, 1)
    d1 = d2 = FAR
    o1 = o2 = p1 = p2 = (0.0, 0.0, 0.0, 0.0)
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    hx, hy, hz, hw = cell_point(dims, cx + i, cy + j, cz + k, cw + u)
                    p = (i + hx * randomness, j + hy * randomness, k + hz * randomness,
                         u + hw * randomness)
                    d = metric_distance(dims, metric, exponent, p[0] - lx, p[1] - ly,
                                        p[2] - lz, p[3] - lw)
                    o = (float(i), float(j), float(k), float(u))
                    if d < d1:
                        if second:
                            d2, o2, p2 = d1, o1, p1
                        d1, o1, p1 = d, o, p
                    elif second and d < d2:
                        d2, o2, p2 = d, o, p
    if second:
        d1, o1, p1 = d2, o2, p2
    r, g, b = cell_color(dims, cx + o1[0], cy + o1[1], cz + o1[2], cw + o1[3])
    return d1, r, g, b, p1[0] + cx, p1[1] + cy, p1[2] + cz, p1[3] + cw


@kernel
def smoothstep01(x):
    if x < 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@kernel
def smooth_f1(dims, x, y, z, w, smoothness, randomness, metric, exponent):
    """voronoi_smooth_f1 over the 5 cells a side around the hit's."""
    (cx, lx), (cy, ly), (cz, lz), (cw, lw) = split(x), split(y), split(z), split(w)
    ri, rj, rk, ru = reaches(dims, 2)
    ax, ay, az, aw = reaches(dims, 1)      # 1 on the axes in use: they get the correction
    ds = FAR
    r = g = b = sx = sy = sz = sw = 0.0
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    hx, hy, hz, hw = cell_point(dims, cx + i, cy + j, cz + k, cw + u)
                    px, py = i + hx * randomness, j + hy * randomness
                    pz, pw = k + hz * randomness, u + hw * randomness
                    d = metric_distance(dims, metric, exponent, px - lx, py - ly, pz - lz,
                                        pw - lw)
                    h = smoothstep01(0.5 + 0.5 * (ds - d) / smoothness)
                    correction = smoothness * h * (1.0 - h)
                    ds = ds + (d - ds) * h - correction
                    correction = correction / (1.0 + 3.0 * smoothness)
                    cr, cg, cb = cell_color(dims, cx + i, cy + j, cz + k, cw + u)
                    r = r + (cr - r) * h - correction
                    g = g + (cg - g) * h - correction
                    b = b + (cb - b) * h - correction
                    sx = sx + ((px - sx) * h - correction) * ax
                    sy = sy + ((py - sy) * h - correction) * ay
                    sz = sz + ((pz - sz) * h - correction) * az
                    sw = sw + ((pw - sw) * h - correction) * aw
    return ds, r, g, b, cx + sx, cy + sy, cz + sz, cw + sw


@kernel
def to_point(dims, cx, cy, cz, cw, i, j, k, u, randomness):
    hx, hy, hz, hw = cell_point(dims, cx + i, cy + j, cz + k, cw + u)
    return i + hx * randomness, j + hy * randomness, k + hz * randomness, u + hw * randomness


@kernel
def distance_to_edge(dims, x, y, z, w, randomness):
    """voronoi_distance_to_edge: to the nearest bisector of the closest point and another
    (in 1D: of the hit's cell's point and its two neighbours)."""
    (cx, lx), (cy, ly), (cz, lz), (cw, lw) = split(x), split(y), split(z), split(w)
    if dims == 1:
        mid = to_point(1, cx, cy, cz, cw, 0, 0, 0, 0, randomness)[3]
        left = to_point(1, cx, cy, cz, cw, 0, 0, 0, -1, randomness)[3]
        right = to_point(1, cx, cy, cz, cw, 0, 0, 0, 1, randomness)[3]
        return min(abs((mid + left) / 2.0 - lw), abs((mid + right) / 2.0 - lw))
    ri, rj, rk, ru = reaches(dims, 1)
    best = FAR
    vx = vy = vz = vw = 0.0
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    px, py, pz, pw = to_point(dims, cx, cy, cz, cw, i, j, k, u, randomness)
                    ux, uy, uz, uw = px - lx, py - ly, pz - lz, pw - lw
                    d = ux * ux + uy * uy + uz * uz + uw * uw
                    if d < best:
                        best, vx, vy, vz, vw = d, ux, uy, uz, uw
    edge = FAR
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    px, py, pz, pw = to_point(dims, cx, cy, cz, cw, i, j, k, u, randomness)
                    ux, uy, uz, uw = px - lx, py - ly, pz - lz, pw - lw
                    qx, qy, qz, qw = ux - vx, uy - vy, uz - vz, uw - vw
                    length2 = qx * qx + qy * qy + qz * qz + qw * qw
                    if length2 > 0.0001:
                        along = ((vx + ux) * 0.5 * qx + (vy + uy) * 0.5 * qy
                                 + (vz + uz) * 0.5 * qz + (vw + uw) * 0.5 * qw)
                        edge = min(edge, along / math.sqrt(length2))
    return edge


@kernel
def _length(ax, ay, az, aw, bx, by, bz, bw):
    return math.sqrt((ax - bx) ** 2 + (ay - by) ** 2 + (az - bz) ** 2 + (aw - bw) ** 2)


@kernel
def n_sphere_radius(dims, x, y, z, w, randomness):
    """voronoi_n_sphere_radius: half the distance from the nearest point to its own
    nearest neighbour (Euclidean whatever the metric)."""
    (cx, lx), (cy, ly), (cz, lz), (cw, lw) = split(x), split(y), split(z), split(w)
    ri, rj, rk, ru = reaches(dims, 1)
    best = FAR
    c = o = (0.0, 0.0, 0.0, 0.0)
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    p = to_point(dims, cx, cy, cz, cw, i, j, k, u, randomness)
                    d = _length(p[0], p[1], p[2], p[3], lx, ly, lz, lw)
                    if d < best:
                        best, c, o = d, p, (float(i), float(j), float(k), float(u))
    best = FAR
    q = (0.0, 0.0, 0.0, 0.0)
    for u in range(-ru, ru + 1):
        for k in range(-rk, rk + 1):
            for j in range(-rj, rj + 1):
                for i in range(-ri, ri + 1):
                    if i == 0 and j == 0 and k == 0 and u == 0:
                        continue
                    p = to_point(dims, cx, cy, cz, cw, i + o[0], j + o[1], k + o[2],
                                 u + o[3], randomness)
                    d = _length(c[0], c[1], c[2], c[3], p[0], p[1], p[2], p[3])
                    if d < best:
                        best, q = d, p
    return _length(q[0], q[1], q[2], q[3], c[0], c[1], c[2], c[3]) / 2.0


@kernel
def max_distance(dims, feature, metric, exponent, randomness):
    r = 0.5 + 0.5 * randomness
    ax, ay, az, aw = reaches(dims, 1)
    d = metric_distance(dims, metric, exponent, r * ax, r * ay, r * az, r * aw)
    return d * 2.0 if feature == F2 else d


@kernel
def fractal_features(dims, feature, metric, normalize, x, y, z, w, scale, detail, roughness,
                     lacunarity, smoothness, exponent, randomness):
    """fractal_voronoi_x_fx: distance, colour (3) and position (4)."""
    zero = detail == 0.0 or roughness == 0.0 or lacunarity == 0.0
    amp, max_amp, s = 1.0, 0.0, 1.0
    d = r = g = b = px = py = pz = pw = 0.0
    remainder = detail - math.floor(detail)
    for i in range(int(math.ceil(detail)) + 1):
        if feature == SMOOTH_F1:
            o = smooth_f1(dims, x * s, y * s, z * s, w * s, smoothness, randomness, metric,
                          exponent)
        else:
            o = f1_f2(dims, feature == F2, x * s, y * s, z * s, w * s, randomness, metric,
                      exponent)
        if zero:
            max_amp = 1.0
            d, r, g, b, px, py, pz, pw = o
            break
        if i <= detail:
            t = 1.0
        elif remainder != 0.0:
            t = remainder
        else:
            break
        max_amp += amp * t
        d += o[0] * amp * t
        r, g, b = r + o[1] * amp * t, g + o[2] * amp * t, b + o[3] * amp * t
        px += (o[4] / s - px) * amp * t
        py += (o[5] / s - py) * amp * t
        pz += (o[6] / s - pz) * amp * t
        pw += (o[7] / s - pw) * amp * t
        if i <= detail:
            s *= lacunarity
            amp *= roughness
    if normalize:
        d = d / (max_amp * max_distance(dims, feature, metric, exponent, randomness))
        r, g, b = r / max_amp, g / max_amp, b / max_amp
    if scale == 0.0:
        return d, r, g, b, 0.0, 0.0, 0.0, 0.0
    return d, r, g, b, px / scale, py / scale, pz / scale, pw / scale


@kernel
def fractal_edge(dims, normalize, x, y, z, w, detail, roughness, lacunarity, randomness):
    """fractal_voronoi_distance_to_edge: the smallest edge distance over the octaves."""
    zero = detail == 0.0 or roughness == 0.0 or lacunarity == 0.0
    reach = 0.5 + 0.5 * randomness
    amp, max_amp, s, dist = 1.0, reach, 1.0, FAR
    remainder = detail - math.floor(detail)
    for i in range(int(math.ceil(detail)) + 1):
        d = distance_to_edge(dims, x * s, y * s, z * s, w * s, randomness)
        if zero:
            dist = d
            break
        lerp_amp = max_amp + (reach / s - max_amp) * amp
        lerp_dist = dist + (min(dist, d / s) - dist) * amp
        if i <= detail:
            max_amp, dist = lerp_amp, lerp_dist
            s *= lacunarity
            amp *= roughness
        elif remainder != 0.0:
            max_amp = max_amp + (lerp_amp - max_amp) * remainder
            dist = dist + (min(dist, lerp_dist) - dist) * remainder
    return dist / max_amp if normalize else dist


@kernel
def voronoi_texture(dims, feature, metric, normalize, output, x, y, z, w, scale, detail,
                    roughness, lacunarity, smoothness, exponent, randomness, out):
    """svm_node_tex_voronoi's `output` (Distance, Color, Position, W, Radius) into
    out[0:3]."""
    detail = min(max(detail, 0.0), MAX_DETAIL)
    roughness = min(max(roughness, 0.0), 1.0)
    randomness = min(max(randomness, 0.0), 1.0)
    smoothness = min(max(smoothness / 2.0, 0.0), 0.5)
    ax, ay, az, aw = reaches(dims, 1)
    x, y, z, w = x * scale * ax, y * scale * ay, z * scale * az, w * scale * aw
    o = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    radius = 0.0
    if feature == DISTANCE_TO_EDGE:
        d = fractal_edge(dims, normalize, x, y, z, w, detail, roughness, lacunarity,
                         randomness)
        o = (d, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    elif feature == N_SPHERE_RADIUS:
        radius = n_sphere_radius(dims, x, y, z, w, randomness)
    else:
        o = fractal_features(dims, feature, metric, normalize, x, y, z, w, scale, detail,
                             roughness, lacunarity, smoothness, exponent, randomness)
    if output == 1:
        out[0], out[1], out[2] = o[1], o[2], o[3]
    elif output == 2:
        out[0], out[1], out[2] = o[4], o[5], o[6]
    else:
        v = o[0] if output == 0 else (o[7] if output == 3 else radius)
        out[0] = out[1] = out[2] = v
