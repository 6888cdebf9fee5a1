"""What a ray of each kind costs on this machine, and what threads buy: the prediction's
prices (core/integrator/predict.py).

`python -m core calibrate` renders two scenes made in code, so that an installed add-on
has them too (the warm-up's scene of every light, a mirror, clear and frosted glass and a
veil; the same over a 20k-triangle terrain), at a small size, on one thread: once without
lights, and lit with knobs that change the mix of rays (light samples, depth, glass
shadows). ray_prices turns their tracing times into seconds per ray of each kind. It then
times one scene on every core against one thread. The result is kept in the user's cache
(WHITTED_CACHE, else $XDG_CACHE_HOME/whitted, else ~/.cache/whitted); until then the
prediction runs on DEFAULTS, measured the same way on the project's 2-core machine, and
says so.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import SettingsError
from ..settings import RenderSettings
from ..wavefront.rays import RAY_KINDS
from ..wavefront.stats import STAGES
from .render import render

# python -m core calibrate on the project's machine (2 cores, shared with other work at
# the time), 2026-12-24.
DEFAULT_RAY_SECONDS = {"camera": 0.34e-6, "reflection": 0.34e-6, "refraction": 0.34e-6,
                       "shadow": 0.30e-6, "glossy": 0.34e-6}
DEFAULT_SPEEDUP = 1.0        # all cores against one
CALIBRATION_FILE = "calibration.json"
VARIANTS = ({}, {"area_samples": 4, "glossy_samples": 4}, {"max_depth": 2},
            {"transmissive_shadows": "opaque"}, {"samples": 1})


@dataclass
class Calibration:
    ray_seconds: dict = field(default_factory=lambda: dict(DEFAULT_RAY_SECONDS))
    thread_speedup: float = DEFAULT_SPEEDUP     # at `cores` threads
    cores: int = 2
    source: str = "defaults"

    def speedup(self, threads: int) -> float:
        """Speed-up of `threads` threads over one, between 1 and the measured one."""
        if threads <= 1 or self.cores <= 1:
            return 1.0
        share = min(threads - 1, self.cores - 1) / (self.cores - 1)
        return 1.0 + (self.thread_speedup - 1.0) * share

    def as_dict(self) -> dict:
        return {"ray_seconds": self.ray_seconds, "thread_speedup": self.thread_speedup,
                "cores": self.cores}


def cache_folder() -> Path:
    explicit = os.environ.get("WHITTED_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "whitted"


def load_calibration(folder: Path | None = None) -> Calibration:
    """This machine's calibration, or the defaults where there is none (or it is damaged)."""
    path = (folder or cache_folder()) / CALIBRATION_FILE
    try:
        doc = json.loads(path.read_text())
        costs = {k: float(doc["ray_seconds"][k]) for k in RAY_KINDS}
        speedup, cores = float(doc["thread_speedup"]), int(doc["cores"])
    except (OSError, ValueError, KeyError, TypeError):
        return Calibration()
    if not all(np.isfinite(v) and v >= 0 for v in costs.values()) or not speedup >= 1.0:
        return Calibration()
    return Calibration(costs, speedup, max(cores, 1), source="calibrated")


def save_calibration(calibration: Calibration, folder: Path | None = None) -> Path:
    folder = folder or cache_folder()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / CALIBRATION_FILE
        path.write_text(json.dumps(calibration.as_dict(), indent=1) + "\n")
    except OSError as err:
        raise SettingsError(f"calibrate: cannot write to {folder}: {err.strerror}") from None
    return path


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
