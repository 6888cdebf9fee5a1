"""The demo scene's part of the accuracy study in a Blender process of its own: runs
bench/accuracy/demo_cycles.py (by its path: this module imports nothing of it) and returns
what it pickled. bench/accuracy/study.py and bench/accuracy/headline.py call it."""
from __future__ import annotations

import pickle
import subprocess
import sys
import tempfile
from pathlib import Path

SCRIPT = Path(__file__).resolve().with_name("demo_cycles.py")


def demo_in_subprocess(quick: bool, headline: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "demo.pickle"
        cmd = ([sys.executable, str(SCRIPT), str(out)] + (["--quick"] if quick else [])
               + (["--headline"] if headline else []))
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)   # Blender's log
        return pickle.loads(out.read_bytes())
