"""Direct light from one light at a batch of shading points (core/scene/lights.py,
core/scene/emitters.py and core/reference/shading.py compiled): it returns the shadow rays to
trace, each carrying the radiance it adds if nothing blocks it. No geometry is queried here."""
import math

import numpy as np

from ..reference.microfacet import SMALLEST_COS
from ..scene.emitters import MESH_SHADOW_MARGIN
from ..scene.light_tree import MAX_CUT
from . import allocating, helper, kernel
from .cdf import pick_from_cdf
from .fresnel import fresnel
from .geometry import offset_one
from .light_tree import cut_size, cut_weights, tree_pick, worth_a_walk
from .microfacet import albedos, compensation, ggx_lobe
from .random import grid_shape, sobol_light_sample, uniform
from .vectors import _unit
from .world_light import world_sample

POINT, SPOT, SUN, AREA, MESH, WORLD = 0, 1, 2, 3, 4, 5
# Layout of a light's parameter vector (LightParams in core/kernels/compiled.py writes it).
TYPE, POS, DIR, AXIS_U, AXIS_V, COLOR, POWER, RADIUS, SIZE_X, SIZE_Y, DISK, COS_HALF, \
    BLEND = 0, 1, 4, 7, 10, 13, 16, 17, 18, 19, 20, 21, 22
PARAMS = 23
# The world light (core/kernels/world_light.py) reads COLOR (its constant colour), POWER
# (its texture's strength) and these slots, which no other kind of light of its uses.
HAS_TEXTURE, UNIFORM_SPHERE, DET = RADIUS, SIZE_X, SIZE_Y
SUN_COS_HALF = COS_HALF      # a sun's: cos of half its angular diameter (1: a point)
_INV_PI = 1.0 / math.pi
_FOUR_PI = 4.0 * math.pi


@kernel
def _disk(u1, u2):
    """Concentric map of the unit square onto the unit disk (Shirley & Chiu)."""
    a, b = 2 * u1 - 1, 2 * u2 - 1
    if a == 0 and b == 0:
        return 0.0, 0.0
    if abs(a) > abs(b):
        r, phi = a, (math.pi / 4) * (b / a)
    else:
        r, phi = b, math.pi / 2 - (math.pi / 4) * (a / b)
    return r * math.cos(phi), r * math.sin(phi)


@helper
def _toward(qx, qy, qz, p, i):
    """Unit vector from p[i] to q and the distance (0 vector at distance 0)."""
    vx, vy, vz = qx - p[i, 0], qy - p[i, 1], qz - p[i, 2]
    dist = math.sqrt(vx * vx + vy * vy + vz * vz)
    s = dist if dist > 0 else 1.0
    return vx / s, vy / s, vz / s, dist


@helper
def _point_sample(L, p, i, u1, u2):
    qx, qy, qz = L[POS], L[POS + 1], L[POS + 2]
    if L[RADIUS] > 0:
        # A disk of the light's radius facing the shading point: its silhouette.
        ax, ay, az = _unit(p[i, 0] - qx, p[i, 1] - qy, p[i, 2] - qz)
        sign = 1.0 if az >= 0 else -1.0
        a = -1.0 / (sign + az)
        b = ax * ay * a
        tx, ty, tz = 1 + sign * ax * ax * a, sign * b, -sign * ax
        sx, sy, sz = b, sign + ay * ay * a, -ay
        dx, dy = _disk(u1, u2)
        r = L[RADIUS]
        qx += r * (dx * tx + dy * sx)
        qy += r * (dx * ty + dy * sy)
        qz += r * (dx * tz + dy * sz)
    wx, wy, wz, dist = _toward(qx, qy, qz, p, i)
    falloff = 1.0 / (dist * dist) if dist > 0 else 0.0
    att = 1.0
    if L[TYPE] == SPOT:
        cos_a = -(wx * L[DIR] + wy * L[DIR + 1] + wz * L[DIR + 2])
        cos_half = L[COS_HALF]
        if L[BLEND] == 0:
            att = 1.0 if cos_a > cos_half else 0.0
        else:
            x = min(max((cos_a - cos_half) / (L[BLEND] * (1 - cos_half)), 0.0), 1.0)
            att = x * x * (3 - 2 * x)
    return wx, wy, wz, dist, L[POWER] / _FOUR_PI * falloff * att


