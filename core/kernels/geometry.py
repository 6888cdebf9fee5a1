"""Analytic shapes, surface reconstruction and ray-origin offsets (core/reference/shapes.py,
core/reference/accel.py and core/wavefront/spawn.py compiled; the same formulas in the same
order)."""
import math

import numpy as np

from . import allocating, helper, kernel
from .bits import bits_float, float_bits

MISS, TRIANGLE, SPHERE, PLANE = 0, 1, 2, 3
_ORIGIN = 1.0 / 32.0
_FLOAT_SCALE = 1.0 / 65536.0
_INT_SCALE = np.float32(32.0)


@helper
def _dot(a, i, b, j):
    return a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@kernel
def sphere_hit(ox, oy, oz, dx, dy, dz, cx, cy, cz, r, tmax):
    """Nearest t in (0, tmax) on a sphere, inf if none (shapes.sphere_t)."""
    ocx, ocy, ocz = ox - cx, oy - cy, oz - cz
    b = ocx * dx + ocy * dy + ocz * dz
    fx, fy, fz = ocx - b * dx, ocy - b * dy, ocz - b * dz
    disc = r * r - (fx * fx + fy * fy + fz * fz)
    if not disc >= 0:
        return np.inf
    c = (ocx * ocx + ocy * ocy + ocz * ocz) - r * r
    q = -b - (1.0 if b >= 0 else -1.0) * math.sqrt(disc)
    t_a = c / q if q != 0 else 0.0
    t_near, t_far = min(t_a, q), max(t_a, q)
    t = t_near if t_near > 0 else t_far
    return t if (t > 0 and t < tmax) else np.inf


@kernel
def plane_hit(ox, oy, oz, dx, dy, dz, px, py, pz, nx, ny, nz, tmax):
    denom = dx * nx + dy * ny + dz * nz
    if denom == 0:
        return np.inf
    t = ((px - ox) * nx + (py - oy) * ny + (pz - oz) * nz) / denom
    return t if (t > 0 and t < tmax) else np.inf


@helper
def closest_shape(o, d, i, t, kind, index, centers, radii, points, normals):
    """Ray i's (t, kind, index) lowered to its nearest sphere or plane hit before t; a ray
    that met nothing gets t = inf."""
    ox, oy, oz, dx, dy, dz = o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2]
    for s in range(len(radii)):
        ts = sphere_hit(ox, oy, oz, dx, dy, dz, centers[s, 0], centers[s, 1],
                        centers[s, 2], radii[s], t)
        if ts < t:
            t, kind, index = ts, SPHERE, s
    for s in range(len(points)):
        tp = plane_hit(ox, oy, oz, dx, dy, dz, points[s, 0], points[s, 1], points[s, 2],
                       normals[s, 0], normals[s, 1], normals[s, 2], t)
        if tp < t:
            t, kind, index = tp, PLANE, s
    if kind == MISS:
        t = np.inf
    return t, kind, index


@kernel
def occluded_shapes(o, d, tmax, blocked, centers, radii, points, normals):
    """Mark (in place) rays that a sphere or plane blocks before tmax."""
    for i in range(len(o)):
        if blocked[i]:
            continue
        ox, oy, oz, dx, dy, dz = o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2]
        for s in range(len(radii)):
            if sphere_hit(ox, oy, oz, dx, dy, dz, centers[s, 0], centers[s, 1],
                          centers[s, 2], radii[s], tmax[i]) < np.inf:
                blocked[i] = True
                break
        if blocked[i]:
            continue
        for s in range(len(points)):
            if plane_hit(ox, oy, oz, dx, dy, dz, points[s, 0], points[s, 1], points[s, 2],
                         normals[s, 0], normals[s, 1], normals[s, 2], tmax[i]) < np.inf:
                blocked[i] = True
                break


