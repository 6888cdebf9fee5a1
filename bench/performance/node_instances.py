"""Export cost of per-instance materials: the gallery's shader-node scene with 2,000
sprinkles (collection instances whose colour comes from Object Info Random → ColorRamp),
exported once; wall and CPU seconds, and how many core materials the instances share.

    python bench/performance/node_instances.py        (the bpy wheel's Python)
"""
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "addon"))
from blender_helpers import bpy  # noqa: E402  (links the checkout as `whitted`)

INSTANCES = 2000


def main():
    from bench.gallery.scenes import nodes as gallery
    import whitted
    whitted.register()
    try:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        sc = bpy.context.scene
        gallery.build(sc)
        parts = bpy.data.collections["sprinkle parts"]
        for i in range(30, INSTANCES):
            inst = bpy.data.objects.new(f"sprinkle{i:04d}", None)
            inst.instance_type, inst.instance_collection = "COLLECTION", parts
            inst.location = (math.cos(i) * 2, math.sin(i * 1.3) * 2, 0.06)
            sc.collection.objects.link(inst)
        from whitted.addon.export import export_scene
        depsgraph = bpy.context.evaluated_depsgraph_get()
        wall, cpu = time.perf_counter(), time.process_time()
        exported = export_scene(depsgraph)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        print(f"{INSTANCES} instances: export {wall:.2f} s wall, {cpu:.2f} s CPU, "
              f"{len(exported.scene.materials)} core materials, {exported.objects} objects")
    finally:
        whitted.unregister()


if __name__ == "__main__":
    main()
