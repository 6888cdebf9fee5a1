"""The Voronoi Texture hit by hit for the compiled interpreter: the formulas of
core/nodes/voronoi.py (the reference), in 2D and 3D."""
import math

from . import kernel
from .patterns import hash_to_unit

FAR = 8.0
EUCLIDEAN, MANHATTAN, CHEBYCHEV, MINKOWSKI = 0, 1, 2, 3
F1, F2, SMOOTH_F1, DISTANCE_TO_EDGE = 0, 1, 2, 3
MAX_DETAIL = 15.0


@kernel
def _floor(x):
    return float(math.floor(x))


@kernel
def cell_point(dims, cx, cy, cz):
    """hash_float2_to_float2 / hash_float3_to_float3 of a cell's corner."""
    if dims == 2:
        return hash_to_unit(2, cx, cy, 0.0, 0.0), hash_to_unit(3, cx, cy, 1.0, 0.0), 0.0
    return (hash_to_unit(3, cx, cy, cz, 0.0), hash_to_unit(4, cx, cy, cz, 1.0),
            hash_to_unit(4, cx, cy, cz, 2.0))


@kernel
def cell_color(dims, cx, cy, cz):
    if dims == 3:
        return cell_point(3, cx, cy, cz)
    return (hash_to_unit(2, cx, cy, 0.0, 0.0), hash_to_unit(3, cx, cy, 1.0, 0.0),
            hash_to_unit(3, cx, cy, 2.0, 0.0))


@kernel
def metric_distance(dims, metric, exponent, dx, dy, dz):
    ax, ay, az = abs(dx), abs(dy), abs(dz)
    if metric == EUCLIDEAN:
        return math.sqrt(dx * dx + dy * dy + dz * dz)
    if metric == MANHATTAN:
        return ax + ay + az
    if metric == CHEBYCHEV:
        return max(ax, max(ay, az))
    total = ax ** exponent + ay ** exponent
    if dims == 3:
        total += az ** exponent
    return total ** (1.0 / exponent)


@kernel
def f1_f2(dims, second, x, y, z, randomness, metric, exponent):
    """voronoi_f1 / voronoi_f2: distance, colour and position of the nearest point (or
    the second nearest)."""
    cx, cy, cz = _floor(x), _floor(y), _floor(z) if dims == 3 else 0.0
    lx, ly, lz = x - cx, y - cy, z - cz if dims == 3 else 0.0
    d1 = d2 = FAR
    o1x = o1y = o1z = o2x = o2y = o2z = 0.0
    p1x = p1y = p1z = p2x = p2y = p2z = 0.0
    reach_z = 1 if dims == 3 else 0
    for k in range(-reach_z, reach_z + 1):
        for j in range(-1, 2):
            for i in range(-1, 2):
                hx, hy, hz = cell_point(dims, cx + i, cy + j, cz + k)
                px, py, pz = i + hx * randomness, j + hy * randomness, k + hz * randomness
                d = metric_distance(dims, metric, exponent, px - lx, py - ly, pz - lz)
                if d < d1:
                    if second:
                        d2, o2x, o2y, o2z, p2x, p2y, p2z = d1, o1x, o1y, o1z, p1x, p1y, p1z
                    d1, o1x, o1y, o1z, p1x, p1y, p1z = d, i, j, k, px, py, pz
                elif second and d < d2:
                    d2, o2x, o2y, o2z, p2x, p2y, p2z = d, i, j, k, px, py, pz
    if second:
        d1, o1x, o1y, o1z, p1x, p1y, p1z = d2, o2x, o2y, o2z, p2x, p2y, p2z
    r, g, b = cell_color(dims, cx + o1x, cy + o1y, cz + o1z)
    return d1, r, g, b, p1x + cx, p1y + cy, p1z + cz


@kernel
def smoothstep01(x):
    if x < 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@kernel
def smooth_f1(dims, x, y, z, smoothness, randomness, metric, exponent):
    """voronoi_smooth_f1 over the 5×5(×5) cells around the hit's."""
    cx, cy, cz = _floor(x), _floor(y), _floor(z) if dims == 3 else 0.0
    lx, ly, lz = x - cx, y - cy, z - cz if dims == 3 else 0.0
    ds = FAR
    r = g = b = sx = sy = sz = 0.0
    reach_z = 2 if dims == 3 else 0
    for k in range(-reach_z, reach_z + 1):
        for j in range(-2, 3):
            for i in range(-2, 3):
                hx, hy, hz = cell_point(dims, cx + i, cy + j, cz + k)
                px, py, pz = i + hx * randomness, j + hy * randomness, k + hz * randomness
                d = metric_distance(dims, metric, exponent, px - lx, py - ly, pz - lz)
                h = smoothstep01(0.5 + 0.5 * (ds - d) / smoothness)
                correction = smoothness * h * (1.0 - h)
                ds = ds + (d - ds) * h - correction
                correction = correction / (1.0 + 3.0 * smoothness)
                cr, cg, cb = cell_color(dims, cx + i, cy + j, cz + k)
                r, g, b = (r + (cr - r) * h - correction, g + (cg - g) * h - correction,
                           b + (cb - b) * h - correction)
                sx, sy = sx + (px - sx) * h - correction, sy + (py - sy) * h - correction
                if dims == 3:
                    sz = sz + (pz - sz) * h - correction
    return ds, r, g, b, cx + sx, cy + sy, cz + sz


