"""Rendered shading in a real Blender window: Debian's Blender binary under xvfb-run (Mesa's
software OpenGL), driven by viewport_script.py through bpy.app.timers.

Checks: the viewport's camera frame equals a final render of the same view at the frame's
size in the window (both through the scene's view transform; compared after a 2x2 box
filter, since the frame sits at a fraction of a pixel); a moved object shows in the
viewport; material thumbnails come from Whitted quickly; the main thread stays free; a
final render started with F12 stops soon after Esc, both pressed through xdotool
(cancel_script.py). numpy, embreex and numba come from BLENDER_DEPS (see `make test-ui`).
"""
import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BLENDER = shutil.which("blender")
XVFB = shutil.which("xvfb-run")
XDOTOOL = shutil.which("xdotool")
COMPARE_SIZE = (160, 90)       # for the before/after-move comparison
# The agreement bound is the mean within 2 % and at most 1 % of pixels off by more
# than 0.016 after sRGB; the frame's fractional pixel offset moves aliased checker edges
# (6 % of pixels measured), so here the share may be 10 %, and hardly any pixel may be
# off by a lot (FAR_OFF: a misplaced object or a wrong colour transform would be).
MEAN_OFF, OFF_BY, OFF_SHARE, FAR_OFF, FAR_SHARE = 0.02, 0.016, 0.10, 0.25, 0.005

pytestmark = pytest.mark.skipif(BLENDER is None or XVFB is None,
                                reason="needs the `blender` binary and xvfb-run (CI installs "
                                       "them: apt-get install blender xvfb libgl1-mesa-dri)")


def blender_env():
    deps = os.environ.get("BLENDER_DEPS", str(ROOT / "out" / "blender-deps"))
    # No first-run calibration thread, nor background compile, in the window whose stalls
    # are measured.
    return dict(os.environ, PYTHONPATH=deps, WHITTED_NO_CALIBRATION="1",
                WHITTED_NO_BACKGROUND_COMPILE="1")


@pytest.fixture(scope="module")
def blend(tmp_path_factory):
    """The demo scene saved with the factory UI (build_scene.py)."""
    path = tmp_path_factory.mktemp("window-scene") / "scene.blend"
    subprocess.run([BLENDER, "-b", "--factory-startup", "-noaudio", "--python",
                    str(HERE / "build_scene.py"), "--", str(path)],
                   check=True, capture_output=True, timeout=120, env=blender_env())
    return path


def in_window(blend, script: str, out: Path) -> str:
    """Blender opening `blend` in a window on Xvfb, running `script` -- out; its log."""
    cmd = [XVFB, "-a", "-s", "-screen 0 1280x720x24", BLENDER, str(blend), "-noaudio",
           "--python", str(HERE / script), "--", str(out)]
    return run_in_own_group(cmd, timeout=400)


@pytest.fixture(scope="module")
def run(tmp_path_factory, blend):
    out = tmp_path_factory.mktemp("viewport-window")
    log = in_window(blend, "viewport_script.py", out)[-6000:]
    assert (out / "results.json").exists(), log
    results = json.loads((out / "results.json").read_text())
    assert results["errors"] == [], results["errors"]
    # The README's picture of the window (docs/images/viewport.png is a copy of it).
    keep = ROOT / "out" / "ui"
    keep.mkdir(parents=True, exist_ok=True)
    Image.open(out / "viewport-full.ppm").save(keep / "viewport.png")
    (keep / "results.json").write_text(json.dumps(results, indent=1))
    width, height = frame_size(results["shot1"])
    subprocess.run([BLENDER, "-b", str(blend), "-noaudio", "--python",
                    str(HERE / "final_render.py"), "--", str(width), str(height),
                    str(out / "final.png")],
                   check=True, capture_output=True, timeout=300, env=blender_env())
    return out, results


