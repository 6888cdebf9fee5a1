"""Interactive viewport figures on the demo scene at a 1280x720 view (bpy wheel, no window):

  .venv/bin/python bench/viewport/viewport.py [--repeats 3] [--size 1280x720]

After a transform edit (the clay sphere moved, read from the real depsgraph.updates):
the re-export time, the time to the first picture (the 1/8 level), to the full-resolution
one-sample level and to the last (adaptive) level, all from the moment view_update is
called, and the main thread's longest stall meanwhile: the main thread sleeps 2 ms at a
time and the longest gap between its wake-ups is what a UI frame would have waited.
Then, in the same run, the full-resolution one-sample level alone with the quick levels'
knobs against the scene's own, and with the BVH handed over against built anew; and a
thumbnail-sized Draft render through core.render. Prints a Markdown table for
docs/performance.md.
"""
import argparse
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
import demo  # noqa: E402

import bpy  # noqa: E402


def camera_view(scene, width, height):
    from whitted.addon.viewport import ViewState
    depsgraph = bpy.context.evaluated_depsgraph_get()
    cam = scene.camera.evaluated_get(depsgraph)
    region = type("Region", (), {"width": width, "height": height})
    data = type("View", (), {"view_matrix": cam.matrix_world.inverted(),
                             "window_matrix": cam.calc_matrix_camera(depsgraph, x=width,
                                                                     y=height)})
    return ViewState.of(region, data)


def moved_changes(obj, dx):
    from whitted.addon.export import read_changes
    seen = []
    handler = lambda scene, dg: seen.append(read_changes(dg.updates))  # noqa: E731
    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        obj.location.x += dx
        bpy.context.view_layer.update()
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
    return seen[-1]


def watch(session, started, timeout=300.0):
    """Main-thread loop until the last level: level times and the longest stall."""
    times, gaps, last = {}, [], time.perf_counter()
    generation = session.renderer.generation
    while time.perf_counter() - started < timeout:
        time.sleep(0.002)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
        frame, _ = session.renderer.buffer.latest()
        if frame is not None and frame.generation == generation:
            times.setdefault(frame.level, now - started)
            if frame.final:
                return times, max(gaps)
    raise TimeoutError("the viewport did not reach its last level")


def idle_stall(seconds=3.0):
    """The same 2 ms loop with nothing rendering: what the OS scheduler alone costs."""
    gaps, last, end = [], time.perf_counter(), time.perf_counter() + seconds
    while time.perf_counter() < end:
        time.sleep(0.002)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    return max(gaps)


def thumbnail_seconds(repeats=4):
    """A thumbnail-sized Draft render through core.render, warm: a 64x32-segment sphere on a
    plane under two lights at 128x128, as Blender's material preview scene is."""
    from whitted import core
    from whitted.core.scene.generators import uv_sphere
    scene = core.Scene()
    clay = scene.add_material(core.Material(diffuse=(0.8, 0.3, 0.2), specular=(0.5,) * 3,
                                            shininess=50))
    vertices, triangles, normals = uv_sphere(radius=1.0, segments=64, rings=32)[:3]
    scene.add_mesh(vertices, triangles, clay, normals=normals)
    scene.add_plane(point=(0, 0, -1), normal=(0, 0, 1), material=clay)
    scene.add_light(core.PointLight(position=(3, -3, 4), power=500.0, radius=0.5))
    scene.add_light(core.PointLight(position=(-3, -3, 4), power=500.0))
    scene.camera = core.Camera.look_at(eye=(0, -5, 1), target=(0, 0, 0), width=128,
                                       height=128)
    settings = core.preset_settings("draft", core.RenderSettings(chunk_size=16384))
    core.render(scene, settings)                # warm
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        core.render(scene, settings)
        times.append(time.perf_counter() - start)
    return times


def level_prices(session):
    """What the quick levels and the shared BVH save, in one run: the full-resolution
    one-sample level with quick_settings against the scene's own knobs, and a render
    handed the BVH (geometry=) against one that builds it (kernels warm)."""
    from whitted import core
    from whitted.core.integrator.progressive import QUICK_PASSES, quick_settings
    scene, full = session.scene, session.plan[-1].settings
    one_sample = replace(full, samples=1, adaptive_threshold=0.0)

    def seconds(settings, **reuse):
        start = time.perf_counter()
        result = core.render(scene, settings, **reuse)
        return time.perf_counter() - start, result

    quick_level = quick_settings(one_sample)
    core.render(scene, quick_level, passes=QUICK_PASSES)            # warm
    quick, kept = seconds(quick_level, keep_geometry=True, passes=QUICK_PASSES)
    own, _ = seconds(one_sample)
    reused, _ = seconds(quick_level, geometry=kept.geometry, passes=QUICK_PASSES)
    return dict(quick=quick, own=own, reused=reused,
                build=kept.stats["seconds"]["build"])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--size", default="1280x720")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    whitted = demo.load_addon()
    try:
        rows, prices = run(width, height, args.repeats)
        thumbnails = thumbnail_seconds()
    finally:
        whitted.unregister()
    print_table(rows, width, height)
    print(f"full-resolution 1-sample level alone: quick {prices['quick']:.2f} s, with the "
          f"scene's own knobs {prices['own']:.2f} s ({prices['own'] / prices['quick']:.1f}x); "
          f"quick with the BVH handed over {prices['reused']:.2f} s (its build took "
          f"{prices['build'] * 1000:.0f} ms)")
    print(f"thumbnail-sized Draft render (128x128, 4,096 triangles): "
          f"{min(thumbnails):.2f}-{max(thumbnails):.2f} s")


def run(width, height, repeats):
    from whitted.addon.viewport import ViewportSession
    scene = demo.build(width, height)
    session = ViewportSession()
    start = time.perf_counter()
    session.update(bpy.context.evaluated_depsgraph_get(), view=camera_view(scene, width, height))
    watch(session, start)                       # warm: kernels loaded, caches filled
    baseline = idle_stall()
    rows, full_level = [], len(session.plan) - 2
    clay = scene.objects["clay"]
    for i in range(repeats):
        changes = moved_changes(clay, 0.3 if i % 2 == 0 else -0.3)
        started = time.perf_counter()
        session.update(bpy.context.evaluated_depsgraph_get(), changes)
        times, stall = watch(session, started)
        rows.append(dict(export=session.export_seconds, counts=session.export_counts,
                         first=times.get(0), full=times.get(full_level),
                         last=times.get(len(session.plan) - 1), stall=stall,
                         idle_stall=baseline))
    prices = level_prices(session)
    session.close()
    return rows, prices


def print_table(rows, width, height):
    med = lambda key: statistics.median(r[key] for r in rows)  # noqa: E731
    print(f"demo scene, {width}x{height} view, {len(rows)} transform edits (median):")
    print("| figure | measured | target |")
    print("|---|---|---|")
    print(f"| re-export after a transform edit | {med('export') * 1000:.0f} ms | |")
    print(f"| first picture (1/8 resolution) | {med('first'):.2f} s | <= 0.2 s |")
    print(f"| full resolution, 1 sample | {med('full'):.2f} s | <= 1.5 s |")
    print(f"| last level (adaptive AA) | {med('last'):.2f} s | |")
    print(f"| longest main-thread stall | {med('stall') * 1000:.0f} ms | <= 50 ms |")
    print(f"| the same loop, nothing rendering | {med('idle_stall') * 1000:.0f} ms | |")
    print(f"re-exported per edit: {rows[-1]['counts'] or 'nothing but the instances'}")
    print(f"load average: {' '.join(f'{v:.1f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
