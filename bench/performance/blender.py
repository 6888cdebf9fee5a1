"""The Blender side's cost: exporting big meshes and many instances, and the add-on's
overhead over core.render on the demo scene. Runs inside bpy (the project's venv):

    .venv/bin/python bench/performance/blender.py          # its section of docs/performance.md
    .venv/bin/python bench/performance/blender.py --quick  # smaller, a smoke test; writes nothing
"""
from __future__ import annotations

import argparse
from datetime import date
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scenes"))
sys.path.insert(0, str(ROOT / "tests" / "support"))   # cycles_domain

import bpy  # noqa: E402
import demo  # noqa: E402  (scenes/demo.py: builds the demo scene, loads the add-on)
from bench.common.sections import update_section  # noqa: E402
from bench.common.timing import median_seconds  # noqa: E402


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location = (0, 0, 50)
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam


def export_seconds(runs: int):
    from whitted.addon.export import export_scene
    result = {}

    def run():
        result["exported"] = export_scene(bpy.context.evaluated_depsgraph_get())

    seconds = median_seconds(run, runs)
    return seconds, result["exported"]


def big_mesh(subdivisions: int, smooth: bool) -> dict:
    empty_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=subdivisions, y_subdivisions=subdivisions,
                                    size=40.0)
    mesh = bpy.context.object.data
    mesh.polygons.foreach_set("use_smooth", [smooth] * len(mesh.polygons))
    seconds, exported = export_seconds(5)
    return {"case": f"one mesh, {'smooth' if smooth else 'flat'}", "triangles": exported.triangles,
            "instances": exported.objects, "export_s": seconds}


