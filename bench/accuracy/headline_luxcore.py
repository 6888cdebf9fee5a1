"""LuxCore in the accuracy headline (bench/accuracy/headline.py): the Blender process's side.

LuxCore renders the same core.Scene Whitted renders (the add-on's export of the agreeing
demo), converted by bench/peers/luxcore.py into its Whitted domain, in a Python process of
its own per render (pyluxcore must stay out of the Blender process: its TBB malloc proxy),
timed start to exit as bench/peers/peers.py times it.

Before any timing, `check` holds LuxCore's image to Cycles' Whitted-domain image of the
same scene, both untimed, at the check's size: if the two do not agree, LuxCore is not
timed at all and the section says why.
"""
from __future__ import annotations

import copy
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

MISSING = "pyluxcore is not installed (.venv/bin/python -m pip install pyluxcore)"


def available() -> bool:
    from bench.peers.luxcore import available as lux_available
    return lux_available()


def render(scene, settings, spp: int, threads: int, seed: int = 1):
    """LuxCore's image of `scene` (linear RGB) and the whole worker process's wall time."""
    from bench.peers.luxcore import render_process
    image, info, wall = render_process(scene, settings.max_depth, spp=spp, threads=threads,
                                       shadows=settings.transmissive_shadows, seed=seed)
    return image, info, wall


def resized(scene, size: tuple):
    """The scene with its camera at `size` (the rest shared, not copied)."""
    small = copy.copy(scene)
    small.camera = scene.camera.with_resolution(*size)
    return small


def cycles_image(bscene, full_size: tuple, size: tuple, samples: int, folder: Path):
    """Cycles' Whitted-domain image at `size` (a percentage of the headline's size), untimed."""
    import bpy
    from cycles_domain import read_render, use_cycles_in_whitted_domain
    percentage = round(100 * size[0] / full_size[0])
    if percentage * full_size[1] != 100 * size[1]:
        raise ValueError(f"LuxCore check size {size} is not a percentage of {full_size}")
    bscene.render.resolution_percentage = percentage
    try:
        use_cycles_in_whitted_domain(bscene, samples)
        bscene.render.filepath = str(folder / f"check-cycles-{samples}.exr")
        bpy.ops.render.render(write_still=True)
        return read_render(folder / f"check-cycles-{samples}.exr")[..., :3]
    finally:
        bscene.render.resolution_percentage = 100


def highlight_cost(core, scene, settings, size: tuple) -> dict:
    """What Whitted's normalised Blinn-Phong highlights (which LuxCore has no equivalent of)
    weigh in Whitted's own image of this scene: RMSE between Whitted with and without them
    at the check's size; exactly 0 where no material has one."""
    from bench.common.metrics import rmse
    lit = [m.name for m in scene.materials if np.any(m.specular > 0)]
    if not lit:
        return {"materials": [], "rmse": 0.0, "how": "no material of the scene has a highlight"}
    from dataclasses import replace
    small = resized(scene, size)
    bare = copy.deepcopy(small)
    for m in bare.materials:
        m.specular = np.zeros(3)
    s = replace(settings, samples=64, adaptive_threshold=0.0)
    with_hl = core.render(small, s).image[..., :3]
    without = core.render(bare, s).image[..., :3]
    return {"materials": lit, "rmse": rmse(with_hl, without),
            "how": f"Whitted at {size[0]}x{size[1]}, 64 samples, with and without them"}


def check(core, scene, settings, bscene, spec, folder: Path, threads: int) -> dict:
    """LuxCore against Cycles, both in the Whitted domain, on the same scene at the check's
    size, before anything is timed. LuxCore's image is the mean of two seeds at half the
    samples each, so that its own noise can be estimated (half the RMSE between the two)."""
    from bench.common.metrics import rmse
    start = time.perf_counter()
    size = spec.luxcore_check_size
    small = resized(scene, size)
    half = max(1, spec.luxcore_check_spp // 2)
    a, info, _ = render(small, settings, half, threads, seed=1)
    b, _, _ = render(small, settings, half, threads, seed=2)
    lux = (a + b) / 2
    cyc = cycles_image(bscene, spec.size, size, spec.luxcore_check_cycles, folder)
    err = rmse(lux, cyc)
    out = {"size": list(size), "luxcore_spp": 2 * half, "cycles_samples":
           spec.luxcore_check_cycles, "rmse": err, "luxcore_noise": rmse(a, b) / 2,
           "threshold": spec.luxcore_check_rmse, "passed": err <= spec.luxcore_check_rmse,
           "mean_ratio": (lux.reshape(-1, 3).mean(0) / cyc.reshape(-1, 3).mean(0)).tolist(),
           "notes": info["notes"], "version": info["version"],
           "highlights": highlight_cost(core, scene, settings, size),
           "seconds": time.perf_counter() - start}
    print(f"  headline LuxCore check at {size[0]}x{size[1]}: RMSE {err:.4f} from Cycles "
          f"(LuxCore noise {out['luxcore_noise']:.4f}, limit {spec.luxcore_check_rmse}) "
          f"{'passed' if out['passed'] else 'FAILED: LuxCore is not timed'}",
          file=sys.stderr, flush=True)
    return out

