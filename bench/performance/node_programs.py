"""Shader node programs: the compiled interpreter against the NumPy reference on one
million hits of a 10-op program (checker → HSV → Overlay Mix), in CPU seconds, and how
long the interpreter's first call takes (a compile, or a load from Numba's cache).

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python bench/performance/node_programs.py
"""
import time

import numpy as np

from core.nodes import ProgramBuilder
from core.nodes import codes as c
from core.nodes.reference import run

HITS = 1_000_000


def program():
    b = ProgramBuilder()
    uv = b.input(c.IN_UV)
    checker = b.op(c.CHECKER, 0, [uv, b.constant((0.9, 0.2, 0.1)), b.constant((0.1, 0.3, 0.8)),
                                  b.constant(8.0)])
    hsv = b.op(c.HSV, 0, [b.constant((0.6, 1.0, 1.0)), b.constant(1.0), checker])
    return b.finish(b.op(c.MIX, c.BLEND_MODES.index("OVERLAY"), [b.constant(0.5), hsv, uv]))


def main():
    start = time.perf_counter()
    from core.kernels import nodes as knodes
    p = program()
    rng = np.random.default_rng(0)
    uv, pos = rng.uniform(0, 1, (HITS, 2)), rng.uniform(-1, 1, (HITS, 3))
    rho = np.zeros((HITS, 3))
    args = (np.zeros(HITS, np.int32), 0, uv, pos, pos, pos, p.code, p.consts, p.registers,
            p.output, *p.packed_images, rho)
    knodes.evaluate(*args[:2], uv[:1], pos[:1], pos[:1], pos[:1], *args[6:-1], rho[:1])
    first = time.perf_counter() - start
    t0 = time.process_time()
    knodes.evaluate(*args)
    compiled = time.process_time() - t0
    t0 = time.process_time()
    reference = run(p, uv, pos, pos)
    numpy_time = time.process_time() - t0
    print(f"first call (import + compile or cache load) {first:.1f} s; {len(p.code)} ops x "
          f"{HITS:,} hits: compiled {compiled:.2f} s CPU, NumPy reference {numpy_time:.2f} s "
          f"CPU; largest difference {np.abs(reference - rho).max():.1e}")


if __name__ == "__main__":
    main()
