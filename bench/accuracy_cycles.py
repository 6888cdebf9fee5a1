"""The demo scene through Whitted and through Cycles, against one reference.

Run by bench/accuracy.py in its own process, since it needs bpy: builds scenes/demo.py
with materials both renderers model alike (Lambert, ideal mirror, smooth glass), exports it
with the add-on and studies Whitted on it as bench/accuracy.py does the core scenes, then
renders it with Cycles in the Whitted domain (addon/cycles_domain.py) at each sample count
of the study, timing `bpy.ops.render.render` (scene sync and BVH build included) and
measuring its error against Whitted's reference.
"""
from __future__ import annotations

import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "scenes"))
sys.path.insert(0, str(HERE.parent / "tests" / "support"))   # cycles_domain


def cycles_rows(scene, reference, sample_counts, folder: Path) -> list[dict]:
    import bpy
    from accuracy import LONG_RUN_S
    from metrics import errors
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
    from accuracy import FULL, QUICK, study_scene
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


def demo_in_subprocess(quick: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "demo.pickle"
        cmd = [sys.executable, __file__, str(out)] + (["--quick"] if quick else [])
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)   # Blender's log
        return pickle.loads(out.read_bytes())


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    res = study_demo("--quick" in sys.argv)
    Path(sys.argv[1]).write_bytes(pickle.dumps(res))
