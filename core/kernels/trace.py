"""Rays traced from inside the kernels: Embree's rtcIntersect1 and rtcOccluded1 on the
scene core/embree/library.py built (a NativeScene), then the analytic shapes, as
core/reference/accel.py's Geometry does with batches; and shadows through any number of
clear layers in one call (Geometry.transmittance), each ray's triangles listed in one
traversal (crossings.py).

The kernels call the two Embree functions by names of our own, bound with llvmlite to the
addresses of the very library that built the scene: a ctypes function pointer would make
every kernel that calls it uncacheable, and Embree's own names could resolve to another
copy in the process (Blender links Embree too). Embree 4 takes (scene, ray, arguments),
Embree 3 (scene, context, ray): three pointers either way, passed as integers, the order
picked at run time from the scene's version.
"""
import ctypes

import llvmlite.binding as llvm
import numpy as np
from numba import types

from ..embree.bvh import BVH_PIECE
from ..embree.library import library, native_version
from ..wavefront.media import PASS_THROUGH
from . import allocating, crossings, helper, kernel
from .fresnel import EXACT, fresnel
from .geometry import MISS, TRIANGLE, closest_shape, occluded_shapes, offset_one, surface_of_hit
from .spawn import _cross, _top_ior
from .volume import attenuate, box_length, medium_of

# Decided once per process: every scene the kernels trace is built with this library
# (CompiledGeometry asks for it), even if another Embree is loaded into the process later.
VERSION = native_version()


def _bind(name: str):
    """A kernel-callable Embree function `name`, bound to Embree VERSION's library."""
    address = ctypes.cast(getattr(library(VERSION), name), ctypes.c_void_p).value
    llvm.add_symbol(f"whitted_{name}", address)
    return types.ExternalFunction(f"whitted_{name}",
                                  types.void(types.intp, types.intp, types.intp))


_rtc_intersect1 = _bind("rtcIntersect1")
_rtc_occluded1 = _bind("rtcOccluded1")
_INVALID = np.uint32(0xFFFFFFFF)
_FAR = np.float32(3.0e38)       # accel.FAR: Embree's tfar for an unbounded ray
# Float offsets of the fields of RTCRayHit (RTCRay, then RTCHit) in the scratch record.
_TFAR, _MASK, _ID, _FLAGS = 8, 9, 10, 11
_U, _V, _PRIM, _GEOM, _INST = 15, 16, 17, 18, 19
_CONTEXT = 24                   # an Embree 3 RTCIntersectContext after the 80-byte record
_CONTEXT_INST = _CONTEXT + 4    # its instID[0] (library.CONTEXT_INST_ID bytes in)
# What a query for every crossing (crossings.py) takes, after that: an Embree 3 context
# whose filter is the callback, Embree 4's RTCOccludedArguments and the RTCRayQueryContext
# they point to, each context followed by the hit list's address; then the list.
_FILTER_CONTEXT = 40            # Embree 3: flags, filter (int64 at +2), instID[0] at +4
_ARGUMENTS = 56                 # Embree 4: flags, feature mask, context, filter, occluded
_QUERY_CONTEXT = 64             # Embree 4: instID[0], instPrimID[0]
_LIST = 76
_LIST_AT = crossings.HIT_LIST_AT // 4
_INVOKE_ARGUMENT_FILTER = np.uint32(2)      # RTC_RAY_QUERY_FLAG_INVOKE_ARGUMENT_FILTER
_SAME_T = 2.0 ** -21            # four float32 steps: listed hits this close are one surface
_PIECE = np.int64(BVH_PIECE)    # triangles per Embree geometry of one mesh (core/embree/bvh.py)


@helper
def scratch(capacity=0):
    """One 16-byte-aligned RTCRayHit, a zeroed Embree 3 context, and room for `capacity`
    crossings (crossings.py) in one float32 array: (floats, the same memory as uint32,
    first float of the record, its address)."""
    buf = np.zeros(_LIST + crossings.HEADER + crossings.STRIDE * capacity + 4, np.float32)
    first = ((16 - buf.ctypes.data % 16) % 16) // 4
    ui = buf.view(np.uint32)
    ui[first + _CONTEXT_INST] = _INVALID      # no instance entered yet (Embree 3)
    return buf, ui, first, buf.ctypes.data + 4 * first


@helper
def _put_address(ui, at, value):
    """A 64-bit address into two uint32 slots (little-endian, 8-byte aligned)."""
    ui[at] = np.uint32(value & 0xFFFFFFFF)
    ui[at + 1] = np.uint32(value >> 32)


