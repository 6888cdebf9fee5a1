"""Rays traced from inside the kernels: Embree's rtcIntersect1 and rtcOccluded1 on the
scene core/embree/library.py built (a NativeScene), then the analytic shapes, as
core/reference/accel.py's Geometry does with batches; and shadows through any number of
clear layers in one call (Geometry.transmittance).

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
from . import allocating, helper, kernel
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
_PIECE = np.int64(BVH_PIECE)    # triangles per Embree geometry of one mesh (core/embree/bvh.py)


@helper
def scratch():
    """One 16-byte-aligned RTCRayHit and a zeroed Embree 3 context in one float32 array:
    (floats, the same memory as uint32, first float of the record, its address)."""
    buf = np.zeros(64, np.float32)
    first = ((16 - buf.ctypes.data % 16) % 16) // 4
    ui = buf.view(np.uint32)
    ui[first + _CONTEXT_INST] = _INVALID      # no instance entered yet (Embree 3)
    return buf, ui, first, buf.ctypes.data + 4 * first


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
            if top < 0:
                index = tri_offset[geom] + prim
            else:
                instance = top - inst_geom0
                index = inst_first[instance] + geom * _PIECE + prim
    t, kind, index = closest_shape(o, d, i, t, kind, index, centers, radii, points, normals)
    return t, kind, index, instance, u, v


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
def transmittance(scene, version, scale, tri_offset, inst_geom0, inst_first, inst_arrays,
                  o_in, d_in, tmax, max_layers,
                  table, filtered, colour, ior, clear, stack,
                  verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh,
                  centers, radii, sphere_material, points, normals, plane_u, plane_v,
                  plane_material, sphere_id0, plane_id0, frame_table, epsilon,
                  volume, sigma_t, world, box, T):
    """(N,3) share of light crossing o → o + tmax·d through clear surfaces, into T
    (Geometry.transmittance, which goes layer by layer over the rays still crossing; here
    each ray goes through all of its layers in turn, in _transmittance): each layer
    multiplies by table[material] or, when `filtered`, by colour[material] times 1 − F at
    each clear crossing, following each ray's media stack (media.ShadowFilter); a black
    one blocks, and so does still crossing layers after max_layers. With `volume`, each
    stretch also multiplies by exp(−σt·length) of the medium the ray's stack says it is in
    (medium `world` clipped to the scene's box), and the stack follows every clear
    crossing in either mode (wavefront/shadow_media.py)."""
    buf, ui, r, address = scratch()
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
    copies, moved past each crossing; `hit` holds one row of each shading-point array."""
    p, ng, ns, uv, material, object_id, side, frame = hit
    meshes = (verts, tris, face_n, smooth, vnormals, vuvs, tri_material, tri_mesh)
    shapes = (centers, radii, sphere_material, points, normals, plane_u, plane_v,
              plane_material, sphere_id0, plane_id0)
    out = (p, ng, ns, uv, material, object_id)
    for i in range(len(o)):
        T[i, 0] = T[i, 1] = T[i, 2] = 1.0
        crossing = True
        for _ in range(max_layers):
            t, kind, index, inst, u, v = closest_one(
                scene, version, scale, tri_offset, inst_geom0, inst_first, o, d_in, i,
                remaining[i], centers, radii, points, normals, buf, ui, r, address)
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
            remaining[i] -= t
            if not (max(T[i, 0], T[i, 1], T[i, 2]) > 0 and remaining[i] > 0):
                crossing = False
                break
        if crossing:        # still crossing layers after max_layers: call it blocked
            T[i, 0] = T[i, 1] = T[i, 2] = 0.0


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
