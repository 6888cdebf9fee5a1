"""Instances stay instances, measured: 200,000 geometry-nodes instances of a 4,992-triangle
UV sphere (10⁹ triangles if flattened) rendered through the add-on in Blender (bpy 4.5)
at 320x180, each case in a fresh process whose peak RSS is read when it exits:

    .venv/bin/python bench/performance/instances.py          # its section of docs/performance.md
    .venv/bin/python bench/performance/instances.py --quick  # 2,000 instances; writes nothing

"scene only" builds the same scene and evaluates its depsgraph without rendering: what
Blender itself holds, so that the render's own share can be read off. Target: peak RSS of
the whole render ≤ 2 GB.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGET_BYTES = 2 * 10**9
WIDTH, HEIGHT = 320, 180
SEGMENTS, RINGS = 64, 40        # 2·64·38 + 2·64 = 4,992 triangles


def child(count: int, render: bool) -> dict:
    """Build the scene (and render it) inside this process; what happened, as a dict."""
    sys.path[:0] = [str(ROOT), str(ROOT / "scenes")]
    import bpy
    import demo
    demo.load_addon()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "WHITTED"
    sc.render.resolution_x, sc.render.resolution_y = WIDTH, HEIGHT
    sc.render.resolution_percentage = 100
    sc.whitted.samples = 1
    side = math.ceil(math.sqrt(count))
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side - 1, y_subdivisions=side - 1,
                                    size=60.0)
    grid = bpy.context.object
    _instance_spheres_on_points(bpy, grid, count)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location, cam.rotation_euler = (0.0, -40.0, 18.0), (math.radians(66), 0.0, 0.0)
    sc.collection.objects.link(cam)
    sc.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.rotation_euler = (0.6, 0.2, 0.3)
    sc.collection.objects.link(sun)
    start = time.perf_counter()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    instances = sum(1 for i in depsgraph.object_instances if i.is_instance)
    out = {"instances": instances, "evaluate_s": time.perf_counter() - start}
    if render:
        from whitted.addon import engine
        sc.render.filepath = str(ROOT / "out" / "bench-instances.png")
        start = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        out["render_s"] = time.perf_counter() - start
        stats = dict(engine.LAST_STATS)
        out |= {"export_s": stats.get("export_seconds"),
                "triangles": stats.get("triangles"), "engine_wall_s": stats.get("wall_seconds")}
        import whitted
        whitted.unregister()     # bpy 4.5 hangs at exit while an engine is registered
    return out


def _instance_spheres_on_points(bpy, grid, count: int) -> None:
    tree = bpy.data.node_groups.new("instancer", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, links = tree.nodes, tree.links
    points, out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    # Exactly `count` points: the grid's first `count` vertices.
    index, less, delete = (nodes.new("GeometryNodeInputIndex"), nodes.new("FunctionNodeCompare"),
                           nodes.new("GeometryNodeDeleteGeometry"))
    less.data_type, less.operation = "INT", "GREATER_EQUAL"
    less.inputs[3].default_value = count
    delete.domain = "POINT"
    on_points, ball = nodes.new("GeometryNodeInstanceOnPoints"), nodes.new("GeometryNodeMeshUVSphere")
    ball.inputs["Segments"].default_value, ball.inputs["Rings"].default_value = SEGMENTS, RINGS
    ball.inputs["Radius"].default_value = 0.06
    links.new(index.outputs[0], less.inputs[2])
    links.new(points.outputs[0], delete.inputs["Geometry"])
    links.new(less.outputs[0], delete.inputs["Selection"])
    links.new(delete.outputs[0], on_points.inputs["Points"])
    links.new(ball.outputs["Mesh"], on_points.inputs["Instance"])
    links.new(on_points.outputs["Instances"], out.inputs[0])
    grid.modifiers.new("instancer", "NODES").node_group = tree


def measure(count: int, render: bool) -> dict:
    """One case in a fresh process: its report, with the peak RSS it read of itself."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--child", str(count)]
                          + ([] if render else ["--scene-only"]),
                          stdout=subprocess.PIPE, text=True, cwd=ROOT, timeout=3600)
    if done.returncode:
        raise RuntimeError(f"the {count:,}-instance case failed (exit {done.returncode})")
    report = json.loads(done.stdout.strip().splitlines()[-1])
    return report | {"process_s": time.perf_counter() - start, "count": count,
                     "case": "render" if render else "scene only"}


def report_lines(rows: list) -> list[str]:
    render = next(r for r in rows if r["case"] == "render")
    base = next(r for r in rows if r["case"] == "scene only")
    flat = render["count"] * 2 * SEGMENTS * (RINGS - 1)
    ok = "met" if render["peak_rss_bytes"] <= TARGET_BYTES else "NOT met"
    lines = ["## Instances stay instances (bench/performance/instances.py)", "",
             f"Measured by `.venv/bin/python bench/performance/instances.py` (bpy 4.5) on "
             f"{date.today().isoformat()} on this project's 2-core shared machine (noisy), "
             f"one run, each case in a fresh process, peak RSS (the kernel's ru_maxrss) read "
             f"by the process after its work. The export is mostly the Python walk over "
             f"`depsgraph.object_instances` (about "
             f"{render['export_s'] / render['count'] * 1e6:.0f} µs an instance).",
             "",
             f"{render['count']:,} geometry-nodes instances of a {2 * SEGMENTS * (RINGS - 1):,}"
             f"-triangle UV sphere ({flat:,} triangles if flattened), {WIDTH}x{HEIGHT}, 1 "
             f"sample, rendered through the add-on (`bpy.ops.render.render`).", "",
             "| case | peak RSS | whole process s | render s | export s |", "|---|---|---|---|---|"]
    for r in rows:
        export = f"{r['export_s']:.1f}" if r.get("export_s") is not None else "–"
        rend = f"{r['render_s']:.1f}" if "render_s" in r else "–"
        lines.append(f"| {r['case']} | {r['peak_rss_bytes'] / 2**30:.2f} GiB | "
                     f"{r['process_s']:.1f} | {rend} | {export} |")
    lines += ["", f"Target: peak RSS ≤ 2 GB — {render['peak_rss_bytes'] / 1e9:.2f} GB, {ok}. "
              f"Blender itself, holding the scene and its evaluated instances, peaks at "
              f"{base['peak_rss_bytes'] / 1e9:.2f} GB; flattened, the triangles alone would "
              f"take {flat * 150 / 1e9:.0f} GB at the render budget's 150 bytes a triangle. "
              f"Figures in docs/performance-instances.json."]
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--count", type=int, default=200_000)
    parser.add_argument("--child", type=int)
    parser.add_argument("--scene-only", action="store_true")
    args = parser.parse_args(argv)
    if args.child is not None:
        report = child(args.child, not args.scene_only)
        import resource     # the kernel's peak resident set of this process (KiB on Linux)
        report["peak_rss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        print(json.dumps(report))
        sys.stdout.flush()
        os._exit(0)          # bpy 4.5 may hang at exit
    count = 2_000 if args.quick else args.count
    rows = [measure(count, render=False), measure(count, render=True)]
    for r in rows:
        print(json.dumps(r))
    if args.quick:
        return
    sys.path.insert(0, str(ROOT))
    from bench.common.sections import update_section
    update_section(ROOT / "docs" / "performance.md", "instances", report_lines(rows))
    (ROOT / "docs" / "performance-instances.json").write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
