"""Every triangle a shadow segment crosses, from one Embree traversal.

A filtered glass shadow goes through its layers in order, and used to ask Embree for the
nearest hit again from each layer: every layer a traversal from the BVH's root (about
90 ns each on the glass stack). Here one rtcOccluded1 call walks the segment once: Embree
hands each hit it finds to `record_hit` (a C callback, Numba's cfunc), which writes it
into a list and rejects it, so the traversal goes on to the end of the segment. The hits
come in Embree's order, not the ray's; trace.py takes them nearest first. A list that
fills up accepts the next hit, and the query then says "blocked": more layers than the
caller would cross.

Where the callback finds its list: after the query context. Embree 4 passes it the
RTCRayQueryContext of the call's RTCOccludedArguments, Embree 3 the RTCIntersectContext
the call was given, whose filter field names the callback (and the scene must be built with
library.SCENE_FLAG_CONTEXT_FILTER). HIT_LIST_AT bytes into either context, where neither
Embree reads (both contexts are at most 32 bytes with up to four instance levels), lies the
address of the list.

The list, floats from its first: [count, capacity] as uint32, then per hit six values:
t (Embree's frame), u, v as float32, then primID, geomID, instID as uint32.
"""
import numpy as np
from numba import carray, cfunc, types
from numba.core import cgutils
from numba.extending import intrinsic

HIT_LIST_AT = 32                # bytes after the context: the list's address (int64)
HEADER, STRIDE = 2, 6           # list floats: count and capacity, then six per hit
HIT_T, HIT_U, HIT_V, HIT_PRIM, HIT_GEOM, HIT_INST = range(STRIDE)
# RTCFilterFunctionNArguments: valid, geometryUserPtr, context, ray, hit (pointers), N.
_VALID, _CONTEXT, _RAY, _HIT = 0, 2, 3, 4
_RAY_TFAR = 8                   # RTCRay's tfar float: the hit's distance in a filter
# RTCHitN with N = 1: Ng (3 floats), u, v, primID, geomID, instID[0].
_HU, _HV, _HPRIM, _HGEOM, _HINST = 3, 4, 5, 6, 7


@intrinsic
def _pointer(typingctx, address):
    """The integer `address` as a void pointer, for numba.carray."""
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)
    return types.voidptr(types.intp), codegen


@cfunc(types.void(types.voidptr), cache=True, nopython=True, error_model="numpy")
def record_hit(args):
    """Embree's filter callback (RTCFilterFunctionN, one ray): the hit into the list after
    the context, and rejected, unless the list is full."""
    fields = carray(args, 5, np.int64)
    at = carray(_pointer(fields[_CONTEXT] + HIT_LIST_AT), 1, np.int64)[0]
    head = carray(_pointer(at), HEADER, np.uint32)
    n = head[0]
    if n >= head[1]:
        return              # left valid: the query stops there, blocked
    size = HEADER + STRIDE * (n + 1)
    out_f = carray(_pointer(at), size, np.float32)
    out_u = carray(_pointer(at), size, np.uint32)
    hit_f = carray(_pointer(fields[_HIT]), 8, np.float32)
    hit_u = carray(_pointer(fields[_HIT]), 8, np.uint32)
    k = HEADER + STRIDE * n
    out_f[k + HIT_T] = carray(_pointer(fields[_RAY]), 9, np.float32)[_RAY_TFAR]
    out_f[k + HIT_U] = hit_f[_HU]
    out_f[k + HIT_V] = hit_f[_HV]
    out_u[k + HIT_PRIM] = hit_u[_HPRIM]
    out_u[k + HIT_GEOM] = hit_u[_HGEOM]
    out_u[k + HIT_INST] = hit_u[_HINST]
    head[0] = n + 1
    carray(_pointer(fields[_VALID]), 1, np.int32)[0] = 0     # rejected: traverse on


RECORD_HIT = record_hit.address     # handed to the kernels as an integer
