"""The Open Job Description template renders bundles per frame, identical to serial."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT, assert_pngs_equal_serial, write_frames

OPENJD = shutil.which("openjd") or str(Path(sys.executable).with_name("openjd"))


@pytest.mark.skipif(not Path(OPENJD).exists(), reason="openjd-cli is not installed")
def test_openjd_run_renders_two_frames_identical_to_serial(tmp_path):
    bundles = write_frames(tmp_path / "bundles", 2)
    cmd = [OPENJD, "run", str(ROOT / "farm" / "whitted-frames.openjd.yaml"),
           "-p", f"Checkout={ROOT}", "-p", f"Bundles={tmp_path / 'bundles'}",
           "-p", f"Output={tmp_path / 'out'}", "-p", "Frames=1-2", "-p", f"Python={sys.executable}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "Chunks run: 2" in proc.stdout
    assert_pngs_equal_serial(bundles, tmp_path / "out", "frame_{frame:04d}.png")