@kernel
def _to_point(dims, cx, cy, cz, i, j, k, randomness, lx, ly, lz):
    hx, hy, hz = cell_point(dims, cx + i, cy + j, cz + k)
    return i + hx * randomness - lx, j + hy * randomness - ly, k + hz * randomness - lz


@kernel
def distance_to_edge(dims, x, y, z, randomness):
    """voronoi_distance_to_edge: to the nearest bisector of the closest point and another."""
    cx, cy, cz = _floor(x), _floor(y), _floor(z) if dims == 3 else 0.0
    lx, ly, lz = x - cx, y - cy, z - cz if dims == 3 else 0.0
    reach_z = 1 if dims == 3 else 0
    best = FAR
    vx = vy = vz = 0.0
    for k in range(-reach_z, reach_z + 1):
        for j in range(-1, 2):
            for i in range(-1, 2):
                ux, uy, uz = _to_point(dims, cx, cy, cz, i, j, k, randomness, lx, ly, lz)
                d = ux * ux + uy * uy + uz * uz
                if d < best:
                    best, vx, vy, vz = d, ux, uy, uz
    edge = FAR
    for k in range(-reach_z, reach_z + 1):
        for j in range(-1, 2):
            for i in range(-1, 2):
                ux, uy, uz = _to_point(dims, cx, cy, cz, i, j, k, randomness, lx, ly, lz)
                qx, qy, qz = ux - vx, uy - vy, uz - vz
                length2 = qx * qx + qy * qy + qz * qz
                if length2 > 0.0001:
                    along = ((vx + ux) * 0.5 * qx + (vy + uy) * 0.5 * qy
                             + (vz + uz) * 0.5 * qz) / math.sqrt(length2)
                    edge = min(edge, along)
    return edge


@kernel
def max_distance(dims, feature, metric, exponent, randomness):
    r = 0.5 + 0.5 * randomness
    d = metric_distance(dims, metric, exponent, r, r, r if dims == 3 else 0.0)
    return d * 2.0 if feature == F2 else d


@kernel
def fractal_features(dims, feature, metric, normalize, x, y, z, scale, detail, roughness,
                     lacunarity, smoothness, exponent, randomness):
    """fractal_voronoi_x_fx: distance, colour (3) and position (3)."""
    zero = detail == 0.0 or roughness == 0.0 or lacunarity == 0.0
    amp, max_amp, s = 1.0, 0.0, 1.0
    d = r = g = b = px = py = pz = 0.0
    remainder = detail - math.floor(detail)
    for i in range(int(math.ceil(detail)) + 1):
        if feature == SMOOTH_F1:
            o = smooth_f1(dims, x * s, y * s, z * s, smoothness, randomness, metric, exponent)
        else:
            o = f1_f2(dims, feature == F2, x * s, y * s, z * s, randomness, metric, exponent)
        if zero:
            max_amp = 1.0
            d, r, g, b, px, py, pz = o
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
        if i <= detail:
            s *= lacunarity
            amp *= roughness
    if normalize:
        d = d / (max_amp * max_distance(dims, feature, metric, exponent, randomness))
        r, g, b = r / max_amp, g / max_amp, b / max_amp
    if scale == 0.0:
        return d, r, g, b, 0.0, 0.0, 0.0
    return d, r, g, b, px / scale, py / scale, pz / scale


@kernel
def fractal_edge(dims, normalize, x, y, z, detail, roughness, lacunarity, randomness):
    """fractal_voronoi_distance_to_edge."""
    zero = detail == 0.0 or roughness == 0.0 or lacunarity == 0.0
    reach = 0.5 + 0.5 * randomness
    amp, max_amp, s, dist = 1.0, reach, 1.0, FAR
    remainder = detail - math.floor(detail)
    for i in range(int(math.ceil(detail)) + 1):
        d = distance_to_edge(dims, x * s, y * s, z * s, randomness)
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
def voronoi_texture(dims, feature, metric, normalize, output, x, y, z, scale, detail,
                    roughness, lacunarity, smoothness, exponent, randomness, out):
    """svm_node_tex_voronoi's `output` (Distance, Color, Position, W) into out[0:3]."""
    detail = min(max(detail, 0.0), MAX_DETAIL)
    roughness = min(max(roughness, 0.0), 1.0)
    randomness = min(max(randomness, 0.0), 1.0)
    smoothness = min(max(smoothness / 2.0, 0.0), 0.5)
    x, y, z = x * scale, y * scale, (z * scale if dims == 3 else 0.0)
    if feature == DISTANCE_TO_EDGE:
        d = fractal_edge(dims, normalize, x, y, z, detail, roughness, lacunarity, randomness)
        o = (d, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    else:
        o = fractal_features(dims, feature, metric, normalize, x, y, z, scale, detail,
                             roughness, lacunarity, smoothness, exponent, randomness)
    if output == 0:
        out[0] = out[1] = out[2] = o[0]
    elif output == 1:
        out[0], out[1], out[2] = o[1], o[2], o[3]
    elif output == 2:
        out[0], out[1], out[2] = o[4], o[5], o[6]
    else:
        out[0] = out[1] = out[2] = 0.0       # W: the fourth coordinate, zero below 4D
