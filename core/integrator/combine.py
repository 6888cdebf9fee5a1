"""Renders of fresh samples averaged into one: a target's passes (core/integrator/target.py)
and a shutter's time slices (core/integrator/shutter.py), each weighted by its pixels'
sample counts."""
from __future__ import annotations

import numpy as np

from ..wavefront.light_passes import DIVIDED, safe_divide_even_color
from .render import RenderResult


def combine(results: list[RenderResult], passes: list[int]) -> RenderResult:
    """Passes of fresh samples averaged by each pixel's sample count (module docstring)."""
    if len(results) == 1:
        return results[0]
    n = [r.passes["samples"].astype(np.float64) for r in results]
    total = sum(n)
    weight = [k / np.maximum(total, 1.0) for k in n]
    mix = lambda arrays: sum(a * (w if a.ndim == 2 else w[..., None])
                             for a, w in zip(arrays, weight)).astype(np.float32)
    image = mix([r.image for r in results])
    passes_out = {"samples": total.astype(np.int32)}
    for name in results[0].passes:
        arrays = [r.passes[name] for r in results]
        if name == "depth":
            passes_out[name] = np.minimum.reduce(arrays)
        elif name == "rays":
            passes_out[name] = sum(arrays)
        elif name in ("object_index", "material_index"):   # the first sample's, never mixed
            passes_out[name] = arrays[0]
        elif name == "error":      # standard errors of independent means, weighted
            passes_out[name] = np.sqrt(sum((w * a.astype(np.float64)) ** 2
                                           for a, w in zip(arrays, weight))).astype(np.float32)
        elif name in DIVIDED:     # a Direct or Indirect pass: the product with its colour mixes
            colours = [r.passes[DIVIDED[name]] for r in results]
            passes_out[name] = safe_divide_even_color(
                mix([a * c for a, c in zip(arrays, colours)]), mix(colours))
        elif name != "samples":
            passes_out[name] = mix(arrays)
    stats = merged_stats([r.stats for r in results])
    measured = np.logical_and.reduce([k >= 2 for k in n])   # a one-sample pass: no spread
    if "error" in passes_out and measured.any():
        se = passes_out["error"].astype(np.float64)[measured]
        stats["estimated_rmse"] = float(np.sqrt(np.mean(se ** 2)))
    return RenderResult(image=image, stats=stats, passes=passes_out)


def merged_stats(all_stats: list[dict]) -> dict:
    stats = dict(all_stats[-1])
    stats["rays"] = {k: sum(s["rays"][k] for s in all_stats) for k in stats["rays"]}
    stats["seconds"] = {k: sum(s["seconds"][k] for s in all_stats) for k in stats["seconds"]}
    stats["effect_seconds"] = {k: sum(s["effect_seconds"][k] for s in all_stats)
                               for k in stats["effect_seconds"]}
    stats["samples_per_pixel"] = sum(s["samples_per_pixel"] for s in all_stats)
    stats["cancelled"] = any(s["cancelled"] for s in all_stats)
    stats["nonfinite_pixels"] = sum(s["nonfinite_pixels"] for s in all_stats)
    return stats
