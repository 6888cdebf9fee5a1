"""Throughput benchmark: the whole renderer against raw embreex on the same number of rays.

For each bundled scene at 1920x1080 (4 samples): wall time, rays per kind, renderer rays/s,
raw embreex rays/s (closest-hit queries of the same count, same chunking and threads),
peak RSS; the 2-thread / 1-thread speed-up; peak RSS at 3840x2160. Each measurement runs in
its own process so that peak RSS belongs to it alone. Writes docs/performance.md.

    .venv/bin/python bench/throughput.py            # the full run (about 10 minutes)
    .venv/bin/python bench/throughput.py --quick    # 480x270, for a smoke test
"""
from __future__ import annotations

import argparse
from datetime import date
import json
import resource
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.generators import uv_sphere  # noqa: E402
from core.image import write_image  # noqa: E402
from core.scenefile import load_scene_with_settings  # noqa: E402
from core.shapes import plane_basis  # noqa: E402
from sections import update_section  # noqa: E402

SCENES = ("three_spheres", "glass_stack", "terrain")


def embree_scene_for(scene):
    """The scene's triangles; spheres become 20k-triangle meshes, planes large quads."""
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
    es = rtcore_scene.EmbreeScene()
    for m in scene.meshes:
        TriangleMesh(es, m.vertices.astype(np.float32), m.triangles)
    for s in scene.spheres:
        v, t, _, _ = uv_sphere(s.center, s.radius, segments=100, rings=101)
        TriangleMesh(es, v.astype(np.float32), t)
    for p in scene.planes:
        u, w = plane_basis(p.normal)
        q = np.array([p.point + 1e3 * (a * u + b * w) for a, b in ((-1, -1), (1, -1), (1, 1),
                                                                   (-1, 1))])
        TriangleMesh(es, q.astype(np.float32), np.array([[0, 1, 2], [0, 2, 3]], np.int32))
    return es


def raw_embree_rays_per_second(scene, ray_count: int, threads: int, chunk: int) -> float:
    """Closest-hit queries only, on camera rays through the same image, as fast as they go."""
    es = embree_scene_for(scene)
    cam = scene.camera
    n = min(ray_count, 4 * chunk * threads)
    rng = np.random.default_rng(0)
    o, d, _ = cam.generate_rays(rng.uniform(0, cam.width, n), rng.uniform(0, cam.height, n))
    o = np.ascontiguousarray(o, np.float32)
    d = np.ascontiguousarray(d, np.float32)
    es.run(o[:1], d[:1])                       # commit outside the timing
    spans = [(s % n, min(s % n + chunk, n)) for s in range(0, ray_count, chunk)]

    def run(span):
        a, b = span
        es.run(o[a:b], d[a:b], output=1)
        return b - a

    start = time.perf_counter()
    with ThreadPoolExecutor(threads) as pool:
        traced = sum(pool.map(run, spans))
    return traced / (time.perf_counter() - start)


