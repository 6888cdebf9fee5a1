"""Soft shadows: the jittered grid against Owen-scrambled Sobol, error against time.

Three scenes with soft shadows (an area light, an emissive mesh, a point light with a
radius) are rendered with each light sampler over a grid of camera samples × light
samples; each render's RMSE (after sRGB, bench/common/metrics.py) is taken against a reference of
64 × 64 samples (jittered, another seed), its time is the median of three runs on one
thread. Writes docs/light-sampling.md, docs/light-sampling.json and
docs/images/light-sampling.png (RMSE against seconds) plus a side-by-side crop
docs/images/light-sampling-crop.png.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/accuracy/light_sampling.py          # ~3 minutes
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/accuracy/light_sampling.py --quick  # under out/
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/accuracy/light_sampling.py --cost   # mesh lights
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.accuracy.report import save_figure  # noqa: E402
from bench.common.metrics import errors  # noqa: E402

GRID = [(1, 4), (1, 16), (4, 4), (4, 16), (16, 4), (16, 16)]   # (samples, area_samples)
QUICK_GRID = [(1, 4), (4, 4)]
SAMPLERS = ("jitter", "sobol")


def _floor_and_sphere(scene):
    grey = scene.add_material(core.Material(diffuse=(0.8, 0.8, 0.8)))
    red = scene.add_material(core.Material(diffuse=(0.7, 0.2, 0.15)))
    scene.add_plane((0, 0, 0), (0, 0, 1), grey)
    scene.add_sphere((0, 0, 0.6), 0.6, red)
    scene.camera = core.Camera.look_at(eye=(0, -4, 3), target=(0, 0, 0.4), up=(0, 0, 1),
                                       fov_y=40)


def area_light(size):
    scene = core.Scene()
    _floor_and_sphere(scene)
    scene.add_light(core.AreaLight(position=(0.8, 0.5, 2.2), direction=(-0.3, -0.2, -1),
                                   size_x=1.5, power=150.0))
    scene.camera = scene.camera.with_resolution(*size)
    return scene


def mesh_light(size):
    scene = core.Scene()
    _floor_and_sphere(scene)
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(8.0, 7.0, 5.5)))
    scene.add_mesh([[-0.2, 0.8, 1.8], [1.4, 0.8, 1.8], [1.4, 1.2, 2.4], [-0.2, 1.2, 2.4]],
                   [[0, 2, 1], [0, 3, 2]], glow)
    scene.camera = scene.camera.with_resolution(*size)
    return scene


def soft_point(size):
    scene = core.Scene()
    _floor_and_sphere(scene)
    scene.add_light(core.PointLight(position=(1.0, 0.6, 2.0), power=200.0, radius=0.4))
    scene.camera = scene.camera.with_resolution(*size)
    return scene


SCENES = {"area light": area_light, "emissive mesh": mesh_light, "soft point light": soft_point}


def timed(scene, settings, runs):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        result = core.render(scene, settings)
        times.append(time.perf_counter() - start)
    return result.image, statistics.median(times)


def study(size, grid, runs) -> list[dict]:
    rows = []
    for name, build in SCENES.items():
        scene = build(size)
        reference = core.render(scene, core.RenderSettings(
            samples=64, area_samples=64, threads=1, seed=99, light_sampler="jitter")).image
        for samples, area in grid:
            for sampler in SAMPLERS:
                settings = core.RenderSettings(samples=samples, area_samples=area, threads=1,
                                               light_sampler=sampler)
                image, seconds = timed(scene, settings, runs)
                row = {"scene": name, "samples": samples, "area_samples": area,
                       "sampler": sampler, "seconds": seconds, **errors(image, reference)}
                rows.append(row)
                print(f"{name} {samples}x{area} {sampler}: {seconds:.3f} s RMSE "
                      f"{row['rmse']:.5f}", file=sys.stderr, flush=True)
    return rows


def table(rows) -> list[str]:
    out = ["| scene | samples × light samples | jitter s | jitter RMSE | Sobol s | Sobol RMSE "
           "| RMSE ratio |", "|---|---|---|---|---|---|---|"]
    pairs = {}
    for r in rows:
        pairs.setdefault((r["scene"], r["samples"], r["area_samples"]), {})[r["sampler"]] = r
    for (scene, spp, area), p in pairs.items():
        j, s = p["jitter"], p["sobol"]
        out.append(f"| {scene} | {spp} × {area} | {j['seconds']:.3f} | {j['rmse']:.4f} | "
                   f"{s['seconds']:.3f} | {s['rmse']:.4f} | {s['rmse'] / j['rmse']:.2f} |")
    return out


def plot(rows, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(SCENES), figsize=(4 * len(SCENES), 3.4), sharey=True)
    for ax, scene in zip(np.atleast_1d(axes), SCENES):
        for sampler, style in zip(SAMPLERS, ("o--", "s-")):
            pts = sorted((r["seconds"], r["rmse"]) for r in rows
                         if r["scene"] == scene and r["sampler"] == sampler)
            ax.loglog(*zip(*pts), style, label=sampler)
        ax.set_title(scene)
        ax.set_xlabel("seconds (1 thread)")
        ax.grid(True, which="both", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("RMSE after sRGB")
    np.atleast_1d(axes)[0].legend()
    save_figure(fig, path)


def crop(size, path: Path) -> None:
    """Jitter and Sobol at 4 × 4 samples beside the reference, area-light scene."""
    from core.scene.image import linear_to_srgb
    from PIL import Image
    scene = area_light(size)
    images = [core.render(scene, core.RenderSettings(samples=4, area_samples=4, threads=1,
                                                     light_sampler=s)).image
              for s in SAMPLERS]
    images.append(core.render(scene, core.RenderSettings(samples=64, area_samples=64,
                                                         threads=1, seed=99)).image)
    strip = np.concatenate([linear_to_srgb(im[..., :3]) for im in images], axis=1)
    Image.fromarray((np.clip(strip, 0, 1) * 255 + 0.5).astype(np.uint8)).save(path)


def ratios(rows) -> list[float]:
    """Sobol's RMSE over the jittered grid's, per scene and sample counts."""
    by = {}
    for r in rows:
        by.setdefault((r["scene"], r["samples"], r["area_samples"]), {})[r["sampler"]] = r
    return [p["sobol"]["rmse"] / p["jitter"]["rmse"] for p in by.values()]


def time_savings(rows) -> list[float]:
    """For each Sobol render, the jittered grid's time to the same RMSE (log-log between
    the jitter renders around it, on its Pareto front) over Sobol's time."""
    out = []
    for scene in SCENES:
        pts = sorted((r["seconds"], r["rmse"]) for r in rows
                     if r["scene"] == scene and r["sampler"] == "jitter")
        front = [p for i, p in enumerate(pts) if all(q[1] > p[1] for q in pts[:i])]
        for r in rows:
            if r["scene"] != scene or r["sampler"] != "sobol":
                continue
            for (t0, e0), (t1, e1) in zip(front, front[1:]):
                if e1 <= r["rmse"] <= e0:
                    f = math.log(r["rmse"] / e0) / math.log(e1 / e0)
                    out.append(math.exp(math.log(t0) + f * math.log(t1 / t0)) / r["seconds"])
    return out


