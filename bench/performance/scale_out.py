"""Distribution on Dask, measured on this machine: its overhead, tile balance, bundles.

    .venv/bin/python bench/performance/scale_out.py            # about 10 minutes on 2 cores
    .venv/bin/python bench/performance/scale_out.py --json-lists   # + the scene as JSON lists

1. three_spheres at 1920x1080 (the file's settings): 1 process x 2 threads against 2 local
   Dask workers x 1 thread each, in 4x4 tiles; every distributed image is checked bit for
   bit against the serial one.
2. Makespan of equal-area against cost-balanced tiles (1x2: one tile per worker, and 4x4).
3. The 1M-triangle terrain as a bundle: save and load time, size; scattering it to the
   workers; with --json-lists, the same scene as plain JSON lists (save_scene) beside it.
4. From these figures, on paper: 8 / 64 / 512 workers for an animation and a 16K frame.

Writes docs/performance-distributed.json and its section of docs/performance.md.
OpenBLAS is held to one thread (Dask's nanny does the same for its workers), so that its
spinning threads do not eat the second core (../shared/ENVIRONMENT.md).
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import json  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# This file's folder first on sys.path could shadow a package of that name, here and in the
# spawned workers (bench/distributed.py once shadowed Dask's `distributed`): import the
# benchmarks' helpers through the bench package instead.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.distributed.jobs import dask_runner, render_tiles  # noqa: E402
from core.io.scenefile import load_scene_with_settings  # noqa: E402
from core.distributed.tiles import Assembly, balanced_tiles, draft_cost, grid_tiles  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from bench.common.timing import median_seconds  # noqa: E402

DOCS = ROOT / "docs"
RESULTS = DOCS / "performance-distributed.json"
WIDTH, HEIGHT = 1920, 1080
# Bytes per pixel that come back to the client: RGBA, depth, normal, rays, samples, and the
# direct / reflection / refraction passes, all float32 or int32.
PASS_BYTES = 4 * (4 + 1 + 3 + 1 + 1 + 3 * 3)
GIGABIT = 117e6            # bytes/s one 1 Gbit/s link carries in practice
PIXELS_16K = 15360 * 8640


def frame_scene():
    scene, defaults = load_scene_with_settings(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(WIDTH, HEIGHT)
    return scene, core.RenderSettings(**defaults)


def serial(scene, settings) -> tuple[core.RenderResult, float, float]:
    """The render, its wall time and the CPU seconds it used (all threads)."""
    start, cpu = time.perf_counter(), time.process_time()
    result = core.render(scene, replace(settings, threads=2))
    return result, time.perf_counter() - start, time.process_time() - cpu


def process_cpu_seconds() -> float:
    return time.process_time()


def workers_cpu(runner) -> float:
    """CPU seconds the worker processes have used so far, summed: a measure of the work
    done that other programs on the machine do not inflate as they do wall time."""
    return sum(runner.client.run(process_cpu_seconds).values())


def tiled(runner, scene, settings, windows, reference) -> dict:
    cpu = workers_cpu(runner)
    out = render_tiles(runner, scene, replace(settings, threads=1), windows)
    cpu = workers_cpu(runner) - cpu
    same = np.array_equal(out.image, reference.image) and all(
        np.array_equal(out.passes[k], v) for k, v in reference.passes.items())
    tile_seconds = [t.seconds for t in out.tiles]
    build = [t.stats["seconds"].get("build", 0.0) for t in out.tiles]
    return {"tiles": len(windows), "makespan_s": out.makespan, "identical": bool(same),
            "workers_cpu_s": cpu,
            "tile_seconds_max": max(tile_seconds), "tile_seconds_min": min(tile_seconds),
            "tile_seconds_sum": sum(tile_seconds), "build_seconds_sum": sum(build)}


def frame_measurements() -> dict:
    scene, settings = frame_scene()
    warm = replace(scene, camera=scene.camera.with_resolution(64, 36))
    core.render(warm, settings)          # compiled kernels loaded (or compiled) first
    reference, serial_s, serial_cpu = serial(scene, settings)
    m = {"scene": "three_spheres", "size": [WIDTH, HEIGHT], "settings": settings.__dict__,
         "serial_2_threads_s": serial_s, "serial_cpu_s": serial_cpu,
         "load_average_before": os.getloadavg()[0]}
    print(f"serial 1 process x 2 threads: {serial_s:.1f} s", flush=True)
    start = time.perf_counter()
    with dask_runner(local_workers=2) as runner:
        m["cluster_start_s"] = time.perf_counter() - start
        render_tiles(runner, warm, settings, grid_tiles(64, 36, 2, 1))   # imports, kernels
        start = time.perf_counter()
        cost = draft_cost(scene, replace(settings, threads=2))
        m["draft_pass_s"] = time.perf_counter() - start
        for grid in ((4, 4), (1, 2)):
            name = f"{grid[0]}x{grid[1]}"
            m[f"equal_{name}"] = tiled(runner, scene, settings, grid_tiles(WIDTH, HEIGHT, *grid),
                                       reference)
            m[f"balanced_{name}"] = tiled(runner, scene, settings, balanced_tiles(cost, *grid),
                                          reference)
            print(f"{name}: equal-area {m[f'equal_{name}']['makespan_s']:.1f} s, balanced "
                  f"{m[f'balanced_{name}']['makespan_s']:.1f} s", flush=True)
    # Once more after the tiles, so that a change in the machine's load shows.
    _, m["serial_2_threads_after_s"], m["serial_cpu_after_s"] = serial(scene, settings)
    m["load_average_after"] = os.getloadavg()[0]
    m["assembly_s"] = assembly_seconds(reference)
    return m


def assembly_seconds(reference) -> float:
    """Client time to place 16 tiles of every pass into the 1080p frame (no transfer)."""
    from core.distributed.tiles import TileResult
    tiles = [TileResult(w, reference.image[w[1]:w[3], w[0]:w[2]],
                        {k: v[w[1]:w[3], w[0]:w[2]] for k, v in reference.passes.items()}, {})
             for w in grid_tiles(WIDTH, HEIGHT, 4, 4)]

    def assemble():
        frame = Assembly(WIDTH, HEIGHT)
        for t in tiles:
            frame.add(t)
    return median_seconds(assemble, 3)


def bundle_measurements(json_lists: bool) -> dict:
    scene = core.load_scene(ROOT / "scenes" / "terrain.json")
    m = {"triangles": scene.triangle_count}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "terrain.whitted"
        m["save_s"] = median_seconds(lambda: core.save_bundle(scene, folder), 3)
        m["load_s"] = median_seconds(lambda: core.load_bundle(folder), 3)
        m["bytes"] = sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())
        if json_lists:
            m.update(json_list_measurements(scene, Path(tmp)))
        with dask_runner(local_workers=2) as runner:
            m["scatter_2_workers_s"] = median_seconds(lambda: runner.scatter(scene), 3)
    print(f"bundle: save {m['save_s']:.2f} s, load {m['load_s']:.2f} s, "
          f"{m['bytes'] / 1e6:.1f} MB", flush=True)
    return m


def json_list_measurements(scene, folder: Path) -> dict:
    """The same scene as a plain scene file with the arrays inline (minutes: --json-lists)."""
    as_json = folder / "terrain_lists.json"
    plain = replace(scene, meshes=[replace(mesh, source=None) for mesh in scene.meshes])
    m = {"json_save_s": median_seconds(lambda: core.save_scene(plain, as_json), 1),
         "json_load_s": median_seconds(lambda: core.load_scene(as_json), 1),
         "json_bytes": as_json.stat().st_size}
    print(f"JSON lists: save {m['json_save_s']:.1f} s, load {m['json_load_s']:.1f} s, "
          f"{m['json_bytes'] / 1e6:.0f} MB", flush=True)
    return m


# -- on paper --------------------------------------------------------------------------------
def projections(frame: dict, bundle: dict) -> list[dict]:
    """Speed-up for N workers from the measured per-worker rate, the bundle's size and the
    bytes each pixel sends back, over 1 Gbit/s links; every term is named."""
    # The workers' CPU seconds: one core's rate, less inflated by the machine's other load
    # than the tiles' wall times.
    per_pixel_s = frame["equal_4x4"]["workers_cpu_s"] / (WIDTH * HEIGHT)
    frame_s = per_pixel_s * WIDTH * HEIGHT                 # one 1080p frame on one worker
    bundle_s = bundle["bytes"] / GIGABIT                   # a 1M-triangle frame's bundle
    rows = []
    for workers in (8, 64, 512):
        # Animation: frames are independent; the client's link sends every bundle.
        send = workers * bundle_s                          # per round of `workers` frames
        anim = workers * frame_s / max(frame_s, send)
        # One 16K frame: tiles spread over the workers; the scene is scattered once
        # (Dask's broadcast goes worker to worker: log2 N hops) and every pixel comes back.
        render_16k = per_pixel_s * PIXELS_16K / workers
        scatter = bundle_s * max(1.0, np.log2(workers))
        gather = PIXELS_16K * PASS_BYTES / GIGABIT
        total = render_16k + scatter + gather
        rows.append({"workers": workers, "animation_speedup": anim,
                     "frame16k_render_s": render_16k, "frame16k_scatter_s": scatter,
                     "frame16k_gather_s": gather,
                     "frame16k_speedup": per_pixel_s * PIXELS_16K / total})
    return rows


def crossovers(frame: dict, bundle: dict) -> dict:
    """Worker counts where the link time equals the render time."""
    frame_s = frame["equal_4x4"]["workers_cpu_s"]
    gather = PIXELS_16K * PASS_BYTES / GIGABIT
    return {"animation": frame_s / (bundle["bytes"] / GIGABIT),
            "gather": frame_s / (WIDTH * HEIGHT) * PIXELS_16K / gather}


def section(frame: dict, bundle: dict, paper: list[dict]) -> list[str]:
    crossover = crossovers(frame, bundle)
    e44, b44, e12, b12 = (frame[k] for k in ("equal_4x4", "balanced_4x4", "equal_1x2",
                                             "balanced_1x2"))
    mb = bundle["bytes"] / 1e6
    lines = [
        "## Distributed on Dask (bench/performance/scale_out.py)", "",
        "`.venv/bin/python bench/performance/scale_out.py` on this 2-core machine, "
        "shared with other "
        f"work while it ran (load averages below): wall times of single runs vary by up to "
        f"2x here, CPU times much less. three_spheres at "
        f"{WIDTH}x{HEIGHT} with the file's settings ({frame['settings']['samples']} samples, "
        f"depth {frame['settings']['max_depth']}); each distributed image and pass was "
        f"compared with the serial one (np.array_equal): "
        + ("all identical." if all(frame[k]["identical"] for k in
                                   ("equal_4x4", "balanced_4x4", "equal_1x2", "balanced_1x2"))
           else "NOT all identical."),
        "",
        "| run | wall / makespan | CPU time | slowest tile | fastest tile |",
        "|---|---:|---:|---:|---:|",
        f"| 1 process x 2 threads (`core.render`), before | {frame['serial_2_threads_s']:.1f} s "
        f"| {frame['serial_cpu_s']:.1f} s | | |",
        f"| 1 process x 2 threads, after the tiles | {frame['serial_2_threads_after_s']:.1f} s "
        f"| {frame['serial_cpu_after_s']:.1f} s | | |",
    ]
    for name, r in (("4x4 equal-area", e44), ("4x4 cost-balanced", b44),
                    ("1x2 equal-area", e12), ("1x2 cost-balanced", b12)):
        lines.append(f"| 2 Dask workers x 1 thread, {name} | {r['makespan_s']:.1f} s | "
                     f"{r['workers_cpu_s']:.1f} s | {r['tile_seconds_max']:.1f} s | "
                     f"{r['tile_seconds_min']:.1f} s |")
    serial_s = (frame["serial_2_threads_s"] + frame["serial_2_threads_after_s"]) / 2
    overhead = e44["makespan_s"] / serial_s - 1
    serial_cpu = (frame["serial_cpu_s"] + frame["serial_cpu_after_s"]) / 2
    cpu_overhead = e44["workers_cpu_s"] / serial_cpu - 1
    lines += [
        "",
        f"One-minute load average {frame['load_average_before']:.1f} before and "
        f"{frame['load_average_after']:.1f} after (2 cores). Distribution costs "
        f"{100 * overhead:+.0f} % of wall time against threads in one process (4x4 "
        f"equal-area tiles against the mean of the two serial runs) and "
        f"{100 * cpu_overhead:+.0f} % of CPU time (the workers' CPU seconds against the serial "
        f"process's; CPU time is what the other programs on the machine inflate least): each tile rebuilds the geometry "
        f"({e44['build_seconds_sum']:.2f} s summed over 16 tiles) and renders a one-pixel "
        f"halo, the tiles travel back with all passes ({PASS_BYTES} bytes per pixel; "
        f"assembling 16 tiles took {frame['assembly_s'] * 1e3:.0f} ms), and the LocalCluster "
        f"took {frame['cluster_start_s']:.1f} s to start (not in the makespan). The "
        f"cost-balanced layout comes from a Draft pass at a quarter of the resolution "
        f"({frame['draft_pass_s']:.2f} s, not in the makespan). One tile per worker (1x2, top "
        f"and bottom halves): equal-area {e12['makespan_s']:.1f} s, cost-balanced "
        f"{b12['makespan_s']:.1f} s; "
        f"16 tiles (4x4), where Dask hands a tile to whichever worker is free: "
        f"{e44['makespan_s']:.1f} s against {b44['makespan_s']:.1f} s.",
        "",
        f"Scene bundle of the {bundle['triangles']:,}-triangle terrain: save "
        f"{bundle['save_s']:.2f} s, load {bundle['load_s']:.2f} s (median of 3), {mb:.1f} MB "
        f"(arrays uncompressed in .npz; each file's SHA-256 is checked on load)."
        + (f" The same scene as JSON lists (`save_scene` with the arrays inline, "
           f"`--json-lists`): save {bundle['json_save_s']:.1f} s, load "
           f"{bundle['json_load_s']:.1f} s, {bundle['json_bytes'] / 1e6:.0f} MB."
           if "json_save_s" in bundle else "")
        + f" Scattering it to 2 local workers: {bundle['scatter_2_workers_s']:.2f} s.",
        "",
        "On paper, from these figures (one worker renders a 1080p frame of this scene in "
        f"{e44['workers_cpu_s']:.0f} s of one core, the workers' CPU time above; links of 1 Gbit/s, "
        f"{GIGABIT / 1e6:.0f} MB/s; a 1M-triangle bundle, {mb:.0f} MB, per frame):", "",
        "| workers | animation speed-up | 16K frame: render | scatter | gather | speed-up |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for r in paper:
        lines.append(f"| {r['workers']} | {r['animation_speedup']:.0f}x | "
                     f"{r['frame16k_render_s']:.0f} s | {r['frame16k_scatter_s']:.1f} s | "
                     f"{r['frame16k_gather_s']:.0f} s | {r['frame16k_speedup']:.0f}x |")
    lines += [
        "",
        "An animation scales with the workers until the client's link cannot send bundles as "
        "fast as frames finish: each worker needs one bundle per frame time, so from "
        f"{crossover['animation']:.0f} workers on (frame time / bundle transfer time) the "
        "link is the limit; a shared file system or bundles copied ahead moves it. A 16K "
        f"frame (15360x8640) sends {PIXELS_16K * PASS_BYTES / 1e9:.1f} GB of passes back to "
        "the client; at 1 Gbit/s that gather outlasts the render from "
        f"{crossover['gather']:.0f} workers on, the scatter of the scene (Dask's broadcast "
        "goes from worker to worker) stays small beside it. So from there on the client's "
        "network is the bottleneck of a large frame: fewer passes sent back (the image "
        "alone is 16 of the 76 bytes), or tiles written where they are rendered, would "
        "move it.",
    ]
    return lines


def main() -> None:
    frame = frame_measurements()
    bundle = bundle_measurements("--json-lists" in sys.argv[1:])
    paper = projections(frame, bundle)
    RESULTS.write_text(json.dumps({"frame": frame, "bundle": bundle, "paper": paper},
                                  indent=1, default=str) + "\n")
    update_section(DOCS / "performance.md", "distributed", section(frame, bundle, paper))
    print(f"wrote {RESULTS} and docs/performance.md", flush=True)


if __name__ == "__main__":
    main()