def measure_one(name: str, width: int, height: int, threads: int, raw: bool) -> dict:
    scene, defaults = load_scene_with_settings(ROOT / "scenes" / f"{name}.json")
    scene.camera = scene.camera.with_resolution(width, height)
    settings = core.RenderSettings(samples=4, max_depth=defaults.get("max_depth", 8),
                                   threads=threads)
    start = time.perf_counter()
    result = core.render(scene, settings)
    wall = time.perf_counter() - start
    rays = result.stats["rays"]
    total = sum(rays.values())
    out = {"scene": name, "width": width, "height": height, "threads": threads,
           "wall_s": wall, "rays": rays, "rays_per_s": total / wall,
           "seconds": result.stats["seconds"], "triangles": scene.triangle_count,
           "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    if raw:
        out["raw_embree_rays_per_s"] = raw_embree_rays_per_second(
            scene, total, settings.thread_count, settings.chunk_size)
    if width == 1920 and threads != 1:
        write_image(result.image, ROOT / "docs" / "images" / f"{name}.png")
    return out


def in_subprocess(*args) -> dict:
    cmd = [sys.executable, __file__, "--one", *map(str, args)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def write_report(rows, scaling, big, path: Path, quick: bool) -> None:
    lines = ["## Rendering throughput (bench/throughput.py)", "",
             "Measured by `bench/throughput.py`" + (" --quick" if quick else "") +
             f" on {date.today().isoformat()} on this project's 2-core machine (one run; "
             "these machines are noisy).", "",
             "## Whole renderer against raw embreex", "",
             "Renderer rays/s counts every ray it traced (camera, shadow, reflection, "
             "refraction) over the wall time of `core.render`, NumPy shading included. Raw "
             "embreex is `run()` closest-hit queries alone, on the same number of rays, the "
             "same chunk size and thread count, measured in the same process right after.", "",
             "| scene | triangles | size | wall s | camera | shadow | reflection | refraction "
             "| renderer Mrays/s | raw embreex Mrays/s | share | peak RSS MiB |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ry = r["rays"]
        share = r["rays_per_s"] / r["raw_embree_rays_per_s"]
        lines.append(f"| {r['scene']} | {r['triangles']:,} | {r['width']}x{r['height']} | "
                     f"{r['wall_s']:.1f} | {ry['camera']:,} | {ry['shadow']:,} | "
                     f"{ry['reflection']:,} | {ry['refraction']:,} | "
                     f"{r['rays_per_s'] / 1e6:.2f} | {r['raw_embree_rays_per_s'] / 1e6:.2f} | "
                     f"{100 * share:.0f} % | {r['peak_rss_mib']:.0f} |")
    lines += ["", "Time per stage (seconds summed over threads) for each scene:", "",
              "| scene | build | camera | intersect | shadow | shade | film |",
              "|---|---|---|---|---|---|---|"]
    for r in rows:
        s = r["seconds"]
        lines.append(f"| {r['scene']} | " + " | ".join(f"{s[k]:.2f}" for k in
                     ("build", "camera", "intersect", "shadow", "shade", "film")) + " |")
    lines += ["", "## Threads", "", "| scene | 1 thread s | 2 threads s | speed-up |",
              "|---|---|---|---|"]
    for name, one, two in scaling:
        lines.append(f"| {name} | {one:.1f} | {two:.1f} | {one / two:.2f}x |")
    shares = [r["rays_per_s"] / r["raw_embree_rays_per_s"] for r in rows]
    speedups = [one / two for _, one, two in scaling]
    verdict = lambda ok: "met" if ok else "not met"
    lines += ["", "## Targets (issue 2)", "",
              "| target | reached | |", "|---|---|---|",
              f"| renderer rays/s >= 50 % of raw embreex | {min(shares) * 100:.0f}–"
              f"{max(shares) * 100:.0f} % | {verdict(min(shares) >= 0.5)} |",
              f"| 2 threads >= 1.7x one thread | {min(speedups):.2f}–{max(speedups):.2f}x | "
              f"{verdict(min(speedups) >= 1.7)} |",
              f"| {big['width']}x{big['height']} at 4 samples below 2 GiB peak RSS | "
              f"{big['peak_rss_mib']:.0f} MiB | {verdict(big['peak_rss_mib'] < 2048)} |", "",
              "Where the time goes: the stage table shows shading (NumPy, float64, on (N, 3) "
              "arrays) costing several times the Embree queries, and NumPy's many short "
              "operations hold the GIL between `run()` calls, which caps the two-thread "
              "speed-up. The terrain, where Embree's traversal of a 1M-triangle mesh is a "
              "larger share of the work, comes closest to the throughput target."]
    lines += ["", "## Memory at high resolution", "",
              f"{big['scene']} at {big['width']}x{big['height']}, 4 samples: peak RSS "
              f"{big['peak_rss_mib']:.0f} MiB, {big['wall_s']:.1f} s. Rays are traced in "
              f"chunks of `chunk_size` (65,536), so only the image grows with resolution.", "",
              "## Pictures", "", "![three spheres](images/three_spheres.png)", "",
              "![glass stack](images/glass_stack.png)", "", "![terrain](images/terrain.png)",
              ""]
    update_section(path, "throughput", lines)
    path.with_suffix(".json").write_text(json.dumps({"rows": rows, "scaling": scaling,
                                                     "big": big}, indent=1) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--one", nargs=5, metavar=("SCENE", "W", "H", "THREADS", "RAW"))
    args = ap.parse_args()
    if args.one:
        name, w, h, th, raw = args.one
        print(json.dumps(measure_one(name, int(w), int(h), int(th), raw == "1")))
        return
    w, h = (480, 270) if args.quick else (1920, 1080)
    rows, scaling = [], []
    for name in SCENES:
        row = in_subprocess(name, w, h, 2, 1)
        one = in_subprocess(name, w, h, 1, 0)
        rows.append(row)
        scaling.append((name, one["wall_s"], row["wall_s"]))
        print(f"{name}: {row['wall_s']:.1f} s, {row['rays_per_s'] / 1e6:.2f} Mrays/s "
              f"(raw embreex {row['raw_embree_rays_per_s'] / 1e6:.2f}), 1 thread "
              f"{one['wall_s']:.1f} s, peak RSS {row['peak_rss_mib']:.0f} MiB", flush=True)
    bw, bh = (960, 540) if args.quick else (3840, 2160)
    big = in_subprocess("three_spheres", bw, bh, 2, 0)
    print(f"three_spheres {bw}x{bh}: peak RSS {big['peak_rss_mib']:.0f} MiB, "
          f"{big['wall_s']:.1f} s")
    target = ROOT / "docs" / ("performance-quick.md" if args.quick else "performance.md")
    write_report(rows, scaling, big, target, args.quick)
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