def run_in_own_group(cmd, timeout) -> str:
    """Run cmd in a process group of its own and kill the whole group if it overruns:
    killing xvfb-run alone would leave Blender and Xvfb running. Its whole log."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=blender_env(), start_new_session=True)
    try:
        output, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        output, _ = proc.communicate()
        output += f"\n[killed after {timeout} s]"
    return output


def frame_size(shot: dict) -> tuple[int, int]:
    frame = shot["frame"]
    return round(frame["x1"] - frame["x0"]), round(frame["y1"] - frame["y0"])


def region_crop(out: Path, shot: dict) -> Image.Image:
    """The camera frame out of the window screenshot (GL's y up → the image's y down),
    frame_size() pixels."""
    image = Image.open(out / shot["file"]).convert("RGB")
    region, frame = shot["region"], shot["frame"]
    width, height = frame_size(shot)
    left = round(region["x"] + frame["x0"])
    top = round(image.height - (region["y"] + frame["y1"]))
    return image.crop((left, top, left + width, top + height))


def halved(image: Image.Image) -> np.ndarray:
    size = (image.width // 2, image.height // 2)
    return np.asarray(image.resize(size, Image.BOX), dtype=np.float64) / 255.0


def as_compared(image: Image.Image) -> np.ndarray:
    return np.asarray(image.resize(COMPARE_SIZE, Image.BOX), dtype=np.float64) / 255.0


def test_the_viewport_shows_the_final_render_of_the_camera_view(run):
    out, results = run
    viewport = halved(region_crop(out, results["shot1"]))
    final = halved(Image.open(out / "final.png").convert("RGB"))
    diff = np.abs(viewport - final).max(axis=2)
    figures = dict(mean=(viewport.mean(), final.mean()), off=(diff > OFF_BY).mean(),
                   far_off=(diff > FAR_OFF).mean())
    print("viewport against final:", figures)
    assert abs(viewport.mean() / final.mean() - 1) < MEAN_OFF, figures
    assert figures["off"] < OFF_SHARE and figures["far_off"] < FAR_SHARE, figures
    assert "done" in results["full"]["status"]


def test_a_moved_object_shows_in_the_viewport(run):
    out, results = run
    before = as_compared(region_crop(out, results["shot1"]))
    after = as_compared(region_crop(out, results["shot2"]))
    changed = np.abs(after - before).max(axis=2) > 0.1
    assert changed.mean() > 0.02                       # the clay sphere moved
    assert changed[:, :COMPARE_SIZE[0] // 3].mean() < 0.01     # the left third did not
    # A moved object re-instances its mesh: nothing is read again.
    counts = results["moved"]["export_counts"]
    assert counts.get("meshes", 0) == 0 and counts.get("materials", 0) == 0


def test_thumbnails_are_rendered_by_whitted_quickly(run):
    _, results = run
    previews = results["previews"]
    assert previews, "Blender asked Whitted for no thumbnail"
    seconds = sorted(p["seconds"] for p in previews)
    # Blender renders several thumbnails at once; alone, one takes 0.3-0.4 s on this
    # shared machine at a load of 14 (docs/performance.md), together here 1-2.4 s.
    assert seconds[len(seconds) // 2] < 2.0 and seconds[-1] < 4.0, previews


def test_the_ui_is_not_blocked_while_the_viewport_renders(run):
    _, results = run
    main = results["main_thread"]
    assert main["ticks"] > 20
    # Mesa draws (and uploads each level's texture) in software here, and the machine is
    # shared: the bound is on the 99th percentile, with the longest gap reported. The gaps
    # in which a new level was drawn are Blender's software redraw of the region: bounded
    # by what a redraw with nothing rendering costs, with room for the shared machine.
    assert main["p99_gap"] < 0.1, (main, results.get("long_gaps"))
    redraw = main["idle_redraw_max_gap"]
    assert max(main["level_gaps"]) < 3 * redraw + 0.2, (main, results.get("long_gaps"))


# -- a final render cancelled with Esc (cancel_script.py) ------------------------------------
ESC_STOP_SECONDS = 5.0      # from Esc to Blender's render job ending (measured: 0.6 s)


@pytest.fixture(scope="module")
def cancelled(tmp_path_factory, blend):
    if XDOTOOL is None:
        pytest.skip("needs xdotool to press F12 and Esc (CI installs it: apt-get install "
                    "xdotool)")
    out = tmp_path_factory.mktemp("cancel-window")
    log = in_window(blend, "cancel_script.py", out)
    assert (out / "results.json").exists(), log[-6000:]
    results = json.loads((out / "results.json").read_text())
    assert results["errors"] == [], (results["errors"], log[-6000:])
    return results, log


def test_esc_stops_a_final_render_soon_and_well_before_it_would_finish(cancelled):
    results, _ = cancelled
    events = results["events"]
    assert "render_init" in events and results["progress"], events     # F12 rendered
    assert "render_cancel" in events and "render_complete" not in events, events
    stop = events["job_ended"] - events["esc_sent"]
    last_chunk = results["progress"][-1][0] - events["esc_sent"]
    _, done, total = results["progress"][-1]
    print(f"Esc to the last chunk traced: {last_chunk:.2f} s, to render_cancel: "
          f"{events['render_cancel'] - events['esc_sent']:.2f} s, to the render job's "
          f"end: {stop:.2f} s; {done / total:.1%} of the frame traced")
    assert 0 < stop < ESC_STOP_SECONDS, events
    # Stopped early: most of the frame was never traced (a chunk is 64 pixels here).
    assert done < total / 2, results["progress"][-1]
    assert results["last_stats"]["cancelled"] is True


def test_blender_stays_responsive_and_prints_no_traceback_after_esc(cancelled):
    results, log = cancelled
    # The 10 ms timer ran all along the two seconds after the render stopped, and an ID
    # write (refused while a render holds Blender's flag) went through.
    assert results["ticks_after"] > 50 and results["max_gap_after"] < 1.0, results
    assert results["frame_after"] == results["frame_before"] + 1
    assert "Traceback" not in log and "internal error" not in log, log[-6000:]
