"""Run inside Blender with a real window (see test_viewport_window.py):

  blender scene.blend --python cancel_script.py -- OUT_DIR

A final render cancelled the way a user cancels it: xdotool moves the pointer into the 3D
view and presses F12, and once tracing is under way, Esc (XTEST key events, which Blender
reads from the X server like any key press). A timer drives the steps and writes
OUT_DIR/results.json: when each key went down, when Blender said the render started and
ended (its render_init / render_cancel / render_complete handlers), the share of pixels
traced, the engine's last figures, and how long the main thread was kept from a 10 ms
timer after the render stopped. Then one ID write (Blender refuses them while a render
holds its flag) and quit.
"""
import json
import os
import subprocess
import sys
import time
import traceback
from pathlib import Path

import bpy

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
import demo  # noqa: E402

OUT = Path(sys.argv[sys.argv.index("--") + 1])
# For the render to start tracing: loading the kernels cold (a fresh cache) took 83 s
# here; the viewport test before this one leaves them cached.
STEP_TIMEOUT = 240.0
TOTAL_TIMEOUT = 330.0       # within test_viewport_window.py's 400 s for the process
TRACE_BEFORE_ESC = 1.0      # seconds of tracing before Esc: several chunks in
STOP_WAIT = 30.0            # at most, for the render to stop after Esc (the test wants < 5)
RESPONSIVE_FOR = 2.0        # seconds of timer ticks measured after the render stopped
STARTED = time.perf_counter()
demo.load_addon()
from whitted.addon import final  # noqa: E402

state = {"step": "setup", "since": time.perf_counter(), "last_tick": None, "gaps": []}
results = {"errors": [], "events": {}, "progress": []}


def event(name):
    def record(*_args):
        results["events"].setdefault(name, time.perf_counter() - STARTED)
    return record


for name in ("render_init", "render_cancel", "render_complete"):
    getattr(bpy.app.handlers, name).append(event(name))

# The engine's progress as it reports it, chunk by chunk (on the render thread).
_stats_line = final.stats_line


def observed_stats_line(done, total, rays):
    results["progress"].append((time.perf_counter() - STARTED, done, total))
    return _stats_line(done, total, rays)


final.stats_line = observed_stats_line


def go(step):
    state["step"], state["since"] = step, time.perf_counter()


def xdotool(*args):
    subprocess.run(["xdotool", *args], check=True, timeout=10)


def setup():
    scene = bpy.context.scene
    # Long enough that it cannot finish while the test waits: 640x360 at 256 samples
    # (about 4 minutes here), cancelled about a second into tracing.
    scene.render.resolution_x, scene.render.resolution_y = 640, 360
    scene.render.resolution_percentage = 100
    scene.whitted.samples, scene.whitted.adaptive_threshold = 256, 0.0
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    # Blender counts y from the bottom of the screen, X from the top.
    screen_height = int(subprocess.run(["xdotool", "getdisplaygeometry"], check=True,
                                       capture_output=True, text=True,
                                       timeout=10).stdout.split()[1])
    x = window.x + region.x + region.width // 2
    y = screen_height - (window.y + region.y + region.height // 2)
    xdotool("mousemove", str(x), str(y))
    time.sleep(0.2)
    xdotool("key", "F12")
    results["events"]["f12_sent"] = time.perf_counter() - STARTED
    go("wait_tracing")


def step():
    name = state["step"]
    now = time.perf_counter()
    waited = now - state["since"]
    if waited > STEP_TIMEOUT or now - STARTED > TOTAL_TIMEOUT:
        results["errors"].append(f"step {name} timed out ({waited:.0f} s in it, "
                                 f"{now - STARTED:.0f} s in all); events "
                                 f"{results['events']}")
        finish()
        return None
    if name == "setup" and waited > 1.0:
        setup()
    elif name == "wait_tracing" and results["progress"]:
        if now - STARTED - results["progress"][0][0] > TRACE_BEFORE_ESC:
            results["at_esc"] = results["progress"][-1]
            xdotool("key", "Escape")
            results["events"]["esc_sent"] = time.perf_counter() - STARTED
            go("wait_stopped")
    elif name == "wait_stopped":
        ended = "render_cancel" in results["events"] or "render_complete" in results["events"]
        if ended and not bpy.app.is_job_running("RENDER"):
            results["events"]["job_ended"] = time.perf_counter() - STARTED
            results["last_stats"] = {k: final.LAST_STATS.get(k) for k in
                                     ("cancelled", "pixels", "wall_seconds")}
            state["last_tick"] = None
            # Only now: a 10 ms timer while the render runs would compete for the GIL
            # with its threads, and be a load on the main thread that a user has not.
            bpy.app.timers.register(tick, first_interval=0.01)
            go("responsive")
        elif waited > STOP_WAIT:
            results["errors"].append(f"the render did not stop within {STOP_WAIT:.0f} s "
                                     f"of Esc; events {results['events']}")
            finish()
            return None
    elif name == "responsive" and waited > RESPONSIVE_FOR:
        scene = bpy.context.scene
        results["frame_before"] = scene.frame_current
        scene.frame_current += 1            # an ID write: refused while a render holds on
        results["frame_after"] = scene.frame_current
        finish()
        return None
    return 0.05


def tick():
    """Gaps between 10 ms timer runs after the render stopped: the main thread is free."""
    now = time.perf_counter()
    if state["step"] == "responsive" and state["last_tick"] is not None:
        state["gaps"].append(now - state["last_tick"])
    state["last_tick"] = now
    return None if state["step"] == "quit" else 0.01


def finish():
    results["ticks_after"] = len(state["gaps"])
    results["max_gap_after"] = max(state["gaps"], default=None)
    (OUT / "results.json").write_text(json.dumps(results, indent=1))
    go("quit")
    bpy.app.timers.register(quit_blender, first_interval=0.05)


def quit_blender():
    try:
        bpy.ops.wm.quit_blender()
    except Exception:
        traceback.print_exc()
        sys.stdout.flush()
        os._exit(1)
    return None


def guarded():
    try:
        return step()
    except Exception:
        results["errors"].append(traceback.format_exc())
        finish()
        return None


bpy.app.timers.register(guarded, first_interval=0.5)
