"""Reflection and refraction rays of a bounce (the integrator's spawn stage compiled):
the Fresnel split at clear surfaces, the stack of media each ray is in, the throughput
cutoff, and the offset origins of the new rays."""
import math

from ..media import EMPTY
from ..rays import Branch, RayKind
from . import helper, kernel
from .geometry import offset_one

EXACT, SCHLICK = 0, 1
DIRECT = int(Branch.DIRECT)
# A reflection ray's kind and the branch it starts are the same number, and so are a
# refraction ray's: `emit` writes REFLECTION + 0 or + 1 for both.
assert int(RayKind.REFLECTION) == int(Branch.REFLECTION) == 1
assert int(RayKind.REFRACTION) == int(Branch.REFRACTION) == 2
REFLECTION = int(RayKind.REFLECTION)


@helper
def _top_ior(stack, i, ior):
    depth = 0
    for k in range(stack.shape[1]):
        depth += stack[i, k] != EMPTY
    return ior[stack[i, depth - 1]] if depth > 0 else 1.0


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


@kernel
def _cos_t(cos_i, eta):
    sin2_t = (1.0 - cos_i * cos_i) / (eta * eta)
    return math.sqrt(max(1.0 - sin2_t, 0.0))


@kernel
def fresnel(cos_i, eta, model):
    """Unpolarised dielectric reflectance (optics.fresnel_dielectric / fresnel_schlick)."""
    cos_i = min(max(cos_i, 0.0), 1.0)
    if (1.0 - cos_i * cos_i) > eta * eta:
        return 1.0
    if model == SCHLICK:
        r0 = ((eta - 1.0) / (eta + 1.0)) ** 2
        c = _cos_t(cos_i, eta) if eta < 1.0 else cos_i
        return r0 + (1.0 - r0) * (1.0 - c) ** 5
    if eta == 1.0:
        return 0.0      # no interface, even at grazing incidence
    cos_t = _cos_t(cos_i, eta)
    r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    f = 0.5 * (r_s * r_s + r_p * r_p)
    return 1.0 if math.isnan(f) else f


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


@kernel
def split(d, beta, depth, stack, p, ng, ns, material, reflect, transmit, ior, clear,
          max_depth, refraction, fresnel_model, cutoff, w_r, w_t, eta, beyond):
    """Per hit: the reflected and refracted throughput (w_r, w_t, zero below the cutoff),
    η across the surface and the media beyond it. Returns the counts of each."""
    n_r = n_t = 0
    for i in range(len(d)):
        m = material[i]
        deeper = depth[i] < max_depth
        for k in range(3):
            w_r[i, k] = reflect[m, k] * deeper
            w_t[i, k] = 0.0
        eta[i] = 1.0
        if refraction and clear[m]:
            leaving = _cross(stack, i, m, beyond)
            n_here = ior[m] if leaving else _top_ior(stack, i, ior)
            eta[i] = _top_ior(beyond, i, ior) / n_here
            cos_i = min(max(-_dot3(d, i, ns, i), 0.0), 1.0)
            F = fresnel(cos_i, eta[i], fresnel_model)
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
        n_r += keep_r
        n_t += keep_t
    return n_r, n_t


@kernel
def _child(branch, kind):
    return kind if branch == DIRECT else branch


@kernel
def emit(d, p, ng, ns, sample, key, depth, branch, stack, w_r, w_t, eta, beyond, scale,
         epsilon, o, dir_, beta, sample_out, key_out, depth_out, branch_out, kind_out,
         stack_out):
    """Write the reflection rays, then the refraction rays, that `split` kept."""
    s = 0
    for pass_ in range(2):
        for i in range(len(d)):
            w = w_r if pass_ == 0 else w_t
            if w[i, 0] == 0.0 and w[i, 1] == 0.0 and w[i, 2] == 0.0:
                continue
            if pass_ == 0:
                _reflect(d, i, ns, i, 1.0, dir_, s)
                # A shading normal may tilt the mirror ray under the surface.
                if _dot3(dir_, s, ng, i) <= 0:
                    _reflect(d, i, ng, i, 1.0, dir_, s)
                sign = 1.0
                depth_out[s] = depth[i] + 1
                for k in range(stack.shape[1]):
                    stack_out[s, k] = stack[i, k]
            else:
                _refract(d, i, ns, i, eta[i], dir_, s)
                if _dot3(dir_, s, ng, i) >= 0:      # must cross the geometric surface
                    _refract(d, i, ng, i, eta[i], dir_, s)
                sign = -1.0
                depth_out[s] = depth[i] + (eta[i] != 1.0)
                for k in range(stack.shape[1]):
                    stack_out[s, k] = beyond[i, k]
            for k in range(3):
                o[s, k] = p[i, k]
                beta[s, k] = w[i, k]
            offset_one(o, s, ng, i, sign, scale, epsilon)
            sample_out[s] = sample[i]
            key_out[s] = key[i]
            branch_out[s] = _child(branch[i], REFLECTION + pass_)
            kind_out[s] = REFLECTION + pass_
            s += 1
    return s
