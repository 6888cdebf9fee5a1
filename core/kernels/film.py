"""Per-sample radiance and ray counts, and the adaptive disagreement test (core/wavefront/samples.py
compiled)."""
import numpy as np

from . import allocating, kernel


@kernel
def add_radiance(L, n, sample, branch, value):
    """L[(branch·n + sample)] += value, row by row: samples repeat within a batch."""
    for i in range(len(sample)):
        row = branch[i] * n + sample[i]
        for k in range(3):
            L[row, k] += value[i, k]


@kernel
def add_world(L, n, sample, branch, beta, found, world):
    """Escaped rays add the world colour times their throughput."""
    for i in range(len(sample)):
        if not found[i]:
            row = branch[i] * n + sample[i]
            for k in range(3):
                L[row, k] += beta[i, k] * world[k]


@kernel
def count_rays(rays, sample):
    for i in range(len(sample)):
        rays[sample[i]] += 1.0


@allocating
def disagreement(L, identity, n, spp, threshold):
    """Pixels whose samples differ by more than threshold in a channel (clipped to [0, 1])
    or saw different objects."""
    pixels = n // spp
    out = np.zeros(pixels, np.bool_)
    for px in range(pixels):
        first = px * spp
        for k in range(3):
            lo, hi = np.inf, -np.inf
            for j in range(spp):
                s = first + j
                v = min(max(L[s, k] + L[n + s, k] + L[2 * n + s, k], 0.0), 1.0)
                lo, hi = min(lo, v), max(hi, v)
            if hi - lo > threshold:
                out[px] = True
        for j in range(spp):
            if identity[first + j] != identity[first]:
                out[px] = True
    return out


@kernel
def add_emitted(L, n, sample, branch, beta, material, albedo, emission, ambient,
                ambient_is_albedo, world):
    """Emission, plus ambient (the albedo unless set) times the world, times throughput."""
    for i in range(len(sample)):
        m = material[i]
        row = branch[i] * n + sample[i]
        for k in range(3):
            a = albedo[i, k] if ambient_is_albedo[m] else ambient[m, k]
            L[row, k] += beta[i, k] * (emission[m, k] + a * world[k])


@kernel
def record_first_hits(rows_, sample, p, ns, object_id, material, position, forward, hit,
                      depth, normal, identity):
    """What the camera samples see first (SampleBuffers.record_first_hit)."""
    for j in range(len(rows_)):
        i = rows_[j]
        s = sample[i]
        hit[s] = 1.0
        depth[s] = ((p[i, 0] - position[0]) * forward[0] + (p[i, 1] - position[1]) * forward[1]
                    + (p[i, 2] - position[2]) * forward[2])
        for k in range(3):
            normal[s, k] = ns[i, k]
        identity[s] = np.int64(object_id[i]) * 65536 + material[i]


@kernel
def to_pixels(L, hit, depth, normal, rays, spp, rgb, alpha, depth_out, normal_out,
              branches, rays_out):
    """Means over each pixel's spp consecutive samples (rays: the sum, depth: nearest)."""
    n = len(hit)
    for px in range(n // spp):
        first = px * spp
        alpha[px] = 0.0
        rays_out[px] = 0.0
        depth_out[px] = depth[first]
        for k in range(3):
            rgb[px, k] = 0.0
            normal_out[px, k] = 0.0
        for j in range(spp):
            s = first + j
            alpha[px] += hit[s]
            rays_out[px] += rays[s]
            depth_out[px] = min(depth_out[px], depth[s])
            for k in range(3):
                normal_out[px, k] += normal[s, k]
        alpha[px] /= spp
        for k in range(3):
            normal_out[px, k] /= spp
        for b in range(3):
            for k in range(3):
                total = 0.0
                for j in range(spp):
                    total += L[b * n + first + j, k]
                branches[b, px, k] = total / spp
                rgb[px, k] += branches[b, px, k]


@kernel
def store(px, spp, rgb, alpha, depth, normal, branches, rays, film_rgba, film_depth,
          film_normal, film_branches, film_rays, film_samples):
    """Blend a set of pixels into the film by sample count (Film.store); a pixel that is
    not finite is zeroed instead. Returns how many were, and the first of them (or -1).
    A pass the film does not keep has length 0 and is skipped."""
    keep_normal, keep_branches = len(film_normal) > 0, film_branches.shape[1] > 0
    keep_depth, keep_rays = len(film_depth) > 0, len(film_rays) > 0
    bad = 0
    first_bad = -1
    for j in range(len(px)):
        i = px[j]
        before = np.float64(film_samples[i])
        w_old = before / (before + spp)
        w_new = 1.0 - w_old
        for k in range(3):
            film_rgba[i, k] = film_rgba[i, k] * w_old + rgb[j, k] * w_new
            if keep_normal:
                film_normal[i, k] = film_normal[i, k] * w_old + normal[j, k] * w_new
            if keep_branches:
                for b in range(3):
                    film_branches[b, i, k] = (film_branches[b, i, k] * w_old
                                              + branches[b, j, k] * w_new)
        film_rgba[i, 3] = film_rgba[i, 3] * w_old + alpha[j] * w_new
        if keep_depth:
            film_depth[i] = min(film_depth[i], depth[j])
        if keep_rays:
            film_rays[i] += rays[j]
        film_samples[i] += spp
        finite = True
        for k in range(4):
            finite = finite and np.isfinite(film_rgba[i, k])
        if not finite:
            if bad == 0:
                first_bad = i
            bad += 1
            for k in range(4):
                film_rgba[i, k] = 0.0
            if keep_branches:
                for b in range(3):
                    for k in range(3):
                        film_branches[b, i, k] = 0.0
    return bad, first_bad


@allocating
def neighbour_contrast(rgba, width, height, threshold):
    """Pixels that differ from a 4-neighbour by more than threshold in a channel, values
    clipped to [0, 1] (adaptive.neighbour_contrast)."""
    mask = np.zeros(width * height, np.bool_)
    # In float32 throughout, as NumPy compares a float32 film with a Python float.
    limit, zero, one = np.float32(threshold), np.float32(0.0), np.float32(1.0)
    for y in range(height):
        for x in range(width):
            i = y * width + x
            for j in (i + 1 if x + 1 < width else -1, i + width if y + 1 < height else -1):
                if j < 0:
                    continue
                for k in range(3):
                    a = min(max(rgba[i, k], zero), one)
                    b = min(max(rgba[j, k], zero), one)
                    if abs(a - b) > limit:
                        mask[i] = mask[j] = True
                        break
    return mask


@allocating
def clipped_moments(L, n, spp, index, weight, out):
    """out[px] = the mean of the pixel's samples clipped to [0, 1], and the mean square of
    the contrasts (index, weight) over them (core/wavefront/error.py's stratum_contrasts)."""
    _clipped_moments(L, n, spp, index, weight, out, np.empty(spp))


@kernel
def _clipped_moments(L, n, spp, index, weight, out, v):
    m = len(index)
    for px in range(n // spp):
        first = px * spp
        for k in range(3):
            s1 = 0.0
            for j in range(spp):
                s = first + j
                v[j] = min(max(L[s, k] + L[n + s, k] + L[2 * n + s, k], 0.0), 1.0)
                s1 += v[j]
            d2 = 0.0
            for q in range(m):
                c = 0.0
                for t in range(4):
                    c += weight[q, t] * v[index[q, t]]
                d2 += c * c
            out[px, 0, k] = s1 / spp
            out[px, 1, k] = d2 / m if m else 0.0
