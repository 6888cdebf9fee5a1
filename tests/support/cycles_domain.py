"""Cycles restricted to what Whitted models, for comparing the two on one scene.

Whitted traces direct light, perfect mirror reflection and refraction. Cycles with no
diffuse bounces and no caustics computes the same light transport (docs/blender-mapping.md),
so its converged image is the one Whitted aims for; the tests, bench/performance/blender.py
and the accuracy study (bench/accuracy/) set Cycles up through this one function, and read
renders back through read_render.
"""
from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np


def use_cycles_in_whitted_domain(scene, samples: int, seed: int = 1) -> None:
    """Switch `scene` to Cycles on the CPU with `samples` samples and Whitted's light paths:
    no diffuse bounces or caustics, 8 glossy and transmission bounces, no clamping, no
    denoising or adaptive sampling, and a one-pixel box filter as Whitted's pixels are."""
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.seed = seed
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.diffuse_bounces = 0
    c.glossy_bounces = c.transmission_bounces = c.max_bounces = 8
    c.transparent_max_bounces = 8
    c.caustics_reflective = c.caustics_refractive = False
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0


def read_render(path: Path) -> np.ndarray:
    """An image file Blender wrote (a float EXR, say) as linear (H, W, 4), row 0 at the top."""
    image = bpy.data.images.load(str(path))
    try:
        w, h = image.size
        flat = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(flat)
    finally:
        bpy.data.images.remove(image)
    return flat.reshape(h, w, 4)[::-1]