@helper
def _area_sample(L, p, i, u1, u2):
    if L[DISK]:
        dx, dy = _disk(u1, u2)
        dx, dy = dx * 0.5, dy * 0.5
    else:
        dx, dy = u1 - 0.5, u2 - 0.5
    ex, ey = dx * L[SIZE_X], dy * L[SIZE_Y]
    qx = L[POS] + ex * L[AXIS_U] + ey * L[AXIS_V]
    qy = L[POS + 1] + ex * L[AXIS_U + 1] + ey * L[AXIS_V + 1]
    qz = L[POS + 2] + ex * L[AXIS_U + 2] + ey * L[AXIS_V + 2]
    wx, wy, wz, dist = _toward(qx, qy, qz, p, i)
    cos_light = max(-(wx * L[DIR] + wy * L[DIR + 1] + wz * L[DIR + 2]), 0.0)
    falloff = 1.0 / (dist * dist) if dist > 0 else 0.0
    # Radiance P/(πA) times the solid angle A·cos/d² of this sample's share of the light.
    return wx, wy, wz, dist, L[POWER] / math.pi * cos_light * falloff


@helper
def _mesh_sample(mesh, sums, k, p, ns, i, u1, u2):
    """A point on the emissive triangles, chosen by the light tree (whose cut at point i
    sums[:k] holds) or, where k is 0, by area × radiance (MeshLight.incident)."""
    corners, radiance, normal, scale, cdf, area, nodes, leaf, _ = mesh
    if k > 0:
        t, u, prob = tree_pick(nodes, leaf, sums, k, p, ns, i, u1)
        inv_pdf = area[t] / prob if prob > 0 else 0.0
    else:
        t, u = pick_from_cdf(cdf, u1)
        inv_pdf = scale[t]
    root = math.sqrt(u)
    b1, b2 = 1.0 - root, u2 * root
    c = corners[t]
    qx = c[0] + b1 * (c[3] - c[0]) + b2 * (c[6] - c[0])
    qy = c[1] + b1 * (c[4] - c[1]) + b2 * (c[7] - c[1])
    qz = c[2] + b1 * (c[5] - c[2]) + b2 * (c[8] - c[2])
    wx, wy, wz, dist = _toward(qx, qy, qz, p, i)
    cos_light = abs(wx * normal[t, 0] + wy * normal[t, 1] + wz * normal[t, 2])
    e = cos_light * inv_pdf / (dist * dist) if dist > 0 else 0.0
    return wx, wy, wz, dist, e * radiance[t, 0], e * radiance[t, 1], e * radiance[t, 2]


@helper
def _cone(ax, ay, az, cos_half, u1, u2):
    """A direction uniform within the cone about unit a (lights.cone_directions)."""
    cos_t = 1.0 - u1 * (1.0 - cos_half)
    sin_t = math.sqrt(max(1.0 - cos_t * cos_t, 0.0))
    phi = 2 * math.pi * u2
    sign = 1.0 if az >= 0 else -1.0
    a = -1.0 / (sign + az)
    b = ax * ay * a
    tx, ty, tz = 1 + sign * ax * ax * a, sign * b, -sign * ax
    sx, sy, sz = b, sign + ay * ay * a, -ay
    c, s = sin_t * math.cos(phi), sin_t * math.sin(phi)
    return (c * tx + s * sx + cos_t * ax, c * ty + s * sy + cos_t * ay,
            c * tz + s * sz + cos_t * az)


@helper
def _incident(L, mesh, sums, k, world, p, ns, i, u1, u2, E):
    """(wi, distance, irradiance E) of one light sample."""
    kind = L[TYPE]
    if kind == WORLD:
        wx, wy, wz = world_sample(world, L[COLOR:COLOR + 3], L[POWER], L[HAS_TEXTURE] > 0,
                                  L[UNIFORM_SPHERE] > 0, L[DET], ns, i, u1, u2, E)
        return wx, wy, wz, np.inf, E[0, 0], E[0, 1], E[0, 2]
    if kind == MESH:
        return _mesh_sample(mesh, sums, k, p, ns, i, u1, u2)
    if kind == SUN:
        wx, wy, wz, dist, e = -L[DIR], -L[DIR + 1], -L[DIR + 2], np.inf, L[POWER]
        if L[SUN_COS_HALF] < 1.0:
            wx, wy, wz = _cone(wx, wy, wz, L[SUN_COS_HALF], u1, u2)
    elif kind == AREA:
        wx, wy, wz, dist, e = _area_sample(L, p, i, u1, u2)
    else:
        wx, wy, wz, dist, e = _point_sample(L, p, i, u1, u2)
    return wx, wy, wz, dist, e * L[COLOR], e * L[COLOR + 1], e * L[COLOR + 2]


