"""How long Esc waits while the geometry is built: the 1M-triangle terrain.

    .venv/bin/python bench/bvh_cancel.py [--runs 3]

core.render polls cancel before each mesh goes to Embree and before Embree builds the
BVH (core/accel.py); Embree's build itself cannot be interrupted. For each poll k, Esc is
made to go down just after poll k answered False, and the time from then to render()
returning is the wait. Prints one JSON line per poll: the median and worst over the runs.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402


def wait_after_poll(scene, k: int) -> tuple[float, bool]:
    polls = {"count": 0}

    def cancel() -> bool:
        polls["count"] += 1
        if polls["count"] == k:
            polls["down"] = time.perf_counter()      # Esc goes down just after this poll
            return False
        return polls["count"] > k

    result = core.render(scene, core.RenderSettings(samples=1, threads=2), cancel=cancel)
    return time.perf_counter() - polls["down"], result.stats["rays"]["camera"] == 0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    scene = core.load_scene(ROOT / "scenes" / "terrain.json")
    scene.camera = scene.camera.with_resolution(64, 36)
    core.render(scene, core.RenderSettings(samples=1), window=(0, 0, 1, 1))   # warm up
    polls_in_build = len(scene.meshes) + 1
    for k in range(1, polls_in_build + 1):
        waits, untraced = zip(*(wait_after_poll(scene, k) for _ in range(args.runs)))
        print(json.dumps({"triangles": scene.triangle_count, "esc_after_poll": k,
                          "of_polls_in_build": polls_in_build,
                          "median_wait_s": statistics.median(waits), "worst_wait_s": max(waits),
                          "nothing_traced": all(untraced)}))


if __name__ == "__main__":
    main()
