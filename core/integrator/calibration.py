"""What a ray of each kind costs on this machine, and what threads buy: the prediction's
and the time limit's prices (core/integrator/predict.py, time_limit.py), kept by prices.py.

`python -m core calibrate` renders two scenes made in code, so that an installed add-on
has them too (the warm-up's scene of every light, a mirror, clear and frosted glass and a
veil; the same over a 20k-triangle terrain), at a small size, on one thread: once without
lights, and lit with knobs that change the mix of rays (light samples, depth, glass
shadows). ray_prices turns their tracing times into seconds per ray of each kind. It then
times one scene on every core against one thread. The result is kept in the user's cache
(WHITTED_CACHE, else $XDG_CACHE_HOME/whitted, else ~/.cache/whitted); until then the
prediction runs on prices.py's defaults, measured the same way on the project's 2-core machine, and
says so.
"""
from __future__ import annotations

import os
from dataclasses import replace

import numpy as np

from ..settings import RenderSettings
from ..wavefront.rays import RAY_KINDS
from ..wavefront.stats import STAGES
# The stored prices, here too for those that import them from calibration.
from .prices import Calibration, cache_folder, load_calibration, save_calibration  # noqa: F401
from .render import render

VARIANTS = ({}, {"area_samples": 4, "glossy_samples": 4}, {"max_depth": 2},
            {"transmissive_shadows": "opaque"}, {"samples": 1})


def ray_prices(dark: list, lit: list) -> dict:
    """Seconds per ray of each kind: one price for the rays that find a hit and shade it
    (camera, reflection, refraction, glossy), from renders with the lights taken away
    (`dark`: no shadow rays), and one for a shadow ray with its light's shading, from the
    rest of the time of the same scenes lit (`lit`). Each a list of (rays by kind, traced
    seconds). A least-squares fit of five free prices was tried first: the scenes' mixes
    are too alike to tell them apart, and one kind took all the time."""
    traced = lambda rays: sum(n for k, n in rays.items() if k != "shadow")
    hit = sum(t for _, t in dark) / max(sum(traced(r) for r, _ in dark), 1)
    shadow = [(t - hit * traced(r)) / r["shadow"] for r, t in lit if r["shadow"]]
    occluded = max(float(np.median(shadow)) if shadow else hit, 0.05 * hit)
    return {k: occluded if k == "shadow" else hit for k in RAY_KINDS}


def traced_seconds(stats: dict) -> float:
    """Time in the tracing stages: summed over threads, so wall time only on one."""
    return sum(stats["seconds"][s] for s in STAGES if s not in ("build", "total"))


def wall_seconds(stats: dict) -> float:
    return stats["seconds"]["total"] - stats["seconds"]["build"]


def calibration_scenes() -> list:
    from ..scene.generators import terrain
    from ..scene.lights import AreaLight
    from ..scene.material import Material
    from .warmup import warm_scene
    spheres = warm_scene()
    hills = warm_scene()
    hills.planes.clear()
    ground = hills.add_material(Material(diffuse=(0.4, 0.5, 0.3), specular=0.2))
    vertices, triangles, normals, uvs = terrain(size=6.0, resolution=101, height=0.4)
    hills.add_mesh(vertices, triangles, material=ground, normals=normals, uvs=uvs)
    hills.add_light(AreaLight(position=(1, -1, 3), size_x=1.0, power=200))
    return [spheres, hills]


def calibrate(scenes: list | None = None, size: tuple[int, int] = (160, 90),
              progress=print) -> Calibration:
    """Fit the ray costs on `scenes` (core.Scene list), then time threads (module docstring)."""
    scenes = scenes or calibration_scenes()
    dark, lit = [], []
    base = RenderSettings(threads=1)
    timed = lambda scene, settings: (lambda s: (s["rays"], traced_seconds(s)))(
        render(scene, settings).stats)
    for scene in scenes:
        small = replace(scene, camera=scene.camera.with_resolution(*size))
        render(small, base)                       # kernels and caches warm
        dark.append(timed(replace(small, lights=[]), base))
        lit += [timed(small, replace(base, **variant)) for variant in VARIANTS]
        progress(f"calibrate: {len(dark) + len(lit)} renders")
    ray_seconds = ray_prices(dark, lit)
    cores = os.cpu_count() or 1
    probe = replace(scenes[0], camera=scenes[0].camera.with_resolution(size[0] * 3,
                                                                      size[1] * 3))
    one = min(wall_seconds(render(probe, base).stats) for _ in range(2))
    every = min(wall_seconds(render(probe, replace(base, threads=0)).stats)
                for _ in range(2))
    speedup = max(1.0, one / every) if every > 0 else 1.0
    progress(f"calibrate: {cores} threads {speedup:.2f}x one")
    return Calibration(ray_seconds, speedup, cores, source="calibrated")
