"""Run inside Blender with a real window (see test_viewport_window.py):

  blender scene.blend --python viewport_script.py -- OUT_DIR

A timer drives the steps: switch the 3D view to Rendered shading in camera view, wait
for the full level, screenshot, move an object, wait again, screenshot, ask for material
thumbnails, write OUT_DIR/results.json, quit. (The final render to compare with runs in
its own `blender -b`: a blocking render inside the window holds up its event loop.)
A second, 10 ms timer measures how long the main thread is ever kept from running it.
"""
import json
import sys
import time
import traceback
from pathlib import Path

import bpy
from bpy_extras.view3d_utils import location_3d_to_region_2d

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
import demo  # noqa: E402

OUT = Path(sys.argv[sys.argv.index("--") + 1])
STEP_TIMEOUT = 150.0
demo.load_addon()
from whitted.addon import final, viewport  # noqa: E402

state = {"step": "setup", "since": time.perf_counter(), "gaps": [], "last_tick": None}
results = {"errors": []}


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def session():
    live = sorted(viewport.LIVE_SESSIONS, key=lambda s: s.created)
    results["sessions_seen"] = max(results.get("sessions_seen", 0), len(live))
    return live[-1] if live else None


def settled():
    sess = session()
    if sess is None:
        return None
    frame, _ = sess.renderer.buffer.latest()
    if sess.renderer.buffer.error:
        raise RuntimeError(sess.renderer.buffer.error)
    if frame is not None and frame.final and frame.generation == sess.renderer.generation:
        return frame
    return None


def go(step):
    state["step"], state["since"] = step, time.perf_counter()


def setup():
    window, area, region = view3d()
    space = area.spaces.active
    for name in ("show_region_toolbar", "show_region_ui", "show_region_header",
                 "show_region_tool_header"):
        if hasattr(space, name):
            setattr(space, name, False)
    space.overlay.show_overlays = False
    space.show_gizmo = False
    space.region_3d.view_perspective = "CAMERA"
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_center_camera()
    space.shading.type = "RENDERED"
    results["shading_set"] = time.perf_counter()
    go("wait_full")


def camera_frame():
    """The camera frame's corners in region pixels (x right, y up)."""
    scene = bpy.context.scene
    window, area, region = view3d()
    rv3d = area.spaces.active.region_3d
    cam = scene.camera
    corners = [location_3d_to_region_2d(region, rv3d, cam.matrix_world @ v)
               for v in cam.data.view_frame(scene=scene)]
    xs, ys = [c.x for c in corners], [c.y for c in corners]
    return dict(x0=min(xs), x1=max(xs), y0=min(ys), y1=max(ys))


def screenshot(name):
    window, area, region = view3d()
    path = OUT / name
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=str(path))
    return dict(file=name, region=dict(x=region.x, y=region.y, width=region.width,
                                       height=region.height),
                window=dict(width=window.width, height=window.height),
                frame=camera_frame())


def record_level(key, frame):
    sess = session()
    results[key] = dict(seconds=frame.seconds, label=frame.label,
                        longest_draw=max(sess.draw_seconds, default=None),
                        export_seconds=sess.export_seconds,
                        export_counts=sess.export_counts, status=sess.status())


def step():
    name = state["step"]
    waited = time.perf_counter() - state["since"]
    if name == "setup" and waited > 1.0:
        setup()
    elif name == "wait_full" and settled():
        record_level("full", settled())
        go("shot1")
    elif name == "shot1" and waited > 1.0:         # a few redraws after the last level
        results["shot1"] = screenshot("viewport-full.png")
        results["generation_before_move"] = session().renderer.generation
        results["moved_at"] = time.perf_counter()
        bpy.context.scene.objects["clay"].location.x -= 1.6
        view3d()[1].tag_redraw()
        state["last_tick"] = None            # the screenshot's own time is not a stall
        go("wait_moved")
    elif (name == "wait_moved" and settled()
          and settled().generation > results["generation_before_move"]):
        record_level("moved", settled())
        go("shot2")
    elif name == "shot2" and waited > 1.0:
        results["shot2"] = screenshot("viewport-moved.png")
        ask_for_thumbnails()
        go("thumbnails")
    elif name == "thumbnails" and (len(final.PREVIEWS) >= 4 or waited > 30):
        results["previews"] = list(final.PREVIEWS)
        finish()
        return None
    elif waited > STEP_TIMEOUT:
        sess = session()
        results["errors"].append(f"step {name} timed out after {STEP_TIMEOUT} s; viewport: "
                                 f"{sess.status() if sess else 'no session'}")
        results["timeout_shot"] = screenshot("timeout.png")
        finish()
        return None
    return 0.05


def ask_for_thumbnails():
    """Blender renders material icons when an editor shows them: the material tab."""
    window = bpy.context.window_manager.windows[0]
    bpy.context.view_layer.objects.active = bpy.context.scene.objects["clay"]
    for area in window.screen.areas:
        if area.type == "PROPERTIES":
            area.spaces.active.context = "MATERIAL"
            area.tag_redraw()
    for mat in bpy.data.materials:
        try:
            with bpy.context.temp_override(window=window, id=mat):
                bpy.ops.ed.lib_id_generate_preview()
        except Exception as err:              # the icons of the tab still come
            results["errors"].append(f"generate_preview {mat.name}: {err}")
            break


def tick():
    """Gaps between 10 ms timer runs while the viewport refines after the move (the
    kernels are loaded by then): how long the main thread was kept busy."""
    now = time.perf_counter()
    if state["step"] == "wait_moved" and state["last_tick"] is not None:
        gap = now - state["last_tick"]
        state["gaps"].append(gap)
        if gap > 0.2:          # when, and at which level, for docs/performance.md
            frame = session().renderer.buffer.latest()[0]
            results.setdefault("long_gaps", []).append(
                dict(gap=gap, after_move=now - results["moved_at"],
                     level=frame.label if frame else None,
                     longest_draw=max(session().draw_seconds, default=None)))
    state["last_tick"] = now
    return 0.01


def finish():
    gaps = sorted(state["gaps"])
    results["main_thread"] = dict(ticks=len(gaps), max_gap=gaps[-1] if gaps else None,
                                  p99_gap=gaps[int(0.99 * (len(gaps) - 1))] if gaps else None,
                                  over_50ms=sum(g > 0.05 for g in gaps))
    (OUT / "results.json").write_text(json.dumps(results, indent=1))
    bpy.ops.wm.quit_blender()


def guarded():
    try:
        return step()
    except Exception:
        results["errors"].append(traceback.format_exc())
        finish()
        return None


bpy.app.timers.register(guarded, first_interval=0.5)
bpy.app.timers.register(tick, first_interval=0.5)
