"""Each stage of the wavefront timed alone on both back ends, on the same batch of 65,536
camera rays of three_spheres (thread CPU time, best of 7, one thread): what the Numba
kernels buy stage by stage. Writes its section of docs/performance.md.

    .venv/bin/python bench/performance/kernels.py
"""
from __future__ import annotations

import os
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.reference.accel import Geometry  # noqa: E402
from core.kernels.compiled import CompiledGeometry, NumbaStages  # noqa: E402
from core.wavefront.plan import make_plan  # noqa: E402
from core.reference.stages import NumpyStages  # noqa: E402
from bench.common.sections import update_section  # noqa: E402

RAYS = 65_536


def best_of(fn, runs: int = 7) -> float:
    best = np.inf
    for _ in range(runs):
        start = time.thread_time()
        fn()
        best = min(best, time.thread_time() - start)
    return best


def stage_calls(stages, pixels):
    """The stages of one bounce of camera rays, each a call that can be repeated alone."""
    rays = stages.camera_rays(pixels, 4)
    hits = stages.intersect(rays)
    found = np.flatnonzero(hits.found)
    hit_rays = stages.compact(rays, found)
    sp = stages.surface(hit_rays, hits.take(found))
    shadows = [stages.direct_light(sp, hit_rays, li, 0) for li in stages.plan.lit_lights]
    buf = stages.buffers(len(rays))
    return {
        "camera rays": lambda: stages.camera_rays(pixels, 4),
        "intersect (analytic)": lambda: stages.intersect(rays),
        "compact + surface": lambda: stages.surface(stages.compact(rays, found),
                                                    hits.take(found)),
        "direct light (2 lights)": lambda: [stages.direct_light(sp, hit_rays, li, 0)
                                            for li in stages.plan.lit_lights],
        "trace shadows": lambda: [stages.trace_shadows(s.take(slice(None))) for s in shadows],
        "spawn": lambda: stages.spawn(hit_rays, sp),
        "film adds": lambda: [buf.add(s.sample, s.branch, s.L) for s in shadows],
    }


def main() -> None:
    os.environ["WHITTED_BACKEND"] = "numba"
    core.integrator.render.prepare_backend()
    core.integrator.allocator.keep_freed_memory()       # as core.render does
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(480, 270)
    settings = core.RenderSettings()
    plan = make_plan(scene, settings)
    window = (0, 0, 480, 270)
    pixels = np.linspace(0, 480 * 270 - 1, RAYS // 4).astype(np.int64)   # all over the image
    ref = stage_calls(NumpyStages(scene, settings, Geometry(scene), plan, window), pixels)
    fast = stage_calls(NumbaStages(scene, settings, CompiledGeometry(scene), plan, window),
                       pixels)
    rows = []
    for name in ref:
        t_ref, t_fast = best_of(ref[name]), best_of(fast[name])
        rows.append((name, t_ref, t_fast))
        print(f"{name}: NumPy {t_ref * 1e3:.1f} ms, Numba {t_fast * 1e3:.1f} ms, "
              f"{t_ref / t_fast:.1f}x", flush=True)
    total_ref, total_fast = sum(r[1] for r in rows), sum(r[2] for r in rows)
    one, five, _ = os.getloadavg()
    lines = ["## Stage by stage (bench/performance/kernels.py)", "",
             "`.venv/bin/python bench/performance/kernels.py` on "
             f"{date.today().isoformat()}: each stage "
             f"of one bounce of {RAYS:,} camera rays of three_spheres (480x270, 4 samples a "
             f"pixel), timed alone, thread CPU time, best of 7, one thread; load average "
             f"{one:.1f} / {five:.1f}.", "",
             "| stage | NumPy ms | Numba ms | speed-up |", "|---|---|---|---|"]
    lines += [f"| {n} | {a * 1e3:.1f} | {b * 1e3:.1f} | {a / b:.1f}x |" for n, a, b in rows]
    lines += [f"| all of the above | {total_ref * 1e3:.1f} | {total_fast * 1e3:.1f} | "
              f"{total_ref / total_fast:.1f}x |", ""]
    update_section(ROOT / "docs" / "performance.md", "kernels", lines)
    print(f"all: {total_ref / total_fast:.1f}x; wrote docs/performance.md")


if __name__ == "__main__":
    main()
