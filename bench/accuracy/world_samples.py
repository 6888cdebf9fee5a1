"""What the world light costs: world_samples (shadow rays per shading point towards the
world) swept on the three spheres lit by a Preetham sky alone, against a reference of
many, with the time and rays of each setting. Writes docs/world-samples.json and the
"world-samples" section of docs/accuracy.md.

    .venv/bin/python bench/accuracy/world_samples.py     # about a minute on 2 cores
"""
from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.common.metrics import errors  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from core.scene.sky import preetham_texture  # noqa: E402

SIZE = (96, 54)
SAMPLES = 4
SWEEP = (1, 2, 4, 8, 16, 32, 64)
REFERENCE = dict(samples=16, world_samples=256)
SUN = (0.5, -0.6, 0.62)           # about 38° up, behind the camera's left shoulder


def sky_lit_scene(width: int, height: int):
    """three_spheres.json with its lamps taken out and a Preetham sky as the only light."""
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(width, height)
    scene.lights.clear()
    scene.world = core.World(texture=preetham_texture(SUN, turbidity=3.0, strength=0.1),
                             lighting="light")
    return scene


def timed(scene, settings):
    start = time.perf_counter()
    result = core.render(scene, settings)
    return time.perf_counter() - start, result


def main() -> None:
    load_before = os.getloadavg()[0]
    scene = sky_lit_scene(*SIZE)
    base = core.RenderSettings(samples=SAMPLES, threads=2)
    core.render(scene, replace(base, samples=1, world_samples=1))       # kernels loaded
    reference_seconds, reference = timed(scene, replace(base, **REFERENCE))
    rows = []
    for n in SWEEP:
        seconds, result = timed(scene, replace(base, world_samples=n))
        rows.append(dict(world_samples=n, seconds=seconds,
                         shadow_rays=result.stats["rays"]["shadow"],
                         rmse=errors(result.image, reference.image)["rmse"]))
        print(rows[-1], flush=True)
    doc = dict(date=time.strftime("%Y-%m-%d"), size=SIZE, samples=SAMPLES,
               reference=REFERENCE, reference_seconds=reference_seconds, rows=rows,
               load_average=[load_before, os.getloadavg()[0]])
    (ROOT / "docs" / "world-samples.json").write_text(json.dumps(doc, indent=1) + "\n")
    update_section(ROOT / "docs" / "accuracy.md", "world-samples", section(doc),
                   title="# Accuracy")


def section(doc: dict) -> list[str]:
    lines = [
        "## World samples (bench/accuracy/world_samples.py)", "",
        f"Measured by `.venv/bin/python bench/accuracy/world_samples.py` on {doc['date']} on "
        f"this project's 2-core machine (shared with other work: load average "
        f"{doc['load_average'][0]:.1f} before, {doc['load_average'][1]:.1f} after; one run "
        f"each, noisy), 2 threads: the three spheres lit by a Preetham sky alone (no lamp), "
        f"{doc['size'][0]}x{doc['size'][1]}, {doc['samples']} camera samples, "
        f"world_samples swept (shadow rays per shading point towards the sky, drawn by the "
        f"map's luminance). The reference: {doc['reference']['samples']} samples × "
        f"{doc['reference']['world_samples']} world samples "
        f"({doc['reference_seconds']:.1f} s).", "",
        "| world_samples | time s | shadow rays | RMSE (sRGB) |", "|---|---|---|---|"]
    lines += [f"| {r['world_samples']} | {r['seconds']:.2f} | {r['shadow_rays']:,} | "
              f"{r['rmse']:.4f} |" for r in doc["rows"]]
    floor = doc["rows"][-1]["rmse"]
    knee = next(r["world_samples"] for r in doc["rows"] if r["rmse"] <= 1.05 * floor)
    lines += ["", f"Each doubling doubles the shadow rays. From {knee} world samples on the "
              f"RMSE is within 5 % of the sweep's last ({floor:.4f}): what is left is the "
              f"camera samples' noise ({doc['samples']} against the reference's "
              f"{doc['reference']['samples']}), which more world samples cannot buy down. "
              "The default is 16 (RenderSettings.world_samples)."]
    return lines


if __name__ == "__main__":
    main()
