"""How long each Embree call keeps other Python threads waiting (the GIL), per back end:

  .venv/bin/python bench/performance/embree_gil.py [--segments 256]

A thread sleeps 1 ms at a time while the main thread adds a UV sphere's triangles, builds
the BVH and intersects 100,000 rays; the longest gap between the sleeper's wake-ups is how
long that call held the GIL. embreex copies the mesh element by element in Python-level
Cython and builds without releasing the GIL; Embree 3 through ctypes (Debian's Blender)
releases it in every call. This is the viewport's main-thread stall after a change
(docs/performance.md, The viewport).
"""
import argparse
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from core.embree import library as embree  # noqa: E402
from core.scene.generators import uv_sphere  # noqa: E402


class Sleeper:
    """The longest gap between 1 ms sleeps of a second thread, reset per measurement."""

    def __init__(self):
        self.gaps, self.running = [], True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        time.sleep(0.05)

    def _run(self):
        last = time.perf_counter()
        while self.running:
            time.sleep(0.001)
            now = time.perf_counter()
            self.gaps.append(now - last)
            last = now

    def measure(self, call):
        self.gaps.clear()
        start = time.perf_counter()
        call()
        seconds = time.perf_counter() - start
        time.sleep(0.005)                  # the sleeper's first gap after the call
        return seconds, max(self.gaps, default=0.0)

    def stop(self):
        self.running = False
        self.thread.join()


def embree3_installed() -> bool:
    try:
        embree._embree3()
        return True
    except (OSError, RuntimeError):
        return False


def measure(name: str, vertices, triangles, sleeper: Sleeper) -> dict:
    scene = embree.Embree3Scene() if name == "embree3" else embree.EmbreexScene()
    rng = np.random.default_rng(0)
    origins = np.zeros((100_000, 3), np.float32)
    origins[:, 2] = -5.0
    directions = (rng.normal(size=(100_000, 3)) * 0.1).astype(np.float32)
    directions[:, 2] = 1.0
    far = np.full(100_000, 1e30, np.float32)
    return dict(add=sleeper.measure(lambda: scene.add_triangles(vertices, triangles)),
                commit=sleeper.measure(scene.commit),
                intersect=sleeper.measure(lambda: scene.intersect(origins, directions, far)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=256)
    parser.add_argument("--backend", choices=embree.BACKENDS,
                        help="measure this one only (one process each: both libraries "
                             "export the same rtc* names)")
    args = parser.parse_args(argv)
    if args.backend is None:
        print("| back end | add triangles | build (commit) | intersect |")
        print("|---|---|---|---|")
        for name in ["embreex"] + ["embree3"] * embree3_installed():
            subprocess.run([sys.executable, __file__, "--backend", name,
                            "--segments", str(args.segments)], check=True)
        print(f"a UV sphere of {args.segments} segments, 100,000 rays; each cell: seconds "
              f"of the call / longest wait of another thread")
        return
    vertices, triangles = uv_sphere(radius=1.0, segments=args.segments,
                                    rings=args.segments // 2)[:2]
    sleeper = Sleeper()
    try:
        row = measure(args.backend, vertices, triangles, sleeper)
    finally:
        sleeper.stop()
    cells = " | ".join(f"{s * 1000:.0f} / {g * 1000:.0f} ms" for s, g in row.values())
    print(f"| {args.backend} ({len(triangles):,} triangles) | {cells} |", flush=True)


if __name__ == "__main__":
    main()
