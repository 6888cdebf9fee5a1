"""The real Blender binary renders the demo with WHITTED, headless, from the command line.

Debian's `blender` package (3.4) is what CI installs; it links Embree 3, so this also
proves that the add-on falls back to core/embree/library.py's Embree 3 backend there instead of
crashing on embreex. numpy, embreex and numba come from BLENDER_DEPS (see `make test-blender`).
"""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
BLENDER = shutil.which("blender")


@pytest.mark.skipif(BLENDER is None, reason="no `blender` binary on PATH (CI installs one)")
def test_blender_binary_renders_the_demo_headless(tmp_path):
    deps = os.environ.get("BLENDER_DEPS", str(ROOT / "out" / "blender-deps"))
    env = dict(os.environ, PYTHONPATH=deps)
    out = tmp_path / "demo-"
    cmd = [BLENDER, "-b", "--factory-startup", "-noaudio", "--python",
           str(ROOT / "scenes" / "demo.py"), "-E", "WHITTED", "-o", f"{out}####", "-F", "PNG",
           "-x", "1", "-f", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    log = proc.stdout[-4000:] + proc.stderr[-4000:]
    assert proc.returncode == 0, log
    assert "Whitted done" in proc.stdout, log
    assert "numba back end" in proc.stdout, log       # the compiled kernels ran in 3.4 too
    image = np.asarray(Image.open(tmp_path / "demo-0001.png").convert("RGB"), dtype=float)
    assert image.shape == (540, 960, 3)
    # Sky above, lit spheres and a checker floor below: far from a flat image.
    assert image[:60].std(axis=(0, 1)).max() < 2.0
    assert image[300:].std(axis=(0, 1)).min() > 40.0
