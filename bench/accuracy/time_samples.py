"""What motion blur costs: time_samples swept at a fixed sample count on a moving-ball
scene (a sphere sliding across a lit floor, its shadow with it, and a cube turning), with
the time and the error of each setting against a reference of many more instants. Writes
the "time-samples" section of docs/accuracy.md and docs/time-samples.json.

    .venv/bin/python bench/accuracy/time_samples.py      # about two minutes on 2 cores
"""
from __future__ import annotations

import json
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.common.metrics import errors  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from core.scene.generators import uv_sphere  # noqa: E402
from core.scene.motion import Motion  # noqa: E402

SIZE = (192, 108)
SAMPLES = 32
SWEEP = (1, 2, 4, 8, 16, 32)
# Its own seed: the swept renders' samples would otherwise be the first of its own
# strata and keys, and look closer to it than they are.
REFERENCE = dict(samples=256, time_samples=256, seed=1)
RUNS = 5


def moved(x=0.0, angle=0.0):
    """A translation along x after a turn about z."""
    m = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    m[:2, :2] = [[c, -s], [s, c]]
    m[0, 3] = x
    return m


def cube():
    v = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    t = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, t


def moving_scene(width: int, height: int) -> core.Scene:
    """The ball slides from x = -1.5 to 1.5; the cube at x = 1.2 turns 90° about z."""
    scene = core.Scene()
    white = scene.add_material(core.Material(diffuse=0.8, specular=0.3, shininess=40))
    red = scene.add_material(core.Material(diffuse=(0.8, 0.2, 0.1)))
    scene.add_plane(point=(0, 0, -0.5), normal=(0, 0, 1), material=white)
    v, t, n, uv = uv_sphere(radius=0.5, segments=64, rings=32)
    scene.add_instance(scene.add_mesh(v, t, white, normals=n, uvs=uv), moved(-1.5))
    cv, ct = cube()
    scene.add_instance(scene.add_mesh(cv, ct, red), moved(1.2))
    scene.add_light(core.PointLight(position=(1, -2, 4), power=800))
    scene.camera = core.Camera.look_at(eye=(0, -6, 2.5), target=(0, 0, 0), width=width,
                                       height=height, fov_y=45)
    times = np.linspace(0, 1, 9)
    scene.motion = Motion(times=times, instances={
        0: [moved(-1.5 + 3.0 * t) for t in times],
        1: [moved(1.2, np.pi / 2 * t) for t in times]})
    return scene


def timed(scene, settings):
    best = []
    for _ in range(RUNS):
        start = time.perf_counter()
        result = core.render(scene, settings)
        best.append(time.perf_counter() - start)
    return float(np.median(best)), result


def main() -> None:
    load_before = os.getloadavg()[0]
    scene = moving_scene(*SIZE)
    base = core.RenderSettings(samples=SAMPLES, threads=2)
    core.render(scene, replace(base, samples=1, time_samples=1))      # kernels loaded
    start = time.perf_counter()
    reference = core.render(scene, replace(base, **REFERENCE)).image
    ref_seconds = time.perf_counter() - start
    rows = []
    for k in SWEEP:
        seconds, result = timed(scene, replace(base, time_samples=k))
        e = errors(result.image, reference)
        rows.append(dict(time_samples=k, slices=result.stats["time_slices"]["count"],
                         seconds=seconds, rmse=e["rmse"], max_abs=e["max_abs"]))
        print(rows[-1], flush=True)
    sharp_seconds, _ = timed(replace(scene, motion=None), base)
    doc = dict(machine=f"{platform.node()}: 2 shared cores, 2 threads (noisy)",
               date=time.strftime("%Y-%m-%d"), size=SIZE, samples=SAMPLES,
               reference=REFERENCE, reference_seconds=ref_seconds,
               sharp_seconds=sharp_seconds, rows=rows,
               load_average=[load_before, os.getloadavg()[0]])
    (ROOT / "docs" / "time-samples.json").write_text(json.dumps(doc, indent=1) + "\n")
    update_section(ROOT / "docs" / "accuracy.md", "time-samples", section(doc),
                   title="# Accuracy")


def section(doc: dict) -> list[str]:
    lines = [
        "## Time samples (motion blur)", "",
        f"Measured by `.venv/bin/python bench/accuracy/time_samples.py` on {doc['date']} on "
        f"this project's 2-core machine (shared with other work: load average "
        f"{doc['load_average'][0]:.1f} before, {doc['load_average'][1]:.1f} after; noisy, "
        f"medians of {RUNS} runs), 2 threads: a sphere sliding 3 units across a lit floor and a cube "
        f"turning 90° over the shutter, {doc['size'][0]}x{doc['size'][1]}, "
        f"{doc['samples']} samples, time_samples swept. The samples are shared among the "
        f"time slices (core/integrator/shutter.py), so the rays stay the same: what a "
        f"slice costs is its BVH build and a render's fixed cost. The reference: "
        f"{doc['reference']['samples']} samples in {doc['reference']['time_samples']} "
        f"slices. The same scene without motion (one instant, sharp) takes "
        f"{doc['sharp_seconds']:.2f} s.", "",
        "| time_samples | slices | time s | × sharp | RMSE | max abs |",
        "|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        lines.append(f"| {r['time_samples']} | {r['slices']} | {r['seconds']:.2f} | "
                     f"{r['seconds'] / doc['sharp_seconds']:.2f} | {r['rmse']:.4f} | "
                     f"{r['max_abs']:.3f} |")
    lines += ["", "Few slices show the moving objects as that many sharp copies (strobing); "
              "the error falls as the slices fill the shutter, until the samples' own noise "
              "is what is left."]
    return lines


if __name__ == "__main__":
    main()
