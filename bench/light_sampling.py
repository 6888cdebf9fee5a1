"""Soft shadows: the jittered grid against Owen-scrambled Sobol, error against time.

Three scenes with soft shadows (an area light, an emissive mesh, a point light with a
radius) are rendered with each light sampler over a grid of camera samples × light
samples; each render's RMSE (after sRGB, bench/metrics.py) is taken against a reference of
64 × 64 samples (jittered, another seed), its time is the median of three runs on one
thread. Writes docs/light-sampling.md, docs/light-sampling.json and
docs/images/light-sampling.png (RMSE against seconds) plus a side-by-side crop
docs/images/light-sampling-crop.png.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/light_sampling.py          # ~3 minutes
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/light_sampling.py --quick  # under out/
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).parent))

import core  # noqa: E402
from accuracy_report import save_figure  # noqa: E402
from metrics import errors  # noqa: E402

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
                                   size_x=1.5, power=600.0))
    scene.camera = scene.camera.with_resolution(*size)
    return scene


def mesh_light(size):
    scene = core.Scene()
    _floor_and_sphere(scene)
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(30.0, 27.0, 22.0)))
    scene.add_mesh([[-0.2, 0.8, 1.8], [1.4, 0.8, 1.8], [1.4, 1.2, 2.4], [-0.2, 1.2, 2.4]],
                   [[0, 2, 1], [0, 3, 2]], glow)
    scene.camera = scene.camera.with_resolution(*size)
    return scene


def soft_point(size):
    scene = core.Scene()
    _floor_and_sphere(scene)
    scene.add_light(core.PointLight(position=(1.0, 0.6, 2.0), power=800.0, radius=0.4))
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
    from core.image import linear_to_srgb
    from PIL import Image
    scene = area_light(size)
    images = [core.render(scene, core.RenderSettings(samples=4, area_samples=4, threads=1,
                                                     light_sampler=s)).image
              for s in SAMPLERS]
    images.append(core.render(scene, core.RenderSettings(samples=64, area_samples=64,
                                                         threads=1, seed=99)).image)
    strip = np.concatenate([linear_to_srgb(im[..., :3]) for im in images], axis=1)
    Image.fromarray((np.clip(strip, 0, 1) * 255 + 0.5).astype(np.uint8)).save(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    size, grid, runs = ((32, 24), QUICK_GRID, 1) if args.quick else ((128, 96), GRID, 3)
    docs = ROOT / ("out/light-sampling" if args.quick else "docs")
    (docs / "images").mkdir(parents=True, exist_ok=True)
    rows = study(size, grid, runs)
    (docs / "light-sampling.json").write_text(json.dumps(
        {"size": size, "runs": runs, "backend": core.backend.backend_name(), "rows": rows},
        indent=1))
    plot(rows, docs / "images" / "light-sampling.png")
    crop(size, docs / "images" / "light-sampling-crop.png")
    (docs / "light-sampling.md.table").write_text("\n".join(table(rows)) + "\n")
    print("\n".join(table(rows)))


if __name__ == "__main__":
    main()
