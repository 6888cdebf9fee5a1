"""Render time of this checkout against another one (an older commit, say) on the peers'
scenes at 960x540, on one thread and on two, each render in a fresh process of its own
checkout, alternating between the two; writes docs/performance.md's "against a checkout"
section. bench/performance/same_images.py checks that the pictures are the same.

    git worktree add --detach /tmp/old d91c7ec
    .venv/bin/python bench/performance/against_checkout.py /tmp/old
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("three_spheres", "glass_stack", "terrain")
SIZE = (960, 540)
# Timed as peers.py's in-process column (adaptive 1 -> 16 samples at 0.05, the scene's
# depth), the better of two renders: the first loads the kernels.
RENDER = """
import sys, json, time
sys.path.insert(0, sys.argv[1])
import core
from bench.peers.scenes import load
core.integrator.render.prepare_backend()
name, w, h, threads = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
best = float("inf")
for _ in range(2):
    scene, defaults = load(name, w, h)
    settings = core.RenderSettings(**{**defaults, "samples": 1, "adaptive_threshold": 0.05,
                                      "max_samples": 16, "threads": threads})
    start = time.perf_counter()
    result = core.render(scene, settings)
    best = min(best, time.perf_counter() - start)
print(json.dumps({"seconds": best, "rays": result.stats["rays"]}))
"""


NOTE = ("Whole renders in fresh processes move by up to 1.5x from one process to the next "
        "on these shared cores, so a row's speed-up within that says little: "
        "bench/performance/shadow_kernel_ab.py times a kernel of both checkouts in one "
        "process instead. Rays differ where the two checkouts trace different rays (error "
        "probes, adaptive refinement); `bench/performance/same_images.py` compares the "
        "pictures at 4 samples.")


def timed(checkout: Path, name: str, threads: int) -> dict:
    done = subprocess.run([sys.executable, "-c", RENDER, str(checkout), name, *map(str, SIZE),
                           str(threads)], capture_output=True, text=True, check=True,
                          cwd=checkout, timeout=3600)
    return json.loads(done.stdout.splitlines()[-1])


def load_text() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min) / {five:.1f} (5 min)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout's root folder")
    ap.add_argument("--label", default=None, help="what the other checkout is (its commit)")
    args = ap.parse_args()
    other = args.other.resolve()
    label = args.label or subprocess.run(["git", "-C", str(other), "rev-parse", "--short",
                                          "HEAD"], capture_output=True, text=True).stdout.strip()
    before = load_text()
    rows = []
    for name in SCENES:
        for threads in (1, 2):
            theirs, ours = timed(other, name, threads), timed(ROOT, name, threads)
            rows.append((name, threads, theirs, ours))
            print(f"{name}, {threads} thread(s): {label} {theirs['seconds']:.2f} s, this "
                  f"{ours['seconds']:.2f} s ({theirs['seconds'] / ours['seconds']:.2f}x); "
                  f"same rays: {theirs['rays'] == ours['rays']}", flush=True)
    sys.path.insert(0, str(ROOT))
    from bench.common.sections import update_section
    lines = ["## Against an earlier checkout (bench/performance/against_checkout.py)", "",
             f"`.venv/bin/python bench/performance/against_checkout.py <checkout of {label}>` "
             f"on {date.today().isoformat()} on this project's shared 2-core machine "
             f"({before} before, {load_text()} after): `core.render` at {SIZE[0]}x{SIZE[1]}, "
             f"adaptive 1 → 16 samples as peers.py renders, the better of two renders in one "
             f"fresh process per checkout and case (the first loads the kernels), the two "
             f"checkouts alternating.", "",
             f"| scene | threads | {label} s | this checkout s | speed-up | same rays |",
             "|---|---|---|---|---|---|"]
    for name, threads, theirs, ours in rows:
        lines.append(f"| {name} | {threads} | {theirs['seconds']:.2f} | {ours['seconds']:.2f} "
                     f"| {theirs['seconds'] / ours['seconds']:.2f}x | "
                     f"{'yes' if theirs['rays'] == ours['rays'] else 'no'} |")
    lines += ["", NOTE]
    update_section(ROOT / "docs" / "performance.md", "against-checkout", lines)
    print("wrote docs/performance.md (section: against-checkout)")


if __name__ == "__main__":
    main()