@helper
def prepare_crossings(ui, r, address, capacity, record_hit):
    """Point both Embree versions' filtered contexts at the callback `record_hit` (its
    address) and at the list of up to `capacity` hits after them (crossings.py)."""
    listed = address + 4 * _LIST
    ui[r + _FILTER_CONTEXT] = 0                               # incoherent rays
    _put_address(ui, r + _FILTER_CONTEXT + 2, record_hit)
    ui[r + _FILTER_CONTEXT + 4] = _INVALID
    _put_address(ui, r + _FILTER_CONTEXT + _LIST_AT, listed)
    ui[r + _ARGUMENTS] = _INVOKE_ARGUMENT_FILTER
    ui[r + _ARGUMENTS + 1] = _INVALID                         # every feature
    _put_address(ui, r + _ARGUMENTS + 2, address + 4 * _QUERY_CONTEXT)
    _put_address(ui, r + _ARGUMENTS + 4, record_hit)
    _put_address(ui, r + _ARGUMENTS + 6, 0)
    ui[r + _QUERY_CONTEXT] = ui[r + _QUERY_CONTEXT + 1] = _INVALID
    _put_address(ui, r + _QUERY_CONTEXT + _LIST_AT, listed)
    ui[r + _LIST + 1] = capacity


@helper
def _listed_hit(r, k):
    """Where hit k of the crossings list starts, in the scratch array whose record is at r."""
    return r + _LIST + crossings.HEADER + crossings.STRIDE * k


@helper
def embree_crossings(scene, version, scale, buf, ui, r, address, o, d, i, tmax):
    """Every triangle on ray i before tmax, into the list after the record, in Embree's
    order: (how many, whether there were more than the list holds)."""
    _load_ray(buf, ui, r, o, d, i, tmax, scale)
    ui[r + _LIST] = 0
    if version == 3:
        _rtc_occluded1(scene, address + 4 * _FILTER_CONTEXT, address)
    else:
        _rtc_occluded1(scene, address, address + 4 * _ARGUMENTS)
    return np.int64(ui[r + _LIST]), buf[r + _TFAR] == -np.inf


@helper
def _load_ray(buf, ui, r, o, d, i, tfar, scale):
    """Ray i into the record, in the frame of Embree's copy of the meshes: its origin and
    length times `scale` (a power of two: exact), its direction as it is."""
    for k in range(3):
        buf[r + k] = np.float32(o[i, k] * scale)
        buf[r + 4 + k] = np.float32(d[i, k])
    buf[r + 3] = 0.0                # tnear
    buf[r + 7] = 0.0                # time
    buf[r + _TFAR] = np.float32(min(tfar * scale, _FAR))
    ui[r + _MASK] = _INVALID        # every geometry
    ui[r + _ID] = 0
    ui[r + _FLAGS] = 0


@helper
def embree_closest(scene, version, scale, buf, ui, r, address, o, d, i, tmax):
    """Ray i's closest triangle before tmax: (found, t, Embree geometry, primitive, u, v,
    the instance's geometry in the top-level scene or -1)."""
    _load_ray(buf, ui, r, o, d, i, tmax, scale)
    ui[r + _PRIM] = _INVALID
    ui[r + _GEOM] = _INVALID
    ui[r + _INST] = _INVALID
    if version == 3:
        _rtc_intersect1(scene, address + 4 * _CONTEXT, address)
    else:
        _rtc_intersect1(scene, address, 0)
    if ui[r + _GEOM] == _INVALID:
        return False, 0.0, 0, 0, 0.0, 0.0, -1
    inst = np.int64(-1) if ui[r + _INST] == _INVALID else np.int64(ui[r + _INST])
    return (True, np.float64(buf[r + _TFAR]) / scale, np.int64(ui[r + _GEOM]),
            np.int64(ui[r + _PRIM]), np.float64(buf[r + _U]), np.float64(buf[r + _V]), inst)


@helper
def embree_blocked(scene, version, scale, buf, ui, r, address, o, d, i, tmax):
    """Whether a triangle lies on ray i before tmax (Embree sets tfar to -inf)."""
    _load_ray(buf, ui, r, o, d, i, tmax, scale)
    if version == 3:
        _rtc_occluded1(scene, address + 4 * _CONTEXT, address)
    else:
        _rtc_occluded1(scene, address, 0)
    return buf[r + _TFAR] == -np.inf


