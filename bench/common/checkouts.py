"""Naming another checkout in a benchmark's report: benches that compare against one
(bench/performance/startup.py --against, shadow_kernel_ab.py) say which."""
from __future__ import annotations

import subprocess
from pathlib import Path


def checkout_label(root: Path) -> str:
    """Its short commit, or its folder where it is not a git checkout."""
    found = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                           capture_output=True, text=True)
    return found.stdout.strip() or str(root)