@helper
def _triangle(i, prim, b1, b2, verts, tris, face_n, smooth, vnormals, vuvs, needs_uv,
              p, ng, ns, uv):
    b0 = 1.0 - b1 - b2
    c0, c1, c2 = tris[prim, 0], tris[prim, 1], tris[prim, 2]
    for k in range(3):
        # Barycentric interpolation is more accurate than o + t·d far from the origin.
        p[i, k] = b0 * verts[c0, k] + b1 * verts[c1, k] + b2 * verts[c2, k]
        ng[i, k] = face_n[prim, k]
        ns[i, k] = face_n[prim, k]
    if smooth[prim]:
        x = b0 * vnormals[c0, 0] + b1 * vnormals[c1, 0] + b2 * vnormals[c2, 0]
        y = b0 * vnormals[c0, 1] + b1 * vnormals[c1, 1] + b2 * vnormals[c2, 1]
        z = b0 * vnormals[c0, 2] + b1 * vnormals[c1, 2] + b2 * vnormals[c2, 2]
        length = math.sqrt(x * x + y * y + z * z)
        if length > 1e-12:
            ns[i, 0], ns[i, 1], ns[i, 2] = x / length, y / length, z / length
    if needs_uv:
        for k in range(2):
            uv[i, k] = b0 * vuvs[c0, k] + b1 * vuvs[c1, k] + b2 * vuvs[c2, k]


@helper
def _unit_product(m, k, a, i):
    """m[k] (3x3) times row a[i], normalised, into a[i] (a zero row stays zero)."""
    x = m[k, 0, 0] * a[i, 0] + m[k, 0, 1] * a[i, 1] + m[k, 0, 2] * a[i, 2]
    y = m[k, 1, 0] * a[i, 0] + m[k, 1, 1] * a[i, 1] + m[k, 1, 2] * a[i, 2]
    z = m[k, 2, 0] * a[i, 0] + m[k, 2, 1] * a[i, 1] + m[k, 2, 2] * a[i, 2]
    length = math.sqrt(x * x + y * y + z * z)
    if length > 0:
        a[i, 0], a[i, 1], a[i, 2] = x / length, y / length, z / length


@helper
def _to_world(i, k, s, inst_arrays, tri_material, p, ng, ns, material, object_id):
    """A hit on instance k, shaded in its mesh's space, moved into the world: the point by
    the instance's 3x4 matrix, normals by the inverse transpose, the material by the
    instance's own for the triangle's slot (core/scene/instances.py)."""
    xfm, nrm, mat_start, mat_table, tri_slot, inst_id0 = inst_arrays
    x, y, z = p[i, 0], p[i, 1], p[i, 2]
    for c in range(3):
        p[i, c] = xfm[k, c, 0] * x + xfm[k, c, 1] * y + xfm[k, c, 2] * z + xfm[k, c, 3]
    _unit_product(nrm, k, ng, i)
    _unit_product(nrm, k, ns, i)
    start = mat_start[k]
    material[i] = tri_material[s] if start < 0 else mat_table[start + tri_slot[s]]
    object_id[i] = inst_id0 + k


@kernel
def surface(t, kind, index, instance, u, v, o, d, inst_arrays, verts, tris, face_n, smooth,
            vnormals, vuvs, tri_material, tri_mesh, centers, radii, sphere_material, points,
            normals, plane_u, plane_v, plane_material, sphere_id0, plane_id0, needs_uv, face,
            p, ng, ns, uv, material, object_id):
    """Shading points of hits (all found), as Geometry.surface; with `face`, normals
    turned towards the ray as the surface stage does (core/stages.py). A triangle hit on
    an instance (instance[i] >= 0) is moved into the world by the instance's transform."""
    meshes = (verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh)
    shapes = (centers, radii, sphere_material, points, normals, plane_u, plane_v,
              plane_material, sphere_id0, plane_id0)
    out = (p, ng, ns, uv, material, object_id)
    for i in range(len(t)):
        surface_of_hit(i, i, t[i], kind[i], index[i], instance[i], u[i], v[i], o, d,
                       inst_arrays, meshes, shapes, needs_uv, out)
        if face:
            _face_the_ray(i, d, ng, ns)


