"""The built extension zip installs into Blender and renders (make dist builds it)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The zip for this Python's Blender line (4.2-5.0: 3.11, 5.1+: 3.13).
PYTHON_TAG = f"py{sys.version_info.major}{sys.version_info.minor}"
LINUX_ZIP = sorted((ROOT / "dist").glob(f"whitted-*-{PYTHON_TAG}-linux_x64.zip"))


@pytest.mark.skipif(sys.platform != "linux", reason="the Linux zip is the one built here")
def test_built_zip_installs_and_renders(tmp_path):
    assert LINUX_ZIP, f"dist/whitted-*-{PYTHON_TAG}-linux_x64.zip is missing: run `make dist`"
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "blender-user"))
    env.pop("NUMBA_CACHE_DIR", None)     # as a fresh Blender starts (this session set one)
    proc = subprocess.run([sys.executable, str(Path(__file__).with_name("install_and_render.py")),
                           str(LINUX_ZIP[-1]), str(tmp_path)],
                          capture_output=True, text=True, timeout=600, env=env)
    lines = [l for l in proc.stdout.splitlines() if l.startswith("RESULT ")]
    assert proc.returncode == 0 and lines, proc.stdout[-3000:] + proc.stderr[-3000:]
    result = json.loads(lines[-1][len("RESULT "):])
    assert result["enabled"]
    # It rendered with the installed copy, not with this checkout.
    assert str(tmp_path / "blender-user") in result["engine_module"]
    user = str(tmp_path / "blender-user")
    for wheel in ("numba", "llvmlite"):                      # the bundled wheels
        assert user in result[wheel], (wheel, result[wheel])
    # Embree 4 from the bundled embreex wheel, traced from the kernels
    assert result["embree_libraries"], "the kernels loaded no Embree library"
    assert all(user in path and "embree4" in path for path in result["embree_libraries"]), \
        result["embree_libraries"]
    assert result["backend"] == "numba"                      # the kernels rendered it
    assert user in result["numba_cache"]                     # cached in the user folder
    assert result["finite"] and result["mean"] > 0.01
