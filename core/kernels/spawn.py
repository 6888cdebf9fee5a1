"""Reflection and refraction rays of a bounce (the integrator's spawn stage compiled):
the Fresnel split at clear surfaces and dielectric layers, the GGX lobe's rays of rough
ones (core/kernels/glossy.py), the stack of media each ray is in, the throughput
cutoff, and the offset origins of the new rays."""
import math

from ..wavefront.media import EMPTY, PASS_THROUGH
from ..wavefront.rays import Branch, RayKind
from . import helper, kernel
from .fresnel import _cos_t, fresnel
from .geometry import offset_one
from .glossy import child_key, lobe_uniforms, shadowing_over_masking, visible_normal
from .microfacet import albedos, compensation

DIRECT = int(Branch.DIRECT)
# A reflection ray's kind and the branch it starts are the same number, and so are a
# refraction ray's: `emit` writes REFLECTION + 0 or + 1 for both.
assert int(RayKind.REFLECTION) == int(Branch.REFLECTION) == 1
assert int(RayKind.REFRACTION) == int(Branch.REFRACTION) == 2
REFLECTION = int(RayKind.REFLECTION)
GLOSSY = int(RayKind.GLOSSY)


@helper
def _top_ior(stack, i, ior):
    """The innermost index on ray i's stack, skipping boundaries without a surface
    (media.PASS_THROUGH); air below all."""
    for k in range(stack.shape[1] - 1, -1, -1):
        m = stack[i, k]
        if m != EMPTY and ior[m] != PASS_THROUGH:
            return ior[m]
    return 1.0


@helper
def _cross(stack, i, m, beyond):
    """Write the stack beyond a surface of material m into beyond[i]; True if leaving m."""
    size = stack.shape[1]      # media.DEPTH, the slots of a stack
    last = -1
    depth = 0
    for k in range(size):
        if stack[i, k] == m:
            last = k
        depth += stack[i, k] != EMPTY
    if last >= 0:       # leaving: drop the innermost m, close the gap
        j = 0
        for k in range(size):
            if k != last:
                beyond[i, j] = stack[i, k]
                j += 1
        beyond[i, size - 1] = EMPTY
        return True
    if depth >= size:   # entering a full stack: the outermost medium drops off
        for k in range(size - 1):
            beyond[i, k] = stack[i, k + 1]
        beyond[i, size - 1] = m
    else:
        for k in range(size):
            beyond[i, k] = stack[i, k]
        beyond[i, depth] = m
    return False


@helper
def _reflect(d, i, n, j, sign, out, s):
    c = 2.0 * sign * (d[i, 0] * n[j, 0] + d[i, 1] * n[j, 1] + d[i, 2] * n[j, 2])
    for k in range(3):
        out[s, k] = d[i, k] - c * (sign * n[j, k])


@helper
def _refract(d, i, n, j, eta, out, s):
    cos_i = -(d[i, 0] * n[j, 0] + d[i, 1] * n[j, 1] + d[i, 2] * n[j, 2])
    a, b = 1.0 / eta, cos_i / eta - _cos_t(cos_i, eta)
    x, y, z = d[i, 0] * a + b * n[j, 0], d[i, 1] * a + b * n[j, 1], d[i, 2] * a + b * n[j, 2]
    length = math.sqrt(x * x + y * y + z * z)
    length = length if length > 0 else 1.0
    out[s, 0], out[s, 1], out[s, 2] = x / length, y / length, z / length


@helper
def _dot3(a, i, b, j):
    return a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@helper
def _trapped(d, i, ns, ng, cos_i, eta):
    """scatter.trapped_by_the_flat_surface for hit i: the refracted ray about ns would
    leave on the wrong side of ng, and ng reflects totally."""
    a, b = 1.0 / eta, cos_i / eta - _cos_t(cos_i, eta)
    wrong_side = a * _dot3(d, i, ng, i) + b * _dot3(ns, i, ng, i) >= 0
    cos_g = min(max(-_dot3(d, i, ng, i), 0.0), 1.0)
    return wrong_side and (1.0 - cos_g * cos_g) > eta * eta


@helper
def _lobe_count(w, i, glossy_samples):
    """glossy.lobe_counts for one rough hit."""
    top = max(max(w[i, 0], w[i, 1]), w[i, 2])
    return min(max(int(math.ceil(glossy_samples * top)), 1), glossy_samples)


