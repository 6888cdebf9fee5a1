"""Cost of instances whose material reads Object Info: the gallery's shader-node scene with
N sprinkles (collection instances coloured by Object Info Random → ColorRamp), exported
once and rendered once at 64x36, 1 sample, each N in a process of its own; export and
render wall seconds, core materials, and the process's peak RSS.

`--linear` makes the ramp linear, so that every instance has a colour of its own (the
case of a real grass file: Random into a smooth ramp); the gallery's ramp is constant,
four colours, which folded materials share.

    python bench/performance/node_instances.py [--linear] [N ...]   (the bpy wheel's Python)
"""
import math
import resource
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COUNTS = (2000, 10000)


def _stable_link() -> Path:
    """The checkout as `whitted` under a path that stays the same from run to run: Numba's
    cache of the kernels is found by the path it was compiled under (blender_helpers'
    link is a fresh temporary folder, which would compile them cold in every process)."""
    folder = Path(tempfile.gettempdir()) / f"whitted-bench-{zlib.crc32(bytes(ROOT)):08x}"
    folder.mkdir(exist_ok=True)
    link = folder / "whitted"
    if not link.exists():
        link.symlink_to(ROOT, target_is_directory=True)
    return folder


def one(count: int, linear: bool) -> str:
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "tests" / "addon"))
    sys.path.insert(0, str(_stable_link()))
    import whitted                   # before blender_helpers puts its own link first
    from blender_helpers import bpy
    from bench.gallery.scenes import nodes as gallery
    whitted.register()
    try:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        sc = bpy.context.scene
        gallery.build(sc)
        if linear:
            ramp = next(n for n in bpy.data.materials["sprinkles"].node_tree.nodes
                        if n.bl_idname == "ShaderNodeValToRGB")
            ramp.color_ramp.interpolation = "LINEAR"
        parts = bpy.data.collections["sprinkle parts"]
        for i in range(30, count):
            inst = bpy.data.objects.new(f"sprinkle{i:05d}", None)
            inst.instance_type, inst.instance_collection = "COLLECTION", parts
            inst.location = (math.cos(i) * 2, math.sin(i * 1.3) * 2, 0.06)
            sc.collection.objects.link(inst)
        from whitted.addon.export import export_scene
        from whitted import core
        depsgraph = bpy.context.evaluated_depsgraph_get()
        wall = time.perf_counter()
        exported = export_scene(depsgraph)
        export_s = time.perf_counter() - wall
        scene = exported.scene
        scene.camera.width, scene.camera.height = 64, 36
        wall = time.perf_counter()
        core.render(scene, core.RenderSettings(samples=1, area_samples=1))
        render_s = time.perf_counter() - wall
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        return (f"{count} instances: export {export_s:.2f} s, render 64x36 {render_s:.2f} s, "
                f"{len(scene.materials)} core materials, peak RSS {peak_mb:.0f} MB")
    finally:
        whitted.unregister()


def main():
    args = sys.argv[1:]
    if args and args[0] == "--one":
        print(one(int(args[1]), args[2] == "linear"), flush=True)
        return
    linear = "--linear" in args
    counts = [int(a) for a in args if a.isdigit()] or COUNTS
    for count in counts:
        out = subprocess.run([sys.executable, __file__, "--one", str(count),
                              "linear" if linear else "constant"], capture_output=True,
                             text=True)
        lines = [ln for ln in out.stdout.splitlines() if "instances:" in ln]
        print(lines[-1] if lines else out.stderr[-2000:], flush=True)


if __name__ == "__main__":
    main()
