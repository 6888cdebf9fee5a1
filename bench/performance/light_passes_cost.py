"""The price of Cycles' light passes (issue 22, item 4): three_spheres at 320x240, 4
samples, 1 thread, Numba, the same render without and with passes=["light"], three each
after a warm-up, every time printed (docs/blender-mapping.md). Run it on an older checkout
too for "without" before the passes existed.

    PYTHONPATH=. .venv/bin/python bench/performance/light_passes_cost.py
"""
import time
from pathlib import Path

import core

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(320, 240)
    settings = core.RenderSettings(samples=4, area_samples=4, max_depth=6, threads=1)
    core.render(scene, settings, passes=["depth"])        # compile or load the kernels
    try:
        core.render(scene, settings, passes=["light"])
        modes = {"without": ["depth"], "with light passes": ["depth", "light"]}
    except core.SettingsError:                             # a checkout before them
        modes = {"without": ["depth"]}
    for run in range(3):
        for name, passes in modes.items():
            start = time.perf_counter()
            core.render(scene, settings, passes=passes)
            print(f"{name}, run {run}: {time.perf_counter() - start:.3f} s", flush=True)


if __name__ == "__main__":
    main()
