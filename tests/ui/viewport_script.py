"""Run inside Blender with a real window (see test_viewport_window.py):

  blender scene.blend --python viewport_script.py -- OUT_DIR

A timer drives the steps: switch the 3D view to Rendered shading in camera view, wait
for the full level, screenshot, move an object, wait again, screenshot, redraw the settled
view a few times (Blender's own drawing cost), show the Material and World tabs so that
Blender asks for thumbnails, write OUT_DIR/results.json, quit.
(The final render to compare with runs in its own `blender -b`: a blocking render inside
the window holds up its event loop.) A second, 10 ms timer measures how long the main
thread is ever kept from running it.

No operator is called with a context override while Whitted renders: Blender 3.4 then
reads its context without the GIL (see xcapture.py), so screenshots come from the X
server and thumbnails are asked for the way a user asks, by showing them.
"""
import json
import os
import sys
import threading
import time
import traceback
from pathlib import Path

import bpy
from bpy_extras.view3d_utils import location_3d_to_region_2d
from mathutils import Vector

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import demo  # noqa: E402
import xcapture  # noqa: E402

OUT = Path(sys.argv[sys.argv.index("--") + 1])
STEP_TIMEOUT = 150.0
TOTAL_TIMEOUT = 300.0        # within test_viewport_window.py's 400 s for the process
STARTED = time.perf_counter()
THUMBNAIL_WAIT = 10.0       # for one Properties tab's thumbnails
THUMBNAIL_TABS = ("MATERIAL", "WORLD")
QUIT_WAIT = 10.0
IDLE_REDRAWS = 5             # redraws of the settled viewport, nothing rendering
X_MOVE = Vector((1.6, 0.0, 0.0))   # the clay sphere's move to the left
demo.load_addon()
from whitted.addon import final, viewport  # noqa: E402

state = {"step": "setup", "since": time.perf_counter(), "gaps": [], "level_gaps": [],
         "idle_gaps": [],
         "last_tick": None}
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
    bpy.context.view_layer.objects.active = bpy.context.scene.objects["clay"]
    space.region_3d.view_perspective = "CAMERA"
    space.region_3d.view_camera_zoom = 0.0         # the camera frame centred at half size
    space.region_3d.view_camera_offset = (0.0, 0.0)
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
    """The window as Xvfb shows it (a PPM file), with where the region and frame are."""
    window, area, region = view3d()
    xcapture.save_ppm(xcapture.window_rgb(window.x, window.y, window.width, window.height),
                      OUT / name)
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
    now = time.perf_counter()
    waited = now - state["since"]
    if waited > STEP_TIMEOUT or now - STARTED > TOTAL_TIMEOUT:
        sess = session()
        results["errors"].append(f"step {name} timed out ({waited:.0f} s in it, "
                                 f"{now - STARTED:.0f} s in all); viewport: "
                                 f"{sess.status() if sess else 'no session'}")
        results["timeout_shot"] = screenshot("timeout.ppm")
        finish()
        return None
    if name == "setup" and waited > 1.0:
        setup()
    elif name == "wait_full" and settled():
        record_level("full", settled())
        go("shot1")
    elif name == "shot1" and waited > 1.0:         # a few redraws after the last level
        if "shot1" not in results:
            results["shot1"] = screenshot("viewport-full.ppm")
        results["generation_before_move"] = session().renderer.generation
        results["moved_at"] = time.perf_counter()
        clay = bpy.context.scene.objects["clay"]
        if not writable(lambda: setattr(clay, "location", clay.location - X_MOVE)):
            return 0.05                    # a thumbnail is rendering: on the next tick
        view3d()[1].tag_redraw()
        state["last_tick"] = None            # the screenshot's own time is not a stall
        go("wait_moved")
    elif (name == "wait_moved" and settled()
          and settled().generation > results["generation_before_move"]):
        record_level("moved", settled())
        go("shot2")
    elif name == "shot2" and waited > 1.0:
        results["shot2"] = screenshot("viewport-moved.ppm")
        state["redraws"], state["last_tick"] = IDLE_REDRAWS, None
        go("idle_redraw")
    elif name == "idle_redraw" and waited > 0.5:
        # Nothing renders now: how long one redraw of the window keeps the main thread
        # (Mesa draws in software here), to tell Blender's own cost from Whitted's.
        if state["redraws"] == 0:
            state["tabs"] = list(THUMBNAIL_TABS)
            next_thumbnail_tab()
        else:
            state["redraws"] -= 1
            view3d()[1].tag_redraw()
            go("idle_redraw")
    elif name == "thumbnails" and (len(final.PREVIEWS) > state["previews_seen"]
                                   or waited > THUMBNAIL_WAIT):
        if not next_thumbnail_tab():
            results["previews"] = list(final.PREVIEWS)
            finish()
            return None
    return 0.05