@allocating
def closest(scene, version, scale, tri_offset, inst_geom0, inst_first, o, d, tmax, t, kind,
            index, instance, u, v, centers, radii, points, normals):
    """Nearest hits of a batch (Geometry.intersect): Embree's triangles, then the analytic
    shapes, into t, kind, index, instance, u, v. A hit inside an instance (Embree's instID,
    the instance's geometry in the top-level scene, from inst_geom0 on) gets the index of
    the triangle in its mesh, which starts at inst_first[instance], and the instance."""
    buf, ui, r, address = scratch()
    _closest(scene, version, scale, tri_offset, inst_geom0, inst_first, o, d, tmax, t, kind,
             index, instance, u, v, centers, radii, points, normals, buf, ui, r, address)


@kernel
def _closest(scene, version, scale, tri_offset, inst_geom0, inst_first, o, d, tmax, t, kind,
             index, instance, u, v, centers, radii, points, normals, buf, ui, r, address):
    for i in range(len(o)):
        t[i], kind[i], index[i], instance[i], u[i], v[i] = closest_one(
            scene, version, scale, tri_offset, inst_geom0, inst_first, o, d, i, tmax[i],
            centers, radii, points, normals, buf, ui, r, address)


@helper
def closest_one(scene, version, scale, tri_offset, inst_geom0, inst_first, o, d, i, tmax,
                centers, radii, points, normals, buf, ui, r, address):
    """Ray i's nearest hit before tmax: (t, kind, index, instance, u, v); t is inf where
    it meets nothing (geometry.closest_shape)."""
    t, kind, index, instance, u, v = tmax, MISS, np.int64(-1), np.int64(-1), 0.0, 0.0
    if scene != 0:
        found, th, geom, prim, uh, vh, top = embree_closest(scene, version, scale, buf, ui,
                                                            r, address, o, d, i, tmax)
        if found:
            t, kind, u, v = th, TRIANGLE, uh, vh
            index, instance = _triangle_index(tri_offset, inst_geom0, inst_first, geom, prim,
                                              top)
    t, kind, index = closest_shape(o, d, i, t, kind, index, centers, radii, points, normals)
    return t, kind, index, instance, u, v


@helper
def _triangle_index(tri_offset, inst_geom0, inst_first, geom, prim, top):
    """(index in the triangle arrays, instance or -1) of Embree's hit on primitive prim of
    geometry geom, inside the instance whose top-level geometry is `top` (or -1): an
    instance's triangles start at inst_first[instance], its mesh's at the piece geom."""
    if top < 0:
        return tri_offset[geom] + prim, np.int64(-1)
    instance = top - inst_geom0
    return inst_first[instance] + geom * _PIECE + prim, instance


@allocating
def occluded(scene, version, scale, o, d, tmax, blocked, centers, radii, points, normals):
    """True where something lies strictly between o and o + tmax·d (Geometry.occluded)."""
    buf, ui, r, address = scratch()
    _occluded(scene, version, scale, o, d, tmax, blocked, centers, radii, points, normals,
              buf, ui, r, address)


@kernel
def _occluded(scene, version, scale, o, d, tmax, blocked, centers, radii, points, normals,
              buf, ui, r, address):
    for i in range(len(o)):
        blocked[i] = scene != 0 and embree_blocked(scene, version, scale, buf, ui, r,
                                                   address, o, d, i, tmax[i])
    occluded_shapes(o, d, tmax, blocked, centers, radii, points, normals)


@allocating
def crossing_lists(scene, version, scale, o, d, tmax, capacity, record_hit):
    """What embree_crossings lists for each ray, as arrays (the binding's tests check it):
    (how many, whether more than `capacity`, and per hit t, primID, geomID, instID with
    -1 for none), hits in Embree's order."""
    buf, ui, r, address = scratch(capacity)
    prepare_crossings(ui, r, address, capacity, record_hit)
    n = len(o)
    count, full = np.zeros(n, np.int64), np.zeros(n, np.bool_)
    t = np.full((n, capacity), np.inf)
    ids = np.full((n, capacity, 3), -1, np.int64)
    for i in range(n):
        count[i], full[i] = embree_crossings(scene, version, scale, buf, ui, r, address, o,
                                             d, i, tmax[i])
        for k in range(count[i]):
            at = _listed_hit(r, k)
            t[i, k] = np.float64(buf[at + crossings.HIT_T]) / scale
            for j, field in enumerate((crossings.HIT_PRIM, crossings.HIT_GEOM,
                                       crossings.HIT_INST)):
                if ui[at + field] != _INVALID:
                    ids[i, k, j] = ui[at + field]
    return count, full, t, ids


