"""The price of Cycles' data passes (issue 22, item 4): three_spheres at 320x240, 4
samples, 1 thread, Numba, the same render without any, with Mist, Object / Material Index
and UV (nothing traced, a few arrays per first hit), and with AO too (one occlusion ray per
camera sample), three each after a warm-up, alternating, every time printed
(docs/blender-mapping.md).

    PYTHONPATH=. .venv/bin/python bench/performance/data_passes_cost.py
"""
import time
from pathlib import Path

import core

ROOT = Path(__file__).resolve().parents[2]
MODES = {"without": ["depth"],
         "with mist, index, uv": ["depth", "mist", "index", "uv"],
         "with mist, index, uv, ao": ["depth", "mist", "index", "uv", "ao"]}


def main() -> None:
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(320, 240)
    settings = core.RenderSettings(samples=4, area_samples=4, max_depth=6, threads=1)
    for passes in MODES.values():       # compile or load the kernels, touch every path
        core.render(scene, settings, passes=passes)
    best = {}
    for run in range(3):
        for name, passes in MODES.items():
            start = time.perf_counter()
            result = core.render(scene, settings, passes=passes)
            took = time.perf_counter() - start
            best[name] = min(best.get(name, took), took)
            rays = sum(result.stats["rays"].values())
            print(f"{name}, run {run}: {took:.3f} s, {rays:,} rays", flush=True)
    for name, took in best.items():
        print(f"fastest {name}: {took:.3f} s ({took / best['without']:.2f}x)")


if __name__ == "__main__":
    main()