def many_instances(side: int) -> dict:
    empty_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side, y_subdivisions=side, size=40.0)
    grid = bpy.context.object
    tree = bpy.data.node_groups.new("instancer", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, links = tree.nodes, tree.links
    points, out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    on_points, cube = nodes.new("GeometryNodeInstanceOnPoints"), nodes.new("GeometryNodeMeshCube")
    cube.inputs["Size"].default_value = (0.1, 0.1, 0.1)
    links.new(points.outputs[0], on_points.inputs["Points"])
    links.new(cube.outputs["Mesh"], on_points.inputs["Instance"])
    links.new(on_points.outputs["Instances"], out.inputs[0])
    grid.modifiers.new("instancer", "NODES").node_group = tree
    seconds, exported = export_seconds(3)
    return {"case": "geometry-nodes instances of a cube", "triangles": exported.triangles,
            "instances": exported.objects, "export_s": seconds}


def demo_overhead(width: int, height: int, runs: int) -> dict:
    """bpy.ops.render.render() of the demo against core.render of the same exported scene."""
    from whitted import core
    from whitted.addon import engine
    from whitted.addon.export import export_scene
    scene = demo.build(width, height)
    scene.render.filepath = str(ROOT / "out" / "bench-demo.png")
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    settings = scene.whitted.render_settings(threads=scene.render.threads,
                                             chunk_size=engine.CHUNK_RAYS)
    # Interleaved, so that drift in the machine's speed hits both sides alike.
    blender_times, core_times = [], []
    for _ in range(runs):
        blender_times.append(median_seconds(lambda: bpy.ops.render.render(), 1))
        core_times.append(median_seconds(lambda: core.render(exported.scene, settings), 1))
    blender_s, core_s = statistics.median(blender_times), statistics.median(core_times)
    stats = dict(engine.LAST_STATS)
    return {"size": f"{width}x{height}", "samples": settings.samples, "blender_s": blender_s,
            "core_s": core_s, "export_s": stats["export_seconds"],
            "engine_wall_s": stats["wall_seconds"], "overhead": blender_s / core_s - 1.0}


def side_by_side_with_cycles(width: int, height: int, cycles_samples: int,
                             target: Path) -> dict:
    """The demo through WHITTED and through Cycles in the Whitted domain, as one picture."""
    from PIL import Image
    from cycles_domain import use_cycles_in_whitted_domain
    scene = demo.build(width, height)
    scene.whitted.samples = 16
    shots, seconds = {}, {}
    for engine in ("WHITTED", "CYCLES"):
        if engine == "CYCLES":
            use_cycles_in_whitted_domain(scene, cycles_samples)
        path = ROOT / "out" / f"compare-{engine.lower()}.png"
        scene.render.filepath = str(path)
        start = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        seconds[engine] = time.perf_counter() - start
        shots[engine] = Image.open(path).convert("RGB")
    both = Image.new("RGB", (2 * width, height))
    both.paste(shots["WHITTED"], (0, 0))
    both.paste(shots["CYCLES"], (width, 0))
    target.parent.mkdir(parents=True, exist_ok=True)
    both.save(target)
    return {"size": f"{width}x{height}", "whitted_s": seconds["WHITTED"],
            "cycles_s": seconds["CYCLES"], "cycles_samples": cycles_samples}


def report_lines(rows: list, overhead: dict, picture: dict) -> list[str]:
    lines = ["## The Blender side (bench/performance/blender.py)", "",
             f"Measured by `.venv/bin/python bench/performance/blender.py` (bpy 4.5) on "
             f"{date.today().isoformat()} on this project's 2-core machine; medians of "
             f"repeated runs in one process.", "",
             "### Export", "",
             "`export_scene(depsgraph)`: every instance through `foreach_get` into NumPy, "
             "one vertex per face corner, merged into one core mesh.", "",
             "| case | instances | triangles | export s | triangles/s |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['instances']:,} | {r['triangles']:,} | "
                     f"{r['export_s']:.3f} | {r['triangles'] / r['export_s'] / 1e6:.1f} M |")
    biggest = max((r for r in rows if r["instances"] == 1), key=lambda r: r["triangles"])
    ok = "met" if biggest["export_s"] <= 0.5 else "not met"
    lines += ["", f"Target: a 1M-triangle mesh exports in ≤ 0.5 s — {biggest['export_s']:.2f} s "
              f"for {biggest['triangles']:,} triangles: {ok}.", "",
              "### Add-on overhead on the demo scene", "",
              f"The demo scene ({overhead['size']}, {overhead['samples']} samples) rendered "
              f"through `bpy.ops.render.render()` with WHITTED against `core.render` of the "
              f"same exported scene and settings:", "",
              "| Blender render s | core.render s | overhead | of which export s |",
              "|---|---|---|---|",
              f"| {overhead['blender_s']:.2f} | {overhead['core_s']:.2f} | "
              f"{100 * overhead['overhead']:+.1f} % | {overhead['export_s']:.3f} |", "",
              "The Blender figure includes Blender's own render pipeline (depsgraph, render "
              "result, the image editor's buffers) and the per-row tiles the engine writes "
              "as it goes. Target ≤ 10 %: "
              + ("met." if overhead["overhead"] <= 0.10 else "not met."), "",
              "### The demo through Whitted and through Cycles", "",
              "![Whitted left, Cycles right](images/whitted-vs-cycles.png)", "",
              f"*Left: WHITTED, 16 samples, {picture['whitted_s']:.1f} s. Right: Cycles in "
              f"the Whitted domain (diffuse bounces 0, caustics off, box filter), "
              f"{picture['cycles_samples']} samples, {picture['cycles_s']:.1f} s. "
              f"{picture['size']}, Standard view transform, same scene file.* The exposure "
              "matches; the highlights differ by model: Cycles' metal Fresnel (F82) "
              "brightens the mirror towards grazing angles (docs/blender-mapping.md)."]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    whitted = demo.load_addon()
    try:
        grid = 200 if args.quick else 708       # 708² quads: 1,002,528 triangles
        rows = [big_mesh(grid, smooth=False), big_mesh(grid, smooth=True),
                many_instances(30 if args.quick else 100)]
        for r in rows:
            print(f"{r['case']}: {r['instances']:,} instances, {r['triangles']:,} triangles, "
                  f"{r['export_s']:.3f} s", flush=True)
        overhead = demo_overhead(*((320, 180) if args.quick else (960, 540)),
                                 runs=1 if args.quick else 5)
        print(f"demo: Blender {overhead['blender_s']:.2f} s, core {overhead['core_s']:.2f} s, "
              f"overhead {100 * overhead['overhead']:+.1f} %")
        picture = side_by_side_with_cycles(
            *((160, 90) if args.quick else (480, 270)), cycles_samples=16 if args.quick else 512,
            target=ROOT / ("out" if args.quick else "docs/images") / "whitted-vs-cycles.png")
        print(f"picture: Whitted {picture['whitted_s']:.1f} s, Cycles {picture['cycles_s']:.1f} s")
    finally:
        whitted.unregister()
    if not args.quick:
        docs = ROOT / "docs"
        update_section(docs / "performance.md", "blender", report_lines(rows, overhead, picture))
        (docs / "performance-blender.json").write_text(
            json.dumps({"export": rows, "demo": overhead, "picture": picture}, indent=1) + "\n")
        print("wrote docs/performance.md (section: blender)")


if __name__ == "__main__":
    main()
