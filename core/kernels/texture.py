"""Texture lookups (core/scene/material.py compiled): the albedo of textured hits."""
import math

import numpy as np

from . import kernel


@kernel
def checker(material, uv, which, color1, color2, scale, rho):
    """CheckerTexture.lookup for the hits of material `which`, into rho."""
    for i in range(len(material)):
        if material[i] != which:
            continue
        # The tiny bias keeps integer coordinates (a plane at z=0, say) from flickering.
        cx = np.int64(math.floor(uv[i, 0] * scale + 1e-6))
        cy = np.int64(math.floor(uv[i, 1] * scale + 1e-6))
        c = color2 if (cx + cy) & 1 else color1
        for k in range(3):
            rho[i, k] = c[k]


@kernel
def image(material, uv, which, pixels, rho):
    """ImageTexture.lookup (bilinear, wrapping) for the hits of material `which`."""
    h, w = pixels.shape[0], pixels.shape[1]
    for i in range(len(material)):
        if material[i] != which:
            continue
        x = (uv[i, 0] % 1.0) * w - 0.5
        y = (1.0 - uv[i, 1] % 1.0) * h - 0.5
        fx0, fy0 = math.floor(x), math.floor(y)
        fx, fy = x - fx0, y - fy0
        x0, y0 = np.int64(fx0) % w, np.int64(fy0) % h
        x1, y1 = (x0 + 1) % w, (y0 + 1) % h
        for k in range(3):
            top = pixels[y0, x0, k] * (1 - fx) + pixels[y0, x1, k] * fx
            bottom = pixels[y1, x0, k] * (1 - fx) + pixels[y1, x1, k] * fx
            rho[i, k] = top * (1 - fy) + bottom * fy


@kernel
def bilinear(pixels, offset, h, w, u, v, out):
    """ImageTexture.lookup at one (u, v) of an image stored flat from `offset` (H·W·3)."""
    x = (u % 1.0) * w - 0.5
    y = (1.0 - v % 1.0) * h - 0.5
    fx0, fy0 = math.floor(x), math.floor(y)
    fx, fy = x - fx0, y - fy0
    x0, y0 = np.int64(fx0) % w, np.int64(fy0) % h
    x1, y1 = (x0 + 1) % w, (y0 + 1) % h
    for k in range(3):
        p00 = pixels[offset + (y0 * w + x0) * 3 + k]
        p01 = pixels[offset + (y0 * w + x1) * 3 + k]
        p10 = pixels[offset + (y1 * w + x0) * 3 + k]
        p11 = pixels[offset + (y1 * w + x1) * 3 + k]
        top = p00 * (1 - fx) + p01 * fx
        bottom = p10 * (1 - fx) + p11 * fx
        out[k] = top * (1 - fy) + bottom * fy
