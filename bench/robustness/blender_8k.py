"""Film memory and Esc latency of a big render inside Blender (issue 13, items 6 and 7).

    .venv/bin/python bench/robustness/blender_8k.py memory whitted [--size 8000]
    .venv/bin/python bench/robustness/blender_8k.py memory blender [--size 8000]
    .venv/bin/python bench/robustness/blender_8k.py esc tracing|writeback [--size 8000] [--at 3]

Each run prints one JSON line and must have a process of its own: ru_maxrss is the
process's peak. The scene is a plane, a sphere and a sun at 1 sample, adaptive
anti-aliasing off, no pass but Combined (the Z pass too for `esc writeback`, so that the
final write-back has something to write).

Blender's own buffers are separated from ours by rendering the same frame through a
stand-in engine (`memory blender`): registered beside Whitted in the same kind of process
(add-on loaded, kernels warmed up by the same small render), it writes the whole frame in
the same row tiles through the same RowWriter, but traces nothing. Its peak is Blender's
render result and everything the process holds anyway; Whitted's peak minus it is what
Whitted itself adds, divided by the pixel count for bytes per pixel.

Esc is simulated by patching the engine's escape_pressed to answer True from a moment on
(`--at` seconds into the render, or for `writeback` that long after the core render
has returned, while the tiles go to Blender); the latency is from that moment (not from
the first poll that sees it) to the engine's render() returning.
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402
import demo  # noqa: E402  (load_addon: this checkout as the `whitted` package)

MiB = 2 ** 20


class StandInEngine(bpy.types.RenderEngine):
    """Fills the render result with black in Whitted's row tiles, tracing nothing."""
    bl_idname = "WHITTED_STANDIN"
    bl_label = "Whitted stand-in (bench)"

    def render(self, depsgraph):
        from whitted.addon.result import RowWriter
        sc = depsgraph.scene
        width, height = sc.render.resolution_x, sc.render.resolution_y
        writer = RowWriter(self, (0, 0, width, height), depsgraph.view_layer.name)
        run = np.zeros((16384, 4), np.float32)       # Whitted's chunk at 1 sample
        for first in range(0, width * height, len(run)):
            writer.add(first, run[:min(len(run), width * height - first)])


def build_scene(size: int, engine: str, z_pass: bool) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=20)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(0, 0, 1))
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (0.6, 0.2, 0.0)
    sc.collection.objects.link(sun)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location, cam.rotation_euler = (0, -8, 4), (1.1, 0, 0)
    sc.collection.objects.link(cam)
    sc.camera = cam
    sc.render.engine = engine
    sc.render.resolution_x = sc.render.resolution_y = size
    sc.render.resolution_percentage = 100
    sc.whitted.samples = 1
    sc.whitted.adaptive_threshold = 0.0
    sc.whitted.max_depth = 2
    layer = bpy.context.view_layer
    layer.use_pass_z = z_pass
    layer.use_pass_normal = False


def rss_mib() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def warm_up() -> None:
    """Imports, kernel cache loads and Blender's first-render set-up, at 64x64."""
    build_scene(64, "WHITTED", z_pass=False)
    bpy.ops.render.render()


def memory(kind: str, size: int) -> dict:
    warm_up()
    build_scene(size, "WHITTED" if kind == "whitted" else StandInEngine.bl_idname, False)
    before = rss_mib()
    start = time.perf_counter()
    bpy.ops.render.render()
    from whitted.addon import engine
    return {"case": f"memory {kind}", "size": size, "rss_before_mib": before,
            "peak_mib": peak_mib(), "seconds": time.perf_counter() - start,
            "cancelled": engine.LAST_STATS.get("cancelled") if kind == "whitted" else None}


def esc(when: str, size: int, at: float) -> dict:
    from whitted.addon import engine
    warm_up()
    build_scene(size, "WHITTED", z_pass=(when == "writeback"))
    marks: dict = {}
    traced = threading.Event()
    core_render = engine.core_render

    def render_then_mark(*args, **kwargs):
        result = core_render(*args, **kwargs)
        marks["traced"] = time.perf_counter()
        traced.set()
        return result

    def escape_pressed(self):
        now = time.perf_counter()
        since = marks["traced"] if when == "writeback" and traced.is_set() else \
            marks["start"] if when == "tracing" else None
        down = since is not None and now - since >= at
        if down:     # the moment Esc went down, not the first poll that saw it
            marks.setdefault("esc", since + at)
        return down

    inner = engine.WhittedRenderEngine._render

    def timed_render(self, depsgraph):
        marks["start"] = time.perf_counter()
        try:
            inner(self, depsgraph)
        finally:
            marks["returned"] = time.perf_counter()

    engine.core_render = render_then_mark
    engine.WhittedRenderEngine.escape_pressed = escape_pressed
    engine.WhittedRenderEngine._render = timed_render
    bpy.ops.render.render()
    stats = engine.LAST_STATS
    return {"case": f"esc {when}", "size": size,
            "esc_after_s": marks.get("esc", float("nan")) - marks["start"],
            "latency_s": marks["returned"] - marks.get("esc", float("nan")),
            "render_s": marks["returned"] - marks["start"],
            "core_render_s": marks.get("traced", float("nan")) - marks["start"],
            "cancelled_in_core": stats.get("cancelled"),
            "camera_rays": stats.get("rays", {}).get("camera")}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("what", choices=["memory", "esc"])
    parser.add_argument("case", choices=["whitted", "blender", "tracing", "writeback"])
    parser.add_argument("--size", type=int, default=8000)
    parser.add_argument("--at", type=float, default=3.0)
    args = parser.parse_args()
    whitted = demo.load_addon()
    bpy.utils.register_class(StandInEngine)
    try:
        out = (memory(args.case, args.size) if args.what == "memory"
               else esc(args.case, args.size, args.at))
    finally:
        bpy.utils.unregister_class(StandInEngine)
        whitted.unregister()        # bpy 4.5 hangs at exit while an engine is registered
    print(json.dumps(out))


if __name__ == "__main__":
    main()
