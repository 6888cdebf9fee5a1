"""Peak memory of renders against core/integrator/budget.py's estimate, each in a fresh process.

    .venv/bin/python bench/robustness/memory.py '{"width": 512, "height": 512, "chunk_size": 65536}'

prints one JSON line: the settings, the budget's estimate and the measured peak RSS (MiB).
bench/robustness/robustness.py runs the configurations below through it.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MiB = 2**20

# three_spheres.json (mirror, glass, two lights, depth 8), samples 1 unless given.
CONFIGS = [
    {"width": 512, "height": 512, "chunk_size": 262144},
    {"width": 512, "height": 512, "chunk_size": 65536},
    {"width": 512, "height": 512, "chunk_size": 65536, "threads": 2},
    {"width": 1000, "height": 1000, "chunk_size": 4096},
    {"width": 256, "height": 256, "chunk_size": 65536, "area_light": True, "area_samples": 16},
    {"width": 128, "height": 128, "chunk_size": 16384, "area_light": True, "area_samples": 64},
    {"width": 512, "height": 512, "area_light": True, "area_samples": 16,
     "memory_limit": 256 * MiB},
    {"width": 1920, "height": 1080, "threads": 1000},
]
RENDER_KEYS = ("chunk_size", "threads", "area_samples", "samples", "memory_limit")


def measure(config: dict) -> dict:
    """Render `config` here and now (call in a fresh process: the peak is the process's)."""
    sys.path.insert(0, str(ROOT))
    import core
    from core.integrator.budget import estimate, fit

    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    if config.get("area_light"):
        scene.add_light(core.AreaLight(position=(0, -2, 5), direction=(0, 0, -1), size_x=2,
                                       power=500))
    scene.camera = scene.camera.with_resolution(config["width"], config["height"])
    settings = core.RenderSettings(**{"samples": 1, "threads": 1,
                                      **{k: config[k] for k in RENDER_KEYS if k in config}})
    pixels = config["width"] * config["height"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fitted = fit(scene, settings, pixels)
        before = estimate(scene, fitted, pixels).total      # as render() makes it: first
        result = core.render(scene, settings)
    return {**config, "estimate_mib": before / MiB,
            "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "chunk_size_used": fitted.chunk_size, "threads_used": result.stats["threads"],
            "seconds": result.stats["seconds"]["total"],
            "warnings": sorted({str(w.message) for w in caught})}


def measure_in_child(config: dict, backend: str) -> dict:
    run = subprocess.run([sys.executable, __file__, json.dumps(config)], capture_output=True,
                         text=True, timeout=900, check=True,
                         env={**os.environ, "WHITTED_BACKEND": backend})
    return {**json.loads(run.stdout.splitlines()[-1]), "backend": backend}


if __name__ == "__main__":
    print(json.dumps(measure(json.loads(sys.argv[1]))))