@kernel
def split(d, beta, depth, stack, p, ng, ns, material, reflect, fresnel_reflect, transmit, ior,
          clear, alpha, max_depth, refraction, fresnel_model, cutoff, glossy_samples,
          w_r, w_t, eta, beyond, count_r, count_t):
    """Per hit: the reflected and refracted throughput (w_r, w_t, zero below the cutoff),
    η across the surface, the media beyond it and how many rays each lobe sends (count_r,
    count_t). Returns the numbers of reflection and refraction rays."""
    n_r = n_t = 0
    for i in range(len(d)):
        m = material[i]
        deeper = depth[i] < max_depth
        cos_i = min(max(-_dot3(d, i, ns, i), 0.0), 1.0)
        eta[i] = ior[m] / _top_ior(stack, i, ior)
        layered = fresnel_reflect[m, 0] > 0 or fresnel_reflect[m, 1] > 0 or \
            fresnel_reflect[m, 2] > 0
        F_layer = fresnel(cos_i, eta[i], fresnel_model) if layered else 0.0
        for k in range(3):
            w_r[i, k] = (reflect[m, k] + fresnel_reflect[m, k] * F_layer) * deeper
            w_t[i, k] = 0.0
        if refraction and clear[m]:
            leaving = _cross(stack, i, m, beyond)
            n_here = ior[m] if leaving and ior[m] != PASS_THROUGH else _top_ior(stack, i, ior)
            eta[i] = _top_ior(beyond, i, ior) / n_here
            F = 1.0 if _trapped(d, i, ns, ng, cos_i, eta[i]) else \
                fresnel(cos_i, eta[i], fresnel_model)
            # Between media of one index nothing bends or reflects: such a crossing is
            # no bounce (an IOR-1 object is invisible at any depth).
            goes_on = deeper or eta[i] == 1.0
            tir = (1.0 - cos_i * cos_i) > eta[i] * eta[i]
            for k in range(3):
                w_r[i, k] += transmit[m, k] * (F * deeper)
                w_t[i, k] = 0.0 if tir else transmit[m, k] * ((1.0 - F) * goes_on)
        keep_r = keep_t = False
        for k in range(3):
            w_r[i, k] *= beta[i, k]
            w_t[i, k] *= beta[i, k]
            keep_r = keep_r or w_r[i, k] > cutoff
            keep_t = keep_t or w_t[i, k] > cutoff
        if not keep_r:
            w_r[i, 0] = w_r[i, 1] = w_r[i, 2] = 0.0
        if not keep_t:
            w_t[i, 0] = w_t[i, 1] = w_t[i, 2] = 0.0
        rough = alpha[m] > 0
        count_r[i] = 0 if not keep_r else (_lobe_count(w_r, i, glossy_samples) if rough else 1)
        count_t[i] = 0 if not keep_t else (
            _lobe_count(w_t, i, glossy_samples) if rough and eta[i] != 1.0 else 1)
        n_r += count_r[i]
        n_t += count_t[i]
    return n_r, n_t


@kernel
def _child(branch, kind):
    return kind if branch == DIRECT else branch


