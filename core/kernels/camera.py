"""Camera rays for a set of window pixels (Tracer.camera_rays and Camera.generate_rays
compiled): stratified, jittered by the sample's own key, clipped to the clip range."""
import math

import numpy as np

from . import kernel
from .random import grid_shape, uniform



@kernel
def camera_rays(pixels, spp, stage_bits, x0, y0, window_width, image_width, image_height,
                centred, salt_x, salt_y, position, forward, right, up, half_w, half_h,
                shift_x, shift_y, perspective, clip_start, clip_end):
    n = len(pixels) * spp
    o = np.empty((n, 3))
    d = np.empty((n, 3))
    tmax = np.empty(n)
    key = np.empty(n, np.uint64)
    cols, rows = grid_shape(spp)
    shift_scale = 2 * max(half_w, half_h)
    for a in range(len(pixels)):
        px = x0 + pixels[a] % window_width
        py = y0 + pixels[a] // window_width
        for which in range(spp):
            r = a * spp + which
            key[r] = np.uint64((py * image_width + px) * spp + which) | stage_bits
            if centred:
                fx = fy = 0.5
            else:
                fx = (which % cols + uniform(key[r], salt_x)) / cols
                fy = (which // cols + uniform(key[r], salt_y)) / rows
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
            t_start = clip_start / along
            for k in range(3):
                o[r, k] += t_start * d[r, k]
            tmax[r] = clip_end / along - t_start
    return o, d, tmax, key
