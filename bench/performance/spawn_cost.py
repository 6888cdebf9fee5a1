"""What the spawn stage costs per ray it writes, smooth against rough glass, beside what
intersecting those rays costs: one batch of camera hits on a glass sphere before two
glowing walls (48x48 pixels, 16 samples) through NumbaStages.spawn. Prints; docs/performance.md quotes it.

    .venv/bin/python bench/performance/spawn_cost.py   # a few seconds once the kernels are cached
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.kernels.compiled import CompiledGeometry, NumbaStages  # noqa: E402
from core.wavefront.plan import make_plan  # noqa: E402

SIDE, SAMPLES, REPEATS = 48, 16, 3


def glass_sphere(roughness: float) -> core.Scene:
    scene = core.Scene()
    glass = scene.add_material(core.Material(diffuse=0, transmit=1, ior=1.45,
                                             roughness=roughness))
    scene.add_sphere(center=(0, 0, 1), radius=1, material=glass)
    for x, colour in ((-2, (1, 0.3, 0.1)), (2, (0.1, 0.4, 1))):     # glowing walls behind
        wall = scene.add_material(core.Material(diffuse=0, emission=colour))
        corners = np.array([[x - 2, 3, -1], [x + 2, 3, -1], [x + 2, 3, 3], [x - 2, 3, 3]], float)
        scene.add_mesh(corners, np.array([[0, 1, 2], [0, 2, 3]]), material=wall)
    scene.camera = core.Camera.look_at(eye=(0, -5, 1), target=(0, 0, 1), up=(0, 0, 1),
                                       fov_y=22, width=SIDE, height=SIDE)
    return scene


def main() -> None:
    for roughness in (0.0, 0.25):
        scene = glass_sphere(roughness)
        settings = core.RenderSettings(glossy_samples=16)
        stages = NumbaStages(scene, settings, CompiledGeometry(scene),
                             make_plan(scene, settings), (0, 0, SIDE, SIDE))
        rays = stages.camera_rays(np.arange(SIDE * SIDE), SAMPLES)
        hits = stages.intersect(rays)
        found = np.flatnonzero(hits.found)
        rays = stages.compact(rays, found)
        sp = stages.surface(rays, hits.take(found))
        stages.spawn(rays, sp)                      # kernels loaded
        start = time.perf_counter()
        for _ in range(REPEATS):
            out = stages.spawn(rays, sp)
        spawn_s = (time.perf_counter() - start) / REPEATS
        start = time.perf_counter()
        stages.intersect(out)
        intersect_s = time.perf_counter() - start
        print(f"roughness {roughness:g}: {len(rays):,} hits -> {len(out):,} rays; spawn "
              f"{spawn_s / len(out) * 1e6:.1f} µs per ray, intersecting them "
              f"{intersect_s / len(out) * 1e6:.1f} µs per ray")


if __name__ == "__main__":
    main()
