"""How long Esc waits while the geometry is built: the 1M-triangle terrain.

    .venv/bin/python bench/bvh_cancel.py [--runs 3]

core/accel.py polls cancel before each piece of a mesh goes to Embree, between the
steps that gather the arrays, and before Embree builds the BVH; Embree's build and
embreex's copy of one piece cannot be interrupted. Esc going down just after a poll is
seen at the next one, so the gaps between polls are the waits: printed per step, worst
over the runs. Then the last gap in full: Esc just after the poll before the BVH build,
timed until render() returns (the build, and the return), and the CPU time of a piece and
of the build, which is what the waits come to on an idle machine.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.accel import Geometry  # noqa: E402
from core.bvh import BVH_PIECE  # noqa: E402


def poll_gaps(scene) -> np.ndarray:
    """Seconds from the start of the build to the first poll, between polls, and from
    the last poll to the end of the build."""
    marks = [time.perf_counter()]
    Geometry(scene, cancel=lambda: marks.append(time.perf_counter()) and False)
    marks.append(time.perf_counter())
    return np.diff(marks)


def cpu_seconds(scene) -> dict:
    """CPU time (all threads) of handing the meshes to Embree and of its BVH build: what
    the waits come to on an idle machine, whatever the load while this runs."""
    from core.bvh import add_to_embree
    from core.embree import new_scene
    embree, offsets = new_scene(), []
    start = time.process_time()
    for mesh in scene.meshes:
        add_to_embree(embree, mesh, 0, offsets, None)
    added = time.process_time()
    embree.commit()
    return {"cpu_per_embree_piece_s": (added - start) / len(offsets),
            "cpu_bvh_build_s": time.process_time() - added}


def wait_from_last_poll(scene, polls: int) -> float:
    seen = {"count": 0}

    def cancel() -> bool:
        seen["count"] += 1
        if seen["count"] == polls:
            seen["down"] = time.perf_counter()      # Esc goes down just after this poll
            return False
        return seen["count"] > polls

    result = core.render(scene, core.RenderSettings(samples=1, threads=2), cancel=cancel)
    assert result.stats["cancelled"] and result.stats["rays"]["camera"] == 0
    return time.perf_counter() - seen["down"]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    scene = core.load_scene(ROOT / "scenes" / "terrain.json")
    scene.camera = scene.camera.with_resolution(64, 36)
    core.render(scene, core.RenderSettings(samples=1), window=(0, 0, 1, 1))   # warm up
    gaps = np.max([poll_gaps(scene) for _ in range(args.runs)], axis=0)
    # Polls: one per piece handed to Embree, one after them, one per piece of face
    # normals, one before the BVH build; the gaps after them are those steps.
    pieces = -(-scene.triangle_count // BVH_PIECE)
    print(json.dumps({"triangles": scene.triangle_count, "polls": len(gaps) - 1,
                      "worst_embree_piece_s": float(gaps[1:pieces + 1].max()),
                      "gather_s": float(gaps[pieces + 1]),
                      "worst_normals_piece_s": float(gaps[pieces + 2:-1].max()),
                      "bvh_build_s": float(gaps[-1]),
                      "worst_gap_s": float(gaps.max())}))
    waits = [wait_from_last_poll(scene, len(gaps) - 1) for _ in range(args.runs)]
    print(json.dumps({"esc_before_bvh_build_worst_s": max(waits),
                      "median_s": float(np.median(waits)), **cpu_seconds(scene)}))


if __name__ == "__main__":
    main()
