"""Mesh lights at equal time: triangles picked by power (before issue 22) against the light
tree (core/scene/light_tree.py), on the two study scenes of bench/accuracy/light_scenes.py.

Each scene is rendered with both pickings at 4 camera samples × 4, 8, 16 and 32 light
samples, one thread; a render's time is the median CPU time of three runs (the machine is
shared: CPU time is what the other programs inflate least). Errors are RMSE after sRGB
against a converged reference (32 × 128 samples, another seed) and, to show the light
sampling's own error, against the same 4 camera samples with 1,024 light samples. The
equal-time ratio takes the tree's error at the time that picking by power takes at the
default 16 light samples, log-log between the tree's renders around it. Writes the
"lights" section of docs/accuracy.md and docs/images/lights.png.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/accuracy/lights.py       # ~3 minutes
"""
from __future__ import annotations

import math
import os
import statistics
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.accuracy.light_scenes import SCENES  # noqa: E402
from bench.common.metrics import errors  # noqa: E402
from bench.common.sections import update_section  # noqa: E402

SIZE = (96, 72)
SAMPLES = 4
LIGHT_SAMPLES = (4, 8, 16, 32)
DEFAULT = 16
PICKINGS = ("power", "tree")


def cpu_seconds(scene, settings, runs=3):
    times = []
    for _ in range(runs):
        start = time.process_time()
        result = core.render(scene, settings)
        times.append(time.process_time() - start)
    return result.image, statistics.median(times)


def at_time(points, t):
    """Error at time t, log-log between the (time, error) points around it (None outside)."""
    points = sorted(points)
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if t0 <= t <= t1:
            f = math.log(t / t0) / math.log(t1 / t0) if t1 > t0 else 0.0
            return math.exp(math.log(e0) + f * math.log(e1 / e0))
    return None


def study_scene(build) -> dict:
    scene = build(*SIZE)
    converged = core.render(scene, core.RenderSettings(samples=32, area_samples=128, seed=99,
                                                       threads=2)).image
    same_camera = core.render(scene, core.RenderSettings(samples=SAMPLES, area_samples=1024,
                                                         threads=2)).image
    rows, images = [], {}
    for picking in PICKINGS:
        for n in LIGHT_SAMPLES:
            settings = core.RenderSettings(samples=SAMPLES, area_samples=n, threads=1,
                                           mesh_light_picking=picking)
            core.render(scene, settings)            # kernels loaded, tree built once
            image, seconds = cpu_seconds(scene, settings)
            rows.append({"picking": picking, "light_samples": n, "seconds": seconds,
                         "rmse": errors(image, converged)["rmse"],
                         "light_rmse": errors(image, same_camera)["rmse"]})
            images[picking, n] = image
            print(f"{picking} 4x{n}: {seconds:.3f} s, RMSE {rows[-1]['rmse']:.4f} "
                  f"(light {rows[-1]['light_rmse']:.4f})", file=sys.stderr, flush=True)
    return {"rows": rows, "images": images, "reference": converged}


def equal_time(rows, key):
    base = next(r for r in rows if r["picking"] == "power" and r["light_samples"] == DEFAULT)
    tree = at_time([(r["seconds"], r[key]) for r in rows if r["picking"] == "tree"],
                   base["seconds"])
    return base, tree


def strip(results, path: Path) -> None:
    """Each scene at 4 × 16: by power, by the tree, the converged reference."""
    from PIL import Image

    from core.scene.image import linear_to_srgb
    lines = []
    for res in results.values():
        row = [res["images"]["power", DEFAULT], res["images"]["tree", DEFAULT],
               res["reference"]]
        lines.append(np.concatenate([linear_to_srgb(im[..., :3]) for im in row], axis=1))
    image = np.concatenate(lines, axis=0)
    Image.fromarray((np.clip(image, 0, 1) * 255 + 0.5).astype(np.uint8)).save(path)


def section(results, loads) -> list[str]:
    w, h = SIZE
    out = ["## Mesh lights: the light tree (bench/accuracy/lights.py)", "",
           f"`OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/accuracy/lights.py` on "
           f"{date.today()}, {w}x{h}, {SAMPLES} camera samples, one thread, "
           f"{core.integrator.backend.backend_name()} back end, on this project's shared "
           f"2-core machine (load average {loads[0]:.1f} before, {loads[1]:.1f} after; times "
           f"are the median CPU seconds of 3 runs). RMSE after sRGB against a converged "
           f"reference (32 × 128 samples, another seed); *light RMSE* against the same 4 "
           f"camera samples with 1,024 light samples, which leaves only the light sampling's "
           f"error. *power* picks each light sample's triangle by area × radiance (before "
           f"issue 22, `mesh_light_picking=\"power\"`); *tree*, the default now, by its "
           f"estimated contribution at the shading point (core/scene/light_tree.py: power, "
           f"distance, the receiver's cosine bound, and the emitter's cosine for single "
           f"triangles). Both are unbiased (tests/core/test_light_tree.py checks the tree "
           f"against Lambert's polygon formula).", ""]
    for name, res in results.items():
        rows = res["rows"]
        base, tree = equal_time(rows, "rmse")
        _, tree_light = equal_time(rows, "light_rmse")
        out += [f"**{name}**: at the {base['seconds']:.2f} s that picking by power takes "
                f"at 4 × {DEFAULT} samples, the tree's RMSE is "
                + (f"{tree:.4f} against {base['rmse']:.4f}, **{tree / base['rmse']:.2f}x**"
                   if tree else "(outside the tree's renders)")
                + (f"; light RMSE {tree_light:.4f} against {base['light_rmse']:.4f}, "
                   f"{tree_light / base['light_rmse']:.2f}x." if tree_light else "."), "",
                "| picking | light samples | CPU s | RMSE | light RMSE |", "|---|---|---|---|---|"]
        out += [f"| {r['picking']} | {r['light_samples']} | {r['seconds']:.3f} | "
                f"{r['rmse']:.4f} | {r['light_rmse']:.4f} |" for r in rows]
        out.append("")
    out += ["At 4 × 16 samples, by power, by the tree, and the reference (ring above, the 50 "
            "triangles below):", "", "![power, tree, reference](images/lights.png)"]
    return out


def main() -> None:
    before = os.getloadavg()[0]
    results = {name: study_scene(build) for name, build in SCENES.items()}
    loads = (before, os.getloadavg()[0])
    (ROOT / "docs" / "images").mkdir(parents=True, exist_ok=True)
    strip(results, ROOT / "docs" / "images" / "lights.png")
    text = section(results, loads)
    update_section(ROOT / "docs" / "accuracy.md", "lights", text,
                   title="# What accuracy costs in time")
    print("\n".join(text))


if __name__ == "__main__":
    main()