@helper
def _rough_ray(d, i, ns, ng, m, pass_, j, count, key, salts, depth, beta, reflect,
               fresnel_reflect, transmit, clear, refraction, alpha, fss, eta, fresnel_model,
               dir_, w_out, s):
    """Sample j of a rough lobe: its direction and weight into dir_[s], w_out[s], and its
    key; returns (key, valid)."""
    child = child_key(key[i], j)
    u1, u2 = lobe_uniforms(child, j, count, salts[depth[i], 0], salts[depth[i], 1])
    a = alpha[m]
    wx, wy, wz = -d[i, 0], -d[i, 1], -d[i, 2]
    mx, my, mz = visible_normal(wx, wy, wz, ns[i, 0], ns[i, 1], ns[i, 2], a, u1, u2)
    cos_m = min(max(wx * mx + wy * my + wz * mz, 0.0), 1.0)
    cos_o = wx * ns[i, 0] + wy * ns[i, 1] + wz * ns[i, 2]
    # The microfacet normal waits in dir_[s], which reflecting or refracting about it
    # overwrites (both read all of it first).
    dir_[s, 0], dir_[s, 1], dir_[s, 2] = mx, my, mz
    glass = refraction and clear[m]
    if pass_ == 0:
        _reflect(d, i, dir_, s, 1.0, dir_, s)
        fw_any = False
        for k in range(3):
            fw_any = fw_any or fresnel_reflect[m, k] + transmit[m, k] * glass > 0
        F = fresnel(cos_m, eta[i], fresnel_model) if fw_any else 0.0
        g = shadowing_over_masking(cos_o, _dot3(dir_, s, ns, i), a) / count
        E = E_avg = 1.0
        if fss[m, 0] >= 0 or fss[m, 1] >= 0 or fss[m, 2] >= 0:
            E, E_avg = albedos(cos_o, a)
        for k in range(3):
            fw = fresnel_reflect[m, k] + (transmit[m, k] if glass else 0.0)
            share = (reflect[m, k] + fw * F) * compensation(E, E_avg, fss[m, k])
            w_out[s, k] = beta[i, k] * share * g
        valid = _dot3(dir_, s, ng, i) > 0 and _dot3(dir_, s, ns, i) > 0
    else:
        _refract(d, i, dir_, s, eta[i], dir_, s)
        F = fresnel(cos_m, eta[i], fresnel_model)
        g = shadowing_over_masking(cos_o, _dot3(dir_, s, ns, i), a) / count
        for k in range(3):
            w_out[s, k] = beta[i, k] * transmit[m, k] * ((1.0 - F) * g)
        tir = (1.0 - cos_m * cos_m) > eta[i] * eta[i]
        valid = _dot3(dir_, s, ng, i) < 0 and _dot3(dir_, s, ns, i) < 0 and not tir
    return child, valid


@kernel
def emit(d, p, ng, ns, sample, key, depth, branch, stack, w_r, w_t, eta, beyond, count_r,
         count_t, material, beta_in, reflect, fresnel_reflect, transmit, clear, refraction,
         alpha, fss, fresnel_model, salts, frames, epsilon, o, dir_, beta, sample_out,
         key_out, depth_out, branch_out, kind_out, stack_out):
    """Write the reflection rays, then the refraction rays, that `split` counted; a rough
    lobe's samples that leave on the wrong side of the surface are dropped. Returns how
    many rays were written."""
    s = 0
    for pass_ in range(2):
        for i in range(len(d)):
            w = w_r if pass_ == 0 else w_t
            count = count_r[i] if pass_ == 0 else count_t[i]
            m = material[i]
            rough = alpha[m] > 0 and not (pass_ == 1 and eta[i] == 1.0)
            for j in range(count):
                if rough:
                    k_out, valid = _rough_ray(
                        d, i, ns, ng, m, pass_, j, count, key, salts, depth, beta_in,
                        reflect, fresnel_reflect, transmit, clear, refraction, alpha, fss,
                        eta, fresnel_model, dir_, beta, s)
                    if not valid:
                        continue
                    key_out[s] = k_out
                    kind_out[s] = GLOSSY
                else:
                    _smooth_ray(d, i, ns, ng, eta, pass_, dir_, s)
                    for k in range(3):
                        beta[s, k] = w[i, k]
                    key_out[s] = key[i]
                    kind_out[s] = REFLECTION + pass_
                if pass_ == 0:
                    sign = 1.0
                    depth_out[s] = depth[i] + 1
                    for k in range(stack.shape[1]):
                        stack_out[s, k] = stack[i, k]
                else:
                    sign = -1.0
                    depth_out[s] = depth[i] + (eta[i] != 1.0)
                    for k in range(stack.shape[1]):
                        stack_out[s, k] = beyond[i, k]
                for k in range(3):
                    o[s, k] = p[i, k]
                # in the units of the object's frame (no underflow in tiny scenes)
                offset_one(o, s, ng, i, sign, frames, epsilon)
                sample_out[s] = sample[i]
                branch_out[s] = _child(branch[i], REFLECTION + pass_)
                s += 1
    return s


@helper
def _smooth_ray(d, i, ns, ng, eta, pass_, dir_, s):
    """The one mirror or refracted direction of a smooth lobe into dir_[s]."""
    if pass_ == 0:
        _reflect(d, i, ns, i, 1.0, dir_, s)
        # A shading normal may tilt the mirror ray under the surface.
        if _dot3(dir_, s, ng, i) <= 0:
            _reflect(d, i, ng, i, 1.0, dir_, s)
    else:
        _refract(d, i, ns, i, eta[i], dir_, s)
        if _dot3(dir_, s, ng, i) >= 0:      # must cross the geometric surface
            _refract(d, i, ng, i, eta[i], dir_, s)