def next_thumbnail_tab() -> bool:
    """Show the next Properties tab whose thumbnails Blender asks the engine for (the
    active object's material slots and preview, the world's preview); False when none
    is left. Only screen data is written: Blender 3.4 may go on refusing ID writes from
    a script once thumbnails have rendered (see writable)."""
    if not state["tabs"]:
        return False
    window = bpy.context.window_manager.windows[0]
    tab = state["tabs"].pop(0)
    for area in window.screen.areas:
        if area.type == "PROPERTIES":
            area.spaces.active.context = tab
            area.tag_redraw()
    state["previews_seen"] = len(final.PREVIEWS)
    go("thumbnails")
    return True


def writable(change) -> bool:
    """Run change(); False if Blender refused it. Blender forbids ID writes from Python
    while a read-only callback runs (a panel's draw, view_draw, render()), with one
    flag for all threads: a thumbnail rendering on a job thread blocks the main thread.
    In one run, after thumbnails had rendered, ID writes stayed refused for minutes."""
    try:
        change()
        return True
    except (AttributeError, RuntimeError) as err:
        if "not allowed" in str(err) or "drawing/rendering" in str(err):
            return False
        raise


def tick():
    """Gaps between 10 ms timer runs while the viewport refines after the move (the
    kernels are loaded by then): how long the main thread was kept busy."""
    now = time.perf_counter()
    if state["step"] == "idle_redraw" and state["last_tick"] is not None:
        state["idle_gaps"].append(now - state["last_tick"])
    if state["step"] == "wait_moved" and state["last_tick"] is not None:
        gap = now - state["last_tick"]
        frame = session().renderer.buffer.latest()[0]
        level = frame.label if frame else None
        # A gap in which a new level was published holds Blender's redraw of the region
        # with the new texture (in software here): counted apart, since how many there
        # are depends on the levels, not on how long the main thread waited for Whitted.
        new_level = level != state.get("last_level")
        state["last_level"] = level
        state["level_gaps" if new_level else "gaps"].append(gap)
        if gap > 0.2:          # when, and at which level, for docs/performance.md
            results.setdefault("long_gaps", []).append(
                dict(gap=gap, after_move=now - results["moved_at"], level=level,
                     new_level=new_level,
                     longest_draw=max(session().draw_seconds, default=None)))
    state["last_tick"] = now
    return 0.01


def watch_stalls():
    """WHITTED_UI_STALLS=1: a thread that, whenever the 10 ms timer is more than 100 ms
    late after the move, records where the main thread and the other Python threads
    are (for docs/performance.md; it takes the GIL itself, so it is off by default)."""
    main = threading.main_thread().ident
    samples = results.setdefault("stall_samples", [])

    def where(frame):
        return [f"{Path(f.filename).name}:{f.lineno} {f.name}"
                for f in traceback.extract_stack(frame)[-6:]]

    def run():
        while state["step"] != "quit":
            time.sleep(0.01)
            last = state["last_tick"]
            if state["step"] != "wait_moved" or last is None:
                continue
            late = time.perf_counter() - last
            if late > 0.1 and len(samples) < 400:
                frames = sys._current_frames()
                samples.append(dict(late=late, main=where(frames[main]) if main in frames
                                    else None,
                                    others=[where(f) for ident, f in frames.items()
                                            if ident not in (main, threading.get_ident())]))
    threading.Thread(target=run, daemon=True, name="stall-watch").start()


def finish():
    gaps = sorted(state["gaps"])
    level_gaps = state["level_gaps"]
    results["main_thread"] = dict(ticks=len(gaps), max_gap=gaps[-1] if gaps else None,
                                  p99_gap=gaps[int(0.99 * (len(gaps) - 1))] if gaps else None,
                                  over_50ms=sum(g > 0.05 for g in gaps),
                                  level_gaps=level_gaps,
                                  idle_redraw_max_gap=max(state["idle_gaps"], default=None))
    (OUT / "results.json").write_text(json.dumps(results, indent=1))
    go("quit")
    bpy.app.timers.register(quit_blender, first_interval=0.05)


def quit_blender():
    """Quit, or try again shortly while a thumbnail render forbids it; if Blender still
    refuses after QUIT_WAIT (its write flag left set, see writable), or the call fails
    otherwise, leave without its clean-up: results.json is written."""
    try:
        if writable(bpy.ops.wm.quit_blender):
            return None
    except Exception:
        traceback.print_exc()
    if time.perf_counter() - state["since"] > QUIT_WAIT:
        print("viewport_script: Blender refused to quit (writes forbidden); exiting")
        sys.stdout.flush()
        os._exit(0)
    return 0.05


def guarded():
    try:
        return step()
    except Exception:
        results["errors"].append(traceback.format_exc())
        finish()
        return None


if os.environ.get("WHITTED_UI_STALLS"):
    watch_stalls()
bpy.app.timers.register(guarded, first_interval=0.5)
bpy.app.timers.register(tick, first_interval=0.5)
