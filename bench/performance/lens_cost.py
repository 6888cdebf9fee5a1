"""The price of the thin lens (depth of field) and of an environment texture: three_spheres
at 320x240, 16 samples, 2 threads, best of 3 (docs/performance.md, issue 14).

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python bench/performance/lens_cost.py
"""
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import core

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    cam = scene.camera.with_resolution(320, 240)
    settings = core.RenderSettings(samples=16, threads=2)
    pixels = np.random.default_rng(0).uniform(0, 1, (256, 512, 3))
    env = core.EnvironmentTexture(core.ImageTexture(pixels=pixels))
    cases = {"pinhole, world colour": (cam, scene.world),
             "thin lens (radius 0.3), world colour":
                 (replace(cam, aperture_radius=0.3, focus_distance=8.0), scene.world),
             "pinhole, environment texture 512x256":
                 (cam, core.World(color=scene.world.color, texture=env))}
    core.render(replace(scene, camera=cam.with_resolution(32, 24)), settings)   # compile/load
    print("| case | render s | camera stage s |\n|---|---|---|")
    for name, (camera, world) in cases.items():
        best, stats = np.inf, None
        for _ in range(3):
            start = time.perf_counter()
            result = core.render(replace(scene, camera=camera, world=world), settings)
            if time.perf_counter() - start < best:
                best, stats = time.perf_counter() - start, result.stats
        print(f"| {name} | {best:.2f} | {stats['seconds'].get('camera', 0.0):.3f} |")


if __name__ == "__main__":
    main()
