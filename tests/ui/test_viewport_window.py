"""Rendered shading in a real Blender window: Debian's Blender binary under xvfb-run (Mesa's
software OpenGL), driven by viewport_script.py through bpy.app.timers.

Checks: the viewport's camera frame equals a final render of the same view (both
through the scene's view transform, compared after box-filtering to a common size);
a moved object shows in the viewport; material thumbnails come from Whitted. numpy,
embreex and numba come from BLENDER_DEPS (see `make test-ui`).
"""
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BLENDER = shutil.which("blender")
XVFB = shutil.which("xvfb-run")
COMPARE_SIZE = (160, 90)
# The agreement bound: at most 1 % of pixels off by more than 0.016 after sRGB;
# the viewport is drawn at the region's pixel size and resampled here, so edges get 2 %.
OFF_BY, SHARE_OFF, MEAN_OFF = 0.016, 0.02, 0.004

pytestmark = pytest.mark.skipif(BLENDER is None or XVFB is None,
                                reason="needs the `blender` binary and xvfb-run (CI installs "
                                       "them: apt-get install blender xvfb libgl1-mesa-dri)")


def blender_env():
    deps = os.environ.get("BLENDER_DEPS", str(ROOT / "out" / "blender-deps"))
    return dict(os.environ, PYTHONPATH=deps)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("viewport-window")
    blend = out / "scene.blend"
    subprocess.run([BLENDER, "-b", "--factory-startup", "-noaudio", "--python",
                    str(HERE / "build_scene.py"), "--", str(blend)],
                   check=True, capture_output=True, timeout=120, env=blender_env())
    cmd = [XVFB, "-a", "-s", "-screen 0 1280x720x24", BLENDER, str(blend), "-noaudio",
           "--python", str(HERE / "viewport_script.py"), "--", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=400,
                          env=blender_env())
    log = proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (out / "results.json").exists(), log
    results = json.loads((out / "results.json").read_text())
    assert results["errors"] == [], results["errors"]
    # The README's picture of the window (docs/images/viewport.png is a copy of it).
    keep = ROOT / "out" / "ui"
    keep.mkdir(parents=True, exist_ok=True)
    shutil.copy(out / "viewport-full.png", keep / "viewport.png")
    (keep / "results.json").write_text(json.dumps(results, indent=1))
    return out, results


def region_crop(out: Path, shot: dict) -> Image.Image:
    """The camera frame out of the window screenshot (GL's y up → the image's y down)."""
    image = Image.open(out / shot["file"]).convert("RGB")
    window_h = image.height
    region, frame = shot["region"], shot["frame"]
    left = region["x"] + frame["x0"]
    right = region["x"] + frame["x1"]
    top = window_h - (region["y"] + frame["y1"])
    bottom = window_h - (region["y"] + frame["y0"])
    # One pixel in from the frame's edge: the frame line itself is a half pixel.
    return image.crop((round(left) + 1, round(top) + 1, round(right) - 1, round(bottom) - 1))


def as_compared(image: Image.Image) -> np.ndarray:
    return np.asarray(image.resize(COMPARE_SIZE, Image.BOX), dtype=np.float64) / 255.0


def test_the_viewport_shows_the_final_render_of_the_camera_view(run):
    out, results = run
    viewport = as_compared(region_crop(out, results["shot1"]))
    final = as_compared(Image.open(out / "final.png").convert("RGB"))
    diff = np.abs(viewport - final).max(axis=2)
    assert abs(viewport.mean() - final.mean()) < MEAN_OFF, (viewport.mean(), final.mean())
    assert (diff > OFF_BY).mean() < SHARE_OFF, (diff > OFF_BY).mean()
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
    assert max(p["seconds"] for p in previews) < 1.0, previews


def test_the_ui_is_not_blocked_while_the_viewport_renders(run):
    _, results = run
    main = results["main_thread"]
    assert main["ticks"] > 20
    # Mesa draws in software here, so a frame can take a while; no long stalls though.
    assert main["max_gap"] < 0.5, main