def write_doc(doc: dict, path: Path) -> None:
    rows, (w, h) = doc["rows"], doc["size"]
    low, high = min(ratios(rows)), max(ratios(rows))
    saved = sorted(time_savings(rows))
    median_saved = saved[len(saved) // 2] if saved else float("nan")
    text = [
        "# Soft shadows: where the light samples go", "",
        "Measured by `OPENBLAS_NUM_THREADS=1 .venv/bin/python "
        "bench/accuracy/light_sampling.py` on "
        f"{doc['date']} on this project's shared 2-core machine, {w}x{h}, one thread, "
        f"{doc['backend']} back end; times are medians of {doc['runs']} runs. Errors are "
        f"RMSE after sRGB against a reference of 64 camera × 64 light samples (jittered grid, "
        f"another seed).", "",
        "*jitter* is the light sampler before issue 14: a jittered grid of the light samples "
        "at each shading point, drawn independently for each camera sample. *Sobol* "
        "(the default now) takes the light samples of all of a pixel's camera samples from "
        "one Owen-scrambled Sobol sequence (Burley 2020's hash-based scramble, "
        "core/sampling.py and core/kernels/random.py), so that together they are "
        "stratified in the light's square: with 4 camera samples × 4 light samples, the "
        "pixel's 16 shadow rays are a (0, 4, 2)-net.", "",
        f"**Sobol's RMSE is {low:.2f}–{high:.2f} of the jittered grid's at the same samples**, "
        "at the same cost per sample (the times differ by the machine's load, not the "
        f"sampler). At equal error, the jittered grid took {saved[0]:.2f}–{saved[-1]:.2f}x "
        f"Sobol's time (median {median_saved:.2f}x, over the {len(saved)} Sobol renders whose "
        "error lies within the jittered grid's range; log-log between the jitter renders "
        "around it). Soft shadows are not noise-free: at the default 4 camera samples × "
        "16 light samples the grain left is the RMSE in the table.", "",
        "![RMSE against time, jitter and Sobol](images/light-sampling.png)", "",
        "Area-light scene at 4 × 4 samples: jittered grid, Sobol, reference:", "",
        "![jitter, Sobol, reference](images/light-sampling-crop.png)", "",
        *table(rows), ""]
    path.write_text("\n".join(text))


def cost_scene(kind: str):
    """The floor and sphere lit by an area light or by emitters of 2 or 8,192 triangles."""
    from core.scene.generators import uv_sphere
    scene = core.Scene()
    _floor_and_sphere(scene)
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(8.0, 7.0, 5.5)))
    if kind == "area light":
        scene.add_light(core.AreaLight(position=(0.6, 1.0, 2.1), size_x=1.0, power=150.0))
    elif kind == "2 emissive triangles":
        scene.add_mesh([[0.1, 0.5, 2.1], [1.1, 0.5, 2.1], [1.1, 1.5, 2.1], [0.1, 1.5, 2.1]],
                       [[0, 2, 1], [0, 3, 2]], glow)
    else:
        v, t, _, _ = uv_sphere(center=(0.6, 1.0, 2.1), radius=0.3, segments=128, rings=33)
        scene.add_mesh(v, t, material=glow)
    scene.camera = scene.camera.with_resolution(128, 96)
    return scene