@kernel
def _power(x, n):
    """x ** n for x in [0, 1]: by squaring for whole n (the usual shininess), else through
    exp and log; libm's pow took 250 ns a call here."""
    if x <= 0.0:
        return 1.0 if n == 0 else 0.0
    if n == math.floor(n) and n < 65536:
        result, base, e = 1.0, x, int(n)
        while e:
            if e & 1:
                result *= base
            base *= base
            e >>= 1
        return result
    return math.exp(n * math.log(x))


@helper
def _ggx(wx, wy, wz, wo, ns, i, alpha, reflect, layer, eta, fss, fresnel_model, out):
    """The GGX highlight's BRDF per channel into out (microfacet.highlight)."""
    cos_o = max(wo[i, 0] * ns[i, 0] + wo[i, 1] * ns[i, 1] + wo[i, 2] * ns[i, 2],
                SMALLEST_COS)
    cos_i = max(wx * ns[i, 0] + wy * ns[i, 1] + wz * ns[i, 2], SMALLEST_COS)
    hx, hy, hz = wx + wo[i, 0], wy + wo[i, 1], wz + wo[i, 2]
    length = math.sqrt(hx * hx + hy * hy + hz * hz)
    length = length if length > 0 else 1.0
    hx, hy, hz = hx / length, hy / length, hz / length
    cos_m = min(max(wo[i, 0] * hx + wo[i, 1] * hy + wo[i, 2] * hz, 0.0), 1.0)
    cos_h = min(max(ns[i, 0] * hx + ns[i, 1] * hy + ns[i, 2] * hz, 0.0), 1.0)
    lobe = ggx_lobe(cos_o, cos_i, cos_h, alpha)
    layered = layer[0] > 0 or layer[1] > 0 or layer[2] > 0
    F = fresnel(cos_m, eta, fresnel_model) if layered else 0.0
    E = E_avg = 1.0
    if fss[0] >= 0 or fss[1] >= 0 or fss[2] >= 0:
        E, E_avg = albedos(cos_o, alpha)
    for k in range(3):
        out[k] = (reflect[k] + layer[k] * F) * lobe * compensation(E, E_avg, fss[k])


@allocating
def sample_counts(beta, generation, area_samples, has_extent):
    """Samples per shading point: all of them for what the camera sees directly, fewer
    where the throughput is small (at least one), none to choose for a point light."""
    n = len(beta)
    counts = np.ones(n, np.int64)
    if not has_extent:
        return counts
    for i in range(n):
        if generation == 0:
            counts[i] = area_samples
        else:
            b = max(beta[i, 0], max(beta[i, 1], beta[i, 2]))
            counts[i] = max(1, min(area_samples, int(math.ceil(area_samples * b))))
    return counts


@allocating
def direct_light(p, ng, ns, wo, albedo, material, key, beta, sample, branch, counts,
                 sampled, salt0, salt1, sobol, L, mesh, world, shiny, specular, shininess,
                 highlights, lobes, frames, epsilon, shadow_end, o_out, d_out, tmax_out, L_out,
                 sample_out, branch_out, glossy_out):
    """_direct_light with its scratch: the light sample's irradiance E, the GGX lobe's
    value G, the world's radiance and the light tree's cut."""
    return _direct_light(p, ng, ns, wo, albedo, material, key, beta, sample, branch, counts,
                         sampled, salt0, salt1, sobol, L, mesh, world, shiny, specular,
                         shininess, highlights, lobes, frames, epsilon, shadow_end, o_out,
                         d_out, tmax_out, L_out, sample_out, branch_out, glossy_out,
                         np.empty(3), np.empty(3), np.empty((1, 3)), np.empty(MAX_CUT))


