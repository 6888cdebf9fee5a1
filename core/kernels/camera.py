"""Camera rays for a set of window pixels (Tracer.camera_rays and Camera.generate_rays
compiled): stratified, jittered by the sample's own key, through the thin lens where the
camera has one, clipped to the clip range."""
import math

import numpy as np

from . import allocating, helper
from .random import grid_shape, uniform


@helper
def aperture_point(u, v, blades, rotation):
    """core.scene.camera.aperture_point for one sample."""
    if blades == 0:
        a, b = 2 * u - 1, 2 * v - 1
        if a == 0 and b == 0:
            return 0.0, 0.0
        if abs(a) > abs(b):
            r, phi = a, math.pi / 4 * b / a
        else:
            r, phi = b, math.pi / 2 - math.pi / 4 * a / b
        return r * math.cos(phi), r * math.sin(phi)
    corner = math.floor(u * blades)
    s = math.sqrt(u * blades - corner)
    t = v * s
    s = 1 - s
    half = math.pi / blades
    x, y = (s + t) * math.cos(half), (s - t) * math.sin(half)
    turn = rotation + corner * 2 * math.pi / blades
    return math.cos(turn) * x - math.sin(turn) * y, math.sin(turn) * x + math.cos(turn) * y


@helper
def through_lens(o, d, r, along, lu, lv, right, up, lens):
    """Camera._through_lens for ray r: aperture radius, focus distance, blades, rotation
    are lens[0..3]; (lu, lv) the aperture sample."""
    ax, ay = aperture_point(lu, lv, np.int64(lens[2]), lens[3])
    to_focus = lens[1] / along
    length = 0.0
    for k in range(3):
        focus = o[r, k] + to_focus * d[r, k]
        o[r, k] += lens[0] * (ax * right[k] + ay * up[k])
        d[r, k] = focus - o[r, k]
        length += d[r, k] ** 2
    length = math.sqrt(length)
    for k in range(3):
        d[r, k] /= length


@helper
def lens_strata(key, r0, spp, salt, values, strata):
    """core.scene.camera.lens_samples' pairing for the pixel whose samples start at key[r0]:
    strata[which] = the rank of sample which's random number (stable on ties)."""
    for which in range(spp):
        values[which] = uniform(key[r0 + which], salt)
    order = np.argsort(values, kind="mergesort")
    for rank in range(spp):
        strata[order[rank]] = rank


@allocating
def camera_rays(pixels, spp, first, total, stride, stage_bits, x0, y0, window_width,
                image_width, image_height, centred, salt_x, salt_y, position, forward, right,
                up, half_w, half_h, shift_x, shift_y, perspective, clip_start, clip_end, lens,
                lens_salts):
    """spp rays per pixel: samples first … first + spp − 1 of `total`, sample i in stratum
    i · stride mod total (a shutter slice's share, core.sampling.stratum_stride; first 0,
    total spp, stride 1 otherwise)."""
    n = len(pixels) * spp
    o = np.empty((n, 3))
    d = np.empty((n, 3))
    tmax = np.empty(n)
    key = np.empty(n, np.uint64)
    cols, rows = grid_shape(spp)             # the lens strata: this render's samples
    pcols, prows = grid_shape(total)         # the pixel strata: all of the pixel's
    shift_scale = 2 * max(half_w, half_h)
    strata, values = np.empty(spp, np.int64), np.empty(spp)     # reused pixel to pixel
    for a in range(len(pixels)):
        px = x0 + pixels[a] % window_width
        py = y0 + pixels[a] // window_width
        for which in range(spp):
            key[a * spp + which] = np.uint64((py * image_width + px) * total + first
                                             + which) | stage_bits
        if lens[0] > 0:
            lens_strata(key, a * spp, spp, lens_salts[2], values, strata)
        for which in range(spp):
            r = a * spp + which
            if centred:
                fx = fy = 0.5
            else:
                stratum = (first + which) * stride % total
                fx = (stratum % pcols + uniform(key[r], salt_x)) / pcols
                fy = (stratum // pcols + uniform(key[r], salt_y)) / prows
            sx = (2 * (px + fx) / image_width - 1) * half_w + shift_x * shift_scale
            sy = (1 - 2 * (py + fy) / image_height) * half_h + shift_y * shift_scale
            along = 1.0
            for k in range(3):
                offset = sx * right[k] + sy * up[k]
                if perspective:
                    d[r, k] = forward[k] + offset
                    o[r, k] = position[k]
                else:
                    d[r, k] = forward[k]
                    o[r, k] = position[k] + offset
            if perspective:
                length = math.sqrt(d[r, 0] ** 2 + d[r, 1] ** 2 + d[r, 2] ** 2)
                for k in range(3):
                    d[r, k] /= length
                along = d[r, 0] * forward[0] + d[r, 1] * forward[1] + d[r, 2] * forward[2]
            if lens[0] > 0:
                j = strata[which]
                lu = (j % cols + uniform(key[r], lens_salts[0])) / cols
                lv = (j // cols + uniform(key[r], lens_salts[1])) / rows
                through_lens(o, d, r, along, lu, lv, right, up, lens)
            t_start = clip_start / along
            for k in range(3):
                o[r, k] += t_start * d[r, k]
            tmax[r] = clip_end / along - t_start
    return o, d, tmax, key
