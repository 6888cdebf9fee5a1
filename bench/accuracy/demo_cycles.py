"""The demo scene through Whitted and through Cycles, against one reference.

Run by bench/accuracy/study.py in its own process (bench/accuracy/demo_process.py), since it
needs bpy: builds scenes/demo.py with materials both renderers model alike (Lambert, ideal
mirror, smooth glass), exports it with the add-on and studies Whitted on it as
bench/accuracy/sweeps.py does the core scenes, then
renders it with Cycles in the Whitted domain (addon/cycles_domain.py) at each sample count
of the study, timing `bpy.ops.render.render` (scene sync and BVH build included) and
measuring its error against Whitted's reference.
"""
from __future__ import annotations

import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
sys.path.insert(0, str(ROOT / "tests" / "support"))   # cycles_domain


def cycles_rows(scene, reference, sample_counts, folder: Path) -> list[dict]:
    import bpy
    from bench.accuracy.sweeps import LONG_RUN_S
    from bench.common.metrics import errors
    from cycles_domain import read_render, use_cycles_in_whitted_domain
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    rows = []
    for n in sample_counts:
        use_cycles_in_whitted_domain(scene, n)
        scene.render.filepath = str(folder / f"cycles-{n}.exr")
        times = []
        for _ in range(3):
            start = time.perf_counter()
            bpy.ops.render.render(write_still=True)
            times.append(time.perf_counter() - start)
            if times[0] > LONG_RUN_S / 5:
                break
        row = {"knob": "cycles", "setting": str(n), "seconds": float(np.median(times)),
               "runs": len(times), **errors(read_render(folder / f"cycles-{n}.exr"), reference)}
        rows.append(row)
        print(f"  demo cycles {n}: {row['seconds']:.2f} s, RMSE {row['rmse']:.4f}",
              file=sys.stderr, flush=True)
    return rows


def study_demo(quick: bool) -> dict:
    import demo
    from bench.accuracy.sweeps import FULL, QUICK, study_scene
    study = QUICK if quick else FULL
    whitted = demo.load_addon()
    try:
        from whitted.addon.export import export_scene
        bscene = demo.build(*study.demo_size, agree=True)
        depsgraph = __import__("bpy").context.evaluated_depsgraph_get()
        exported = export_scene(depsgraph)
        base = bscene.whitted.render_settings(
            threads=0, chunk_size=whitted.core.RenderSettings().chunk_size)
        result = study_scene("demo", exported.scene, base, study, render=whitted.core.render,
                             reference_samples=study.demo_reference_samples)
        with tempfile.TemporaryDirectory() as tmp:
            result["cycles"] = cycles_rows(bscene, result["reference_image"],
                                           study.cycles_samples, Path(tmp))
    finally:
        whitted.unregister()     # bpy 4.5 hangs at exit while an engine is registered
    return result