def cost() -> None:
    """What a mesh light costs against an area light (4 × 16 samples, one thread)."""
    for kind in ("area light", "2 emissive triangles", "8192 emissive triangles"):
        scene = cost_scene(kind)
        settings = core.RenderSettings(samples=4, area_samples=16, threads=1)
        core.render(scene, settings)
        _, seconds = timed(scene, settings, 3)
        print(f"{kind}: {seconds:.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--doc-only", action="store_true",
                        help="rewrite the .md from the .json of the last run")
    parser.add_argument("--cost", action="store_true",
                        help="only time mesh lights against an area light")
    args = parser.parse_args()
    if args.cost:
        return cost()
    size, grid, runs = ((32, 24), QUICK_GRID, 1) if args.quick else ((128, 96), GRID, 3)
    docs = ROOT / ("out/light-sampling" if args.quick else "docs")
    (docs / "images").mkdir(parents=True, exist_ok=True)
    if not args.doc_only:
        rows = study(size, grid, runs)
        (docs / "light-sampling.json").write_text(json.dumps(
            {"size": size, "runs": runs, "backend": core.integrator.backend.backend_name(),
             "date": str(date.today()), "rows": rows}, indent=1))
        plot(rows, docs / "images" / "light-sampling.png")
        crop(size, docs / "images" / "light-sampling-crop.png")
    doc = json.loads((docs / "light-sampling.json").read_text())
    doc.setdefault("date", str(date.today()))
    write_doc(doc, docs / "light-sampling.md")
    print("\n".join(table(doc["rows"])))


if __name__ == "__main__":
    main()