@helper
def surface_of_hit(i, j, t, kind, s, instance, u, v, o, d, inst_arrays, meshes, shapes,
                   needs_uv, out):
    """The shading point of ray i's hit (at t, on shape s of `kind`) into row j of `out`'s
    p, ng, ns, uv, material and object_id. `meshes` and `shapes` hold surface()'s arrays
    of the triangles and of the spheres and planes. (Tuples: a call of more than 30
    arguments is one Numba cannot inline.)"""
    verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh = meshes
    centers, radii, sphere_material, points, normals, plane_u, plane_v, plane_material, \
        sphere_id0, plane_id0 = shapes
    p, ng, ns, uv, material, object_id = out
    if kind == TRIANGLE:
        _triangle(j, s, u, v, verts, tris, face_n, smooth, vnormals, vuvs, needs_uv, p, ng,
                  ns, uv)
        material[j] = tri_material[s]
        object_id[j] = tri_mesh[s]
        if instance >= 0:
            _to_world(j, instance, s, inst_arrays, tri_material, p, ng, ns, material,
                      object_id)
    elif kind == SPHERE:
        lx = o[i, 0] + t * d[i, 0] - centers[s, 0]
        ly = o[i, 1] + t * d[i, 1] - centers[s, 1]
        lz = o[i, 2] + t * d[i, 2] - centers[s, 2]
        length = math.sqrt(lx * lx + ly * ly + lz * lz)
        if length > 0:
            lx, ly, lz = lx / length, ly / length, lz / length
        r = radii[s]
        p[j, 0], p[j, 1], p[j, 2] = centers[s, 0] + r * lx, centers[s, 1] + r * ly, \
            centers[s, 2] + r * lz
        ng[j, 0], ng[j, 1], ng[j, 2] = lx, ly, lz
        ns[j, 0], ns[j, 1], ns[j, 2] = lx, ly, lz
        if needs_uv:
            uv[j, 0] = 0.5 + math.atan2(ly, lx) / (2 * math.pi)
            uv[j, 1] = 0.5 + math.asin(min(max(lz, -1.0), 1.0)) / math.pi
        material[j] = sphere_material[s]
        object_id[j] = sphere_id0 + s
    else:
        rel0 = o[i, 0] + t * d[i, 0] - points[s, 0]
        rel1 = o[i, 1] + t * d[i, 1] - points[s, 1]
        rel2 = o[i, 2] + t * d[i, 2] - points[s, 2]
        along = rel0 * normals[s, 0] + rel1 * normals[s, 1] + rel2 * normals[s, 2]
        for k in range(3):
            p[j, k] = o[i, k] + t * d[i, k] - along * normals[s, k]
            ng[j, k] = normals[s, k]
            ns[j, k] = normals[s, k]
        if needs_uv:
            uv[j, 0] = rel0 * plane_u[s, 0] + rel1 * plane_u[s, 1] + rel2 * plane_u[s, 2]
            uv[j, 1] = rel0 * plane_v[s, 0] + rel1 * plane_v[s, 1] + rel2 * plane_v[s, 2]
        material[j] = plane_material[s]
        object_id[j] = plane_id0 + s


@helper
def _face_the_ray(i, d, ng, ns):
    facing = 1.0 if _dot(d, i, ng, i) < 0 else -1.0
    for k in range(3):
        ng[i, k] *= facing
        ns[i, k] *= facing
    # An interpolated normal can face away from the viewer near a silhouette; the flat
    # normal is used there rather than shading the back of the surface.
    if -_dot(d, i, ns, i) <= 0:
        for k in range(3):
            ns[i, k] = ng[i, k]


@helper
def offset_one(out, i, n, j, sign, frames, epsilon):
    """Move the point out[i] off its surface along sign·n[j], in place (spawn.offset_origin,
    or the fixed epsilon when epsilon > 0). frames[j] is the offset frame of the object
    shading point j lies on (Geometry.offset_frames: origin x, y, z, scale): the move is
    made in float32 on (out[i] - origin) / scale, as Embree sees points in float32 (scaled,
    core/embree/bvh.py embree_scale), and put back in world coordinates in float64.
    Dividing by the scale first, rather than scaling the constants, gives the same moves
    (ULPs scale exactly by powers of two) without the float32 underflow of a scene at
    1e-40, whose coordinates float32 cannot hold."""
    if epsilon > 0:
        for k in range(3):
            out[i, k] = out[i, k] + epsilon * (sign * n[j, k])
        return
    scale = frames[j, 3]            # a power of two: dividing by it is exact
    near = np.float32(_ORIGIN)
    step = np.float32(_FLOAT_SCALE)
    for k in range(3):
        p32 = np.float32((out[i, k] - frames[j, k]) / scale)
        n32 = np.float32(sign * n[j, k])
        if abs(p32) < near:
            moved = p32 + step * n32
        else:
            of_i = np.int32(_INT_SCALE * n32)
            bits = float_bits(p32)
            moved = bits_float(np.int32(bits - of_i) if p32 < 0 else np.int32(bits + of_i))
        out[i, k] = frames[j, k] + scale * np.float64(moved)


@allocating
def offset_rows(p, n, sign, frames, epsilon):
    """Origins just off the surface at each p[i], on the side of sign·n[i]."""
    out = p.copy()
    for i in range(len(p)):
        offset_one(out, i, n, i, sign, frames, epsilon)
    return out
