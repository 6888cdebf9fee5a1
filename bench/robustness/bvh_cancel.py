"""How long Esc waits while the geometry is built: the 1M-triangle terrain.

    .venv/bin/python bench/robustness/bvh_cancel.py [--runs 3]
    .venv/bin/python bench/robustness/bvh_cancel.py --speed  # Embree's speed, whole mesh or pieces

core/reference/accel.py polls cancel before each piece of a mesh goes to Embree, between the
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

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.reference.accel import Geometry  # noqa: E402
from core.embree.bvh import BVH_PIECE  # noqa: E402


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
    from core.embree.bvh import add_to_embree
    from core.embree.library import new_scene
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


def embree_speed(scene, runs: int = 7, rays: int = 400_000) -> dict:
    """Seconds of Embree's closest-hit query for rays from the terrain's camera to random
    points of it, the mesh as one Embree geometry and in BVH_PIECE pieces (median of runs,
    alternating), and whether both find the same triangles at the same distances."""
    import statistics
    from core.embree import bvh
    rng = np.random.default_rng(0)
    o = np.tile(np.asarray(scene.camera.position, np.float64), (rays, 1))
    target = np.c_[rng.uniform(-10, 10, rays), rng.uniform(-10, 10, rays), np.zeros(rays)]
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    geometries = {}
    for name, piece in (("whole", 1 << 40), ("pieces", BVH_PIECE)):
        bvh.BVH_PIECE = piece
        geometries[name] = Geometry(scene)
    bvh.BVH_PIECE = BVH_PIECE
    seconds = {name: [] for name in geometries}
    for _ in range(runs):
        for name, g in geometries.items():
            start = time.perf_counter()
            g.embree.intersect(o32, d32, np.full(rays, 3e38, np.float32))
            seconds[name].append(time.perf_counter() - start)
    whole, pieces = (g.intersect(o, d, np.full(rays, np.inf)) for g in geometries.values())
    return {"rays": rays, **{f"{k}_s": statistics.median(v) for k, v in seconds.items()},
            "same_hits": bool(np.array_equal(whole.index, pieces.index)
                              and np.array_equal(whole.t, pieces.t))}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--speed", action="store_true")
    args = parser.parse_args()
    scene = core.load_scene(ROOT / "scenes" / "terrain.json")
    if args.speed:
        print(json.dumps(embree_speed(scene)))
        return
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