@allocating
def transmittance(scene, version, scale, tri_offset, inst_geom0, inst_first, inst_arrays,
                  o_in, d_in, tmax, max_layers,
                  table, filtered, colour, ior, clear, stack,
                  verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh,
                  centers, radii, sphere_material, points, normals, plane_u, plane_v,
                  plane_material, sphere_id0, plane_id0, frame_table, epsilon,
                  volume, sigma_t, world, box, T, record_hit):
    """(N,3) share of light crossing o → o + tmax·d through clear surfaces, into T
    (Geometry.transmittance, which goes layer by layer over the rays still crossing; here
    each ray goes through all of its layers in turn, in _transmittance): each layer
    multiplies by table[material] or, when `filtered`, by colour[material] times 1 − F at
    each clear crossing, following each ray's media stack (media.ShadowFilter); a black
    one blocks, and so does still crossing layers after max_layers. With `volume`, each
    stretch also multiplies by exp(−σt·length) of the medium the ray's stack says it is in
    (medium `world` clipped to the scene's box), and the stack follows every clear
    crossing in either mode (wavefront/shadow_media.py). `record_hit`: the address of
    crossings.record_hit, which lists a ray's triangles in one traversal."""
    buf, ui, r, address = scratch(max_layers)
    prepare_crossings(ui, r, address, max_layers, record_hit)
    hit = (np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3)), np.zeros((1, 2)),
           np.empty(1, np.int32), np.empty(1, np.int32), np.empty((1, 3)), np.empty((1, 4)))
    _transmittance(scene, version, scale, tri_offset, inst_geom0, inst_first, inst_arrays,
                   o_in.copy(), d_in, tmax.copy(), max_layers, table, filtered, colour, ior,
                   clear, stack, verts, tris, face_n, smooth, vnormals, vuvs, tri_material,
                   tri_mesh, centers, radii, sphere_material, points, normals, plane_u,
                   plane_v, plane_material, sphere_id0, plane_id0, frame_table, epsilon,
                   volume, sigma_t, world, box, T, np.empty_like(stack), hit, buf, ui, r,
                   address)


@kernel
def _transmittance(scene, version, scale, tri_offset, inst_geom0, inst_first, inst_arrays,
                   o, d_in, remaining, max_layers, table, filtered, colour, ior, clear, stack,
                   verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh,
                   centers, radii, sphere_material, points, normals, plane_u, plane_v,
                   plane_material, sphere_id0, plane_id0, frame_table, epsilon,
                   volume, sigma_t, world, box, T, beyond, hit, buf, ui, r, address):
    """transmittance's loop, without allocating: o and remaining are the rays' own
    copies, moved past each crossing; `hit` holds one row of each shading-point array.
    A ray's triangles come from one traversal (embree_crossings), taken nearest first
    beyond the point the ray has reached; spheres and planes are found from there."""
    p, ng, ns, uv, material, object_id, side, frame = hit
    meshes = (verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh)
    shapes = (centers, radii, sphere_material, points, normals, plane_u, plane_v,
              plane_material, sphere_id0, plane_id0)
    out = (p, ng, ns, uv, material, object_id)
    for i in range(len(o)):
        T[i, 0] = T[i, 1] = T[i, 2] = 1.0
        listed, full = np.int64(0), False
        if scene != 0:
            listed, full = embree_crossings(scene, version, scale, buf, ui, r, address, o,
                                            d_in, i, remaining[i])
        if full:            # more triangles on the way than layers it may cross
            T[i, 0] = T[i, 1] = T[i, 2] = 0.0
            continue
        o0, o1, o2 = o[i, 0], o[i, 1], o[i, 2]
        length2 = d_in[i, 0] ** 2 + d_in[i, 1] ** 2 + d_in[i, 2] ** 2
        reached = 0.0       # how far along the ray the origin has moved, in t
        crossing = True
        for _ in range(max_layers):
            t, kind, index, inst, u, v, listed_t = _next_crossing(
                buf, ui, r, listed, reached, remaining[i], scale, tri_offset, inst_geom0,
                inst_first)
            t, kind, index = closest_shape(o, d_in, i, t, kind, index, centers, radii,
                                           points, normals)
            if kind == MISS:
                if volume:      # the last stretch, to the light
                    attenuate(T, i, sigma_t, medium_of(stack, i, world),
                              box_length(o, d_in, i, remaining[i], box))
                crossing = False
                break
            surface_of_hit(i, 0, t, kind, index, inst, u, v, o, d_in, inst_arrays, meshes,
                           shapes, False, out)
            if volume:          # the medium up to this surface
                attenuate(T, i, sigma_t, medium_of(stack, i, world),
                          box_length(o, d_in, i, t, box))
            _cross_layer(T, i, material[0], ng, d_in, filtered, volume, table, colour, ior,
                         clear, stack, beyond)
            cos = ng[0, 0] * d_in[i, 0] + ng[0, 1] * d_in[i, 1] + ng[0, 2] * d_in[i, 2]
            sign = 1.0 if cos >= 0 else -1.0            # spawn.leaving_side
            for c in range(3):
                side[0, c] = ng[0, c] * sign
                o[i, c] = p[0, c]
            for c in range(4):
                frame[0, c] = frame_table[object_id[0], c]
            offset_one(o, i, side, 0, 1.0, frame, epsilon)
            # A listed triangle at or behind the point reached is one the ray has crossed.
            # Past a listed triangle that is its own t (float32, as the others' are) and a
            # few float32 steps more, which also passes a coincident triangle (a shared
            # edge, a face touching another), as a fresh query from the moved origin would:
            # the offset's own part along the ray can even be negative, as each coordinate
            # moves by its own float32 steps.
            if kind == TRIANGLE:
                reached = listed_t * (1.0 + _SAME_T)
            else:
                reached = ((o[i, 0] - o0) * d_in[i, 0] + (o[i, 1] - o1) * d_in[i, 1]
                           + (o[i, 2] - o2) * d_in[i, 2]) / length2
            remaining[i] -= t
            if not (max(T[i, 0], T[i, 1], T[i, 2]) > 0 and remaining[i] > 0):
                crossing = False
                break
        if crossing:        # still crossing layers after max_layers: call it blocked
            T[i, 0] = T[i, 1] = T[i, 2] = 0.0