@kernel
def _direct_light(p, ng, ns, wo, albedo, material, key, beta, sample, branch, counts,
                  sampled, salt0, salt1, sobol, L, mesh, world, shiny, specular, shininess,
                  highlights, lobes, frames, epsilon, shadow_end, o_out, d_out, tmax_out,
                  L_out, sample_out, branch_out, glossy_out, E, G, world_E, sums):
    """Fill the shadow-ray arrays with every lit light sample; return how many.

    A sample is lit where the light is in front of both normals, delivers something and
    the surface reflects anything at all (non-black diffuse or a highlight). `mesh` holds
    the emissive triangles' arrays (MeshLightArrays in core/kernels/compiled.py) for a
    MESH light, `world` the environment's (world_light_arrays there) for the WORLD. A light
    without extent (`sampled` False: a point or spot of radius 0, the sun) is the same from
    every sample point, so no random numbers are drawn for it. `lobes` are the rough
    surfaces' GGX lobes (RoughLobeArrays in core/kernels/compiled.py); the world lights the
    diffuse lobe only (glossy rays that escape to it already see it). `glossy_out` gets
    each ray's highlight share of its light per channel (ShadowBatch.glossy) unless it has
    no rows."""
    shares = len(glossy_out) > 0
    rough_on, rough, alpha, reflect, layer, eta, fss, fresnel_model = lobes
    tree = L[TYPE] == MESH and mesh[8]
    s = 0
    for i in range(len(p)):
        m = material[i]
        has_lobe = highlights and shiny[m]
        # glossy rays meet emissive meshes and the world themselves
        has_ggx = rough_on and rough[m] and L[TYPE] != MESH and L[TYPE] != WORLD
        if not (has_lobe or has_ggx) and max(albedo[i, 0], max(albedo[i, 1],
                                                                albedo[i, 2])) <= 0:
            continue
        count = counts[i]
        cols, rows = grid_shape(count)
        cut = 0         # 0: by power
        if tree and worth_a_walk(mesh[6], p, i):
            cut = cut_size(len(mesh[7]), count)
            cut_weights(mesh[6], len(mesh[7]), p, ns, i, sums, cut)
        for j in range(count):
            if not sampled:
                u1 = u2 = 0.0
            elif sobol:
                u1, u2 = sobol_light_sample(key[i], j, count, salt0, salt1)
            else:
                u1 = (j % cols + uniform(key[i], salt0)) / cols
                u2 = (j // cols + uniform(key[i], salt1)) / rows
            wx, wy, wz, dist, E[0], E[1], E[2] = _incident(L, mesh, sums, cut, world, p, ns,
                                                           i, u1, u2, world_E)
            cos = ns[i, 0] * wx + ns[i, 1] * wy + ns[i, 2] * wz
            if not (cos > 0 and ng[i, 0] * wx + ng[i, 1] * wy + ng[i, 2] * wz > 0
                    and max(E[0], max(E[1], E[2])) > 0):
                continue
            lobe = 0.0
            if has_lobe:
                hx, hy, hz = wx + wo[i, 0], wy + wo[i, 1], wz + wo[i, 2]
                h = math.sqrt(hx * hx + hy * hy + hz * hz)
                h = h if h > 0 else 1.0
                cos_h = min(max((ns[i, 0] * hx + ns[i, 1] * hy + ns[i, 2] * hz) / h, 0.0), 1.0)
                lobe = (shininess[m] + 8.0) / (8.0 * math.pi) * _power(cos_h, shininess[m])
            G[0] = G[1] = G[2] = 0.0
            if has_ggx:
                _ggx(wx, wy, wz, wo, ns, i, alpha[m], reflect[m], layer[m], eta[i], fss[m],
                     fresnel_model, G)
            for k in range(3):
                brdf = albedo[i, k] * _INV_PI + specular[m, k] * lobe
                if has_ggx:
                    brdf += G[k]
                L_out[s, k] = beta[i, k] * (brdf * E[k] * cos / count)
                o_out[s, k] = p[i, k]
                if shares:
                    glossy_out[s, k] = (brdf - albedo[i, k] * _INV_PI) / brdf if brdf > 0 else 0.0
            d_out[s, 0], d_out[s, 1], d_out[s, 2] = wx, wy, wz
            # in the units of the object's frame (no underflow in tiny scenes)
            offset_one(o_out, s, ng, i, 1.0, frames, epsilon)
            tmax_out[s] = max(dist - epsilon, 0.0) if epsilon > 0 else dist * shadow_end
            if L[TYPE] == MESH:
                moved = math.sqrt((o_out[s, 0] - p[i, 0]) ** 2 + (o_out[s, 1] - p[i, 1]) ** 2
                                  + (o_out[s, 2] - p[i, 2]) ** 2)
                tmax_out[s] = max(tmax_out[s] * MESH_SHADOW_MARGIN - moved, 0.0)
            sample_out[s] = sample[i]
            branch_out[s] = branch[i]
            s += 1
    return s
