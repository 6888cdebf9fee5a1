"""Single kernels timed alone (best of 7, CPU time, one thread), for changes too small to
see through this machine's noise in a whole render.

    .venv/bin/python bench/kernels.py
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.shapes import sphere_t  # noqa: E402


def sphere_kernel(n: int = 500_000) -> float:
    """The three spheres of three_spheres.json against camera-like rays."""
    rng = np.random.default_rng(0)
    o = np.column_stack([rng.uniform(-3, 3, n), np.full(n, -8.0), rng.uniform(0, 3, n)])
    d = np.tile([0.0, 1.0, 0.0], (n, 1)) + rng.normal(0, 0.05, (n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tmax = np.full(n, np.inf)
    best = np.inf
    for _ in range(7):
        start = time.process_time()
        for c in ((2.3, 0.6, 1), (-2.3, 0.6, 1), (0, -0.4, 1)):
            sphere_t(o, d, np.array(c), 1.0, tmax)
        best = min(best, time.process_time() - start)
    return best


if __name__ == "__main__":
    print(f"sphere_t, 3 spheres x 500,000 rays: {sphere_kernel() * 1000:.1f} ms")