@helper
def _next_crossing(buf, ui, r, listed, reached, tmax, scale, tri_offset, inst_geom0,
                   inst_first):
    """The nearest of the `listed` triangles beyond `reached` (in t from the ray's first
    origin) and before tmax from there: (t from there, kind, index, instance, u, v, its t
    from the first origin), or a MISS at tmax."""
    best, best_t = -1, np.inf
    for k in range(listed):
        th = np.float64(buf[_listed_hit(r, k) + crossings.HIT_T]) / scale
        if reached < th < best_t:
            best, best_t = k, th
    if best < 0 or best_t - reached >= tmax:
        return tmax, MISS, np.int64(-1), np.int64(-1), 0.0, 0.0, np.inf
    at = _listed_hit(r, best)
    top = np.int64(-1) if ui[at + crossings.HIT_INST] == _INVALID else \
        np.int64(ui[at + crossings.HIT_INST])
    index, instance = _triangle_index(tri_offset, inst_geom0, inst_first,
                                      np.int64(ui[at + crossings.HIT_GEOM]),
                                      np.int64(ui[at + crossings.HIT_PRIM]), top)
    return (best_t - reached, TRIANGLE, index, instance,
            np.float64(buf[at + crossings.HIT_U]), np.float64(buf[at + crossings.HIT_V]),
            best_t)


@helper
def _cross_layer(T, i, mat, ng, d_in, filtered, volume, table, colour, ior, clear, stack,
                 beyond):
    """Ray i's share through the surface of material mat whose normal is ng[0]: its filter
    colour times 1 − F at a clear crossing when `filtered`, else the material's table
    entry; the media stack follows every clear crossing (wavefront/shadow_media.py)."""
    cos = ng[0, 0] * d_in[i, 0] + ng[0, 1] * d_in[i, 1] + ng[0, 2] * d_in[i, 2]
    if filtered:
        share = 1.0
        if clear[mat]:
            leaving = _cross(stack, i, mat, beyond)
            n_here = (ior[mat] if leaving and ior[mat] != PASS_THROUGH
                      else _top_ior(stack, i, ior))
            for c in range(stack.shape[1]):
                stack[i, c] = beyond[i, c]
            eta = _top_ior(stack, i, ior) / n_here
            share = 1.0 - fresnel(abs(cos), max(eta, 1.0 / eta), EXACT)
        for c in range(3):
            T[i, c] *= colour[mat, c] * share
    else:
        for c in range(3):
            T[i, c] *= table[mat, c]
        if volume and clear[mat]:
            _cross(stack, i, mat, beyond)
            for c in range(stack.shape[1]):
                stack[i, c] = beyond[i, c]
