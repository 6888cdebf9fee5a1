"""Perturbed shading normals: Blender's Normal Map (tangent space) and Bump nodes, the NumPy
reference (core/kernels/bump.py is the compiled one).

Both need the surface's texture-space derivatives dp/du and dp/dv, taken per triangle from
its corners' positions and UVs (what MikkTSpace gives to first order). A Normal Map turns its
colour into a direction in the frame (T, B, N), T being dp/du made orthogonal to the shading
normal; a Bump differentiates its height program in UV space and applies Cycles' node_bump
formula with those derivatives in place of Cycles' screen-space ones (docs/blender-mapping.md).
Only triangle hits are perturbed; spheres, planes and triangles without usable UVs keep
their normal."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arrays import rows
from ..nodes import ShaderProgram
from ..optics import dot
from ..scene.perturbation import Bump, NormalMap
from .accel import TRIANGLE

# The finite-difference step of Bump, in UV units: small against a texel of any image
# a scene would use (a 4k image's texel is 2.4e-4), large against float64 rounding.
BUMP_STEP = 1e-5
# How far in front of the viewer a perturbed normal must stay (cosine): Cycles bends a
# normal that faces away back towards the viewer (ensure_valid_reflection) rather than
# shading the back of the surface.
MIN_FACING = 1e-3


def triangle_derivatives(vertices, triangles, uvs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dp/du, dp/dv and the unnormalised winding normal of each triangle; zero derivatives
    where the UVs are degenerate (no frame: the normal is left alone there)."""
    if len(triangles) == 0:
        empty = np.zeros((0, 3))
        return empty, empty, empty
    p0, p1, p2 = (vertices[triangles[:, k]] for k in range(3))
    t0, t1, t2 = (uvs[triangles[:, k]] for k in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    usable = np.abs(det) > 1e-14
    inv = np.where(usable, 1.0 / np.where(usable, det, 1.0), 0.0)[:, None]
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    return dpdu, dpdv, np.cross(e1, e2)


def _normalize_or(v, fallback):
    length = np.sqrt(dot(v, v))
    ok = (length > 1e-12) & np.isfinite(length)
    return np.where(ok[:, None], v / np.where(ok, length, 1.0)[:, None], fallback)


def keep_facing(n, ns, wo):
    """Bend normals facing away from the viewer back to just in front of it (as Cycles'
    ensure_valid_reflection does, to first order); the unperturbed ns where that fails."""
    cos = dot(n, wo)
    bent = n + (MIN_FACING - cos)[:, None] * wo
    n = np.where((cos < MIN_FACING)[:, None], _normalize_or(bent, ns), n)
    return _normalize_or(n, ns)


def normal_map_normals(color, strength, ns, wo, dpdu, dpdv, facing):
    """Cycles' svm_node_normal_map (tangent space) in the frame of the faced shading normal
    ns; `facing` is +1 where ns is the mesh's own side, -1 where it was flipped."""
    t = dpdu - dot(dpdu, ns)[:, None] * ns
    t = _normalize_or(t, np.zeros_like(t))
    b_dir = np.cross(ns, t)
    b = np.where((dot(b_dir, dpdv) < 0)[:, None], -b_dir, b_dir)
    c = 2.0 * color - 1.0
    # The map's tangent components belong to the mesh's own side: mirrored on the back.
    mapped = facing[:, None] * (c[:, :1] * t + c[:, 1:2] * b) + c[:, 2:3] * ns
    n = _normalize_or(mapped, ns)
    if strength != 1.0:
        n = _normalize_or(ns + (n - ns) * strength, ns)
    has_frame = dot(t, t) > 0
    return keep_facing(np.where(has_frame[:, None], n, ns), ns, wo)


def bump_normals(heights, step, bump: Bump, ns, wo, dpdu, dpdv):
    """Cycles' svm_node_bump with dP/dx, dP/dy = dp/du·step, dp/dv·step; `heights` (N, 3)
    holds h(uv), h(uv + (step, 0)), h(uv + (0, step))."""
    dx, dy = dpdu * step, dpdv * step
    rx = np.cross(dy, ns)
    ry = np.cross(ns, dx)
    det = dot(dx, rx)
    surfgrad = (heights[:, 1] - heights[:, 0])[:, None] * rx + \
        (heights[:, 2] - heights[:, 0])[:, None] * ry
    n = np.abs(det)[:, None] * ns - bump.signed_distance * np.sign(det)[:, None] * surfgrad
    n = _normalize_or(n, ns)
    n = _normalize_or(bump.strength * n + (1.0 - bump.strength) * ns, ns)
    has_frame = np.abs(det) > 0
    return keep_facing(np.where(has_frame[:, None], n, ns), ns, wo)


def uv_frames(table, geometry):
    """Per-triangle derivatives when some material perturbs its normal, else None."""
    if not table.perturbations:
        return None
    return triangle_derivatives(geometry.vertices, geometry.triangles, geometry.vertex_uvs)


def _instance_frames(dpdu, dpdv, winding, instance, inst_arrays):
    """Triangle frames of hits on instances moved into the world: tangents by the linear
    part of the instance's matrix, the winding normal by its inverse transpose."""
    if instance is None or inst_arrays is None or not (instance >= 0).any():
        return dpdu, dpdv, winding
    on = np.flatnonzero(instance >= 0)
    k = instance[on]
    linear, normal = inst_arrays[0][k, :, :3], inst_arrays[1][k]
    dpdu, dpdv, winding = dpdu.copy(), dpdv.copy(), winding.copy()
    dpdu[on] = np.einsum("kij,kj->ki", linear, dpdu[on])
    dpdv[on] = np.einsum("kij,kj->ki", linear, dpdv[on])
    w = np.einsum("kij,kj->ki", normal, winding[on])
    winding[on] = w / np.maximum(np.linalg.norm(w, axis=1, keepdims=True), 1e-300)
    return dpdu, dpdv, winding


def perturb_normals(table, frames, hits, sp_arrays, attribute, ops,
                    inst_arrays=None) -> None:
    """Replace (in place) the shading normals of hits whose material has a Normal Map or a
    Bump. `sp_arrays` is (p, uv, ng, ns, wo, material); `ops` the back end's evaluate,
    normal_map and bump functions (NUMPY_OPS here, core/kernels/compiled.py's for Numba);
    `inst_arrays` the instances' matrices where the geometry keeps instances."""
    p, uv, ng, ns, wo, material = sp_arrays
    for i, perturbation in table.perturbations:
        sel = np.flatnonzero((material == i) & (hits.kind == TRIANGLE))
        if not len(sel):
            continue
        prim = hits.index[sel]
        dpdu, dpdv, winding = (rows(a, prim) for a in frames)
        if hits.instance is not None:     # a back end that keeps instances
            dpdu, dpdv, winding = _instance_frames(dpdu, dpdv, winding, hits.instance[sel],
                                                   inst_arrays)
        attr = None if attribute is None else rows(attribute, sel)
        where = (rows(uv, sel), rows(p, sel), rows(ns, sel), attr)
        if isinstance(perturbation, NormalMap):
            facing = np.where(dot(winding, rows(ng, sel)) < 0, -1.0, 1.0)
            color = _colour_at(perturbation.color, where, ops)
            ns[sel] = ops.normal_map(color, perturbation.strength, where[2], rows(wo, sel),
                                     dpdu, dpdv, facing)
        else:
            heights = _heights_around(perturbation.height, where, dpdu, dpdv, ops)
            ns[sel] = ops.bump(heights, BUMP_STEP, perturbation, where[2], rows(wo, sel),
                               dpdu, dpdv)


def _colour_at(color, where, ops):
    if isinstance(color, ShaderProgram):
        return ops.evaluate(color, *where)
    return np.tile(color, (len(where[0]), 1))


def _heights_around(program, where, dpdu, dpdv, ops):
    """h at each hit and one BUMP_STEP along u and along v (the position moved with it)."""
    uv, p, n, attr = where
    columns = []
    for du, dv in ((0.0, 0.0), (BUMP_STEP, 0.0), (0.0, BUMP_STEP)):
        moved_uv = uv + np.array([du, dv])
        moved_p = p + du * dpdu + dv * dpdv
        columns.append(ops.evaluate(program, moved_uv, moved_p, n, attr)[:, 0])
    return np.column_stack(columns)


@dataclass(frozen=True)
class PerturbOps:
    evaluate: object
    normal_map: object
    bump: object


NUMPY_OPS = PerturbOps(lambda program, uv, p, n, attr: program.lookup_hits(uv, p, n, attr),
                       normal_map_normals, bump_normals)
