"""Bundles from Blender: the bpy wheel's export equals the in-memory export, and Debian's
Blender 3.4 binary, enabled headless with --addons, writes bundles and renders."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import core
from core.distributed.jobs import render_bundle
from helpers import ROOT

BLENDER = shutil.which("blender")


def has_bpy() -> bool:
    return subprocess.run([sys.executable, "-c", "import bpy"], capture_output=True,
                          timeout=120).returncode == 0


@pytest.mark.skipif(not has_bpy(), reason="the bpy wheel is not installed (make setup)")
def test_bundles_from_blender_render_what_blender_exported(tmp_path, monkeypatch):
    # The NumPy back end on both sides: Numba kernels cached by the plain `core` package do
    # not load as `whitted.core` (the cache pickles the module name), and compiling them
    # afresh would take most of a minute.
    monkeypatch.setenv("WHITTED_BACKEND", "numpy")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    job = subprocess.run([sys.executable, str(Path(__file__).with_name("blender_job.py")), "--",
                          str(tmp_path)], capture_output=True, text=True, timeout=240, env=env)
    assert job.returncode == 0, job.stdout[-3000:] + job.stderr[-3000:]
    for frame in (1, 2):
        memory = np.load(tmp_path / f"memory_{frame}.npy")
        for way in ("api", "operator"):
            bundle = render_bundle(tmp_path / way / f"frame_{frame:04d}.whitted", {"threads": 1})
            assert bundle.frame == frame
            assert np.array_equal(bundle.image, memory)
    assert not np.array_equal(np.load(tmp_path / "memory_1.npy"),
                              np.load(tmp_path / "memory_2.npy"))     # the cube moved


@pytest.mark.skipif(BLENDER is None, reason="no `blender` binary on PATH (CI installs one)")
def test_a_headless_blender_34_worker_with_the_addon_enabled(tmp_path):
    """docs/distributed.md's recipe: the checkout linked as an add-on, --addons whitted."""
    scripts = tmp_path / "scripts"
    (scripts / "addons").mkdir(parents=True)
    (scripts / "addons" / "whitted").symlink_to(ROOT, target_is_directory=True)
    deps = os.environ.get("BLENDER_DEPS", str(ROOT / "out" / "blender-deps"))
    if not Path(deps, "numpy").is_dir():
        pytest.skip(f"numpy and embreex for Blender's Python are not in {deps} "
                    f"(make test-blender installs them)")
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(scripts), PYTHONPATH=deps)
    small = ("import bpy; r = bpy.context.scene.render; "
             "r.resolution_x, r.resolution_y, r.resolution_percentage = 32, 24, 100")
    export = f"import whitted; whitted.export_bundles(frames='1-2', out='{tmp_path}/bundles')"
    cmd = [BLENDER, "-b", "--factory-startup", "-noaudio", "--addons", "whitted",
           "--python-expr", small, "--python-expr", export,
           "-E", "WHITTED", "-o", f"{tmp_path}/render_####", "-F", "PNG", "-x", "1", "-f", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    log = proc.stdout[-3000:] + proc.stderr[-3000:]
    assert proc.returncode == 0 and "Whitted done" in proc.stdout, log
    assert (tmp_path / "render_0001.png").is_file(), log
    scene = core.load_bundle(tmp_path / "bundles" / "frame_0002.whitted")
    assert (scene.camera.width, scene.camera.height) == (32, 24)
    assert scene.triangle_count == 12                       # the default cube