def headline_demo(quick: bool) -> dict:
    """The headline alone (bench/accuracy/headline.py): the agreeing demo at the headline's
    size, a Whitted reference, Whitted's sample counts, adaptive settings and presets, and
    Cycles in the Whitted domain at each sample count, all in this one process and
    interleaved cheap with cheap, dear with dear, so that the machine's load drift hits
    both renderers alike. Kernels are compiled or loaded (core.integrator.render.prepare_backend()) and Cycles
    renders once before any timing. Images are compared with the reference at the end."""
    import os
    import bpy
    import demo
    from dataclasses import replace
    from bench.common.metrics import errors
    from cycles_domain import read_render, use_cycles_in_whitted_domain
    from bench.accuracy import headline_luxcore as lux
    from bench.accuracy.headline import HEADLINE, QUICK_HEADLINE, interleave
    spec = QUICK_HEADLINE if quick else HEADLINE
    start = time.perf_counter()
    whitted = demo.load_addon()
    try:
        from whitted.addon.export import export_scene
        core = whitted.core
        prepared = core.integrator.render.prepare_backend()
        print(f"  headline kernels ready in {time.perf_counter() - start:.1f} s ({prepared})",
              file=sys.stderr, flush=True)
        bscene = demo.build(*spec.size, agree=True)
        exported = export_scene(bpy.context.evaluated_depsgraph_get())
        base = bscene.whitted.render_settings(threads=0,
                                              chunk_size=core.RenderSettings().chunk_size)
        ref_settings = replace(base, samples=spec.reference_samples, max_depth=16,
                               cutoff=1e-4, area_samples=64, adaptive_threshold=0.0,
                               fresnel="exact")
        t0 = time.perf_counter()
        ref = core.render(exported.scene, ref_settings)
        ref_seconds = time.perf_counter() - t0
        print(f"  headline reference {spec.reference_samples} samples: {ref_seconds:.1f} s",
              file=sys.stderr, flush=True)
        whitted_jobs = [("samples", str(n), n, replace(base, samples=n))
                        for n in spec.samples]
        whitted_jobs += [("adaptive", f"{base.samples} → {spec.max_samples} at {t:g}",
                          spec.adaptive_cost,
                          replace(base, adaptive_threshold=t, max_samples=spec.max_samples))
                         for t in spec.thresholds]
        whitted_jobs += [("preset", name, core.preset_settings(name, base).samples,
                          core.preset_settings(name, base)) for name in spec.presets]
        cycles_jobs = [("cycles", str(n), n, n) for n in spec.cycles_samples]
        threads = os.cpu_count()
        lux_missing = None if lux.available() else lux.MISSING
        scene = bscene
        scene.render.image_settings.file_format = "OPEN_EXR"
        scene.render.image_settings.color_depth = "32"
        rows, skipped = {"whitted": [], "cycles": [], "luxcore": []}, []
        lux_check = None
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            use_cycles_in_whitted_domain(scene, 1)      # untimed: Cycles' first render
            scene.render.filepath = str(folder / "warm.exr")
            bpy.ops.render.render(write_still=True)
            lux_jobs = []
            if spec.luxcore_samples and lux_missing is None:
                # Before any timing: LuxCore against Cycles on this scene (also LuxCore's
                # untimed first process).
                lux_check = lux.check(core, exported.scene, base, scene, spec, folder, threads)
                if lux_check["passed"]:
                    lux_jobs = [("luxcore", str(n), n, n) for n in spec.luxcore_samples]
            # Seconds per sample of each renderer's dearest run so far (the cheap ones are
            # mostly fixed cost), with a tenth more for the load to rise.
            rate = {"whitted": (0, 0.0), "cycles": (0, 0.0), "luxcore": (0, 0.0)}
            for kind, (knob, label, cost, what) in interleave(whitted_jobs, cycles_jobs,
                                                              lux_jobs):
                guess = 1.1 * cost * rate[kind][1]
                if time.perf_counter() - start + guess > spec.budget_s:
                    skipped.append({"renderer": kind, "knob": knob, "setting": label,
                                    "estimate_s": guess})
                    print(f"  headline {knob} {label}: skipped, about {guess:.0f} s would "
                          f"pass the {spec.budget_s:.0f} s budget", file=sys.stderr, flush=True)
                    continue
                times, loads, image, extra = [], [], None, {}
                for _ in range(spec.runs):
                    loads.append(os.getloadavg()[0])
                    if kind == "cycles":
                        use_cycles_in_whitted_domain(scene, what)
                        scene.render.filepath = str(folder / f"cycles-{what}.exr")
                        t0 = time.perf_counter()
                        bpy.ops.render.render(write_still=True)
                        times.append(time.perf_counter() - t0)
                    elif kind == "luxcore":     # the worker process, start to exit
                        image, info, wall = lux.render(exported.scene, base, what, threads)
                        times.append(wall)
                        extra = {"spp": info["spp"], "in_process_s": info["seconds"]["total"]}
                    else:
                        t0 = time.perf_counter()
                        result = core.render(exported.scene, what)
                        times.append(time.perf_counter() - t0)
                        image = result.image
                    if times[0] > spec.long_run_s:
                        break
                if kind == "cycles":
                    image = read_render(folder / f"cycles-{what}.exr")
                row = {"knob": knob, "setting": label, "seconds": float(np.median(times)),
                       "times": [float(t) for t in times], "runs": len(times),
                       "load": float(np.mean(loads)), **extra,
                       **errors(image[..., :3], ref.image[..., :3])}
                rows[kind].append(row)
                if cost >= rate[kind][0]:
                    rate[kind] = (cost, min(times) / max(cost, 1))
                print(f"  headline {knob} {label}: {row['seconds']:.2f} s, RMSE "
                      f"{row['rmse']:.4f} (load {row['load']:.1f})", file=sys.stderr, flush=True)
    finally:
        whitted.unregister()     # bpy 4.5 hangs at exit while an engine is registered
    return {"size": list(spec.size), "quick": quick, "rows": rows["whitted"],
            "cycles": rows["cycles"], "luxcore": rows["luxcore"], "luxcore_check": lux_check,
            "luxcore_missing": lux_missing, "luxcore_threads": threads, "skipped": skipped, "prepare": prepared,
            "budget_s": spec.budget_s,
            "reference": {"samples": spec.reference_samples, "max_depth": 16, "cutoff": 1e-4,
                          "area_samples": 64, "seconds": ref_seconds},
            "reference_image": ref.image, "threads": os.cpu_count(),
            "blender": bpy.app.version_string, "seconds": time.perf_counter() - start}


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    if "--headline" in sys.argv:
        res = headline_demo("--quick" in sys.argv)
    else:
        res = study_demo("--quick" in sys.argv)
    Path(sys.argv[1]).write_bytes(pickle.dumps(res))
