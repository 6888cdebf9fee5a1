"""The filtered glass shadows' kernel (Geometry.transmittance, compiled) of this checkout
against another checkout's, in one process, on the same shadow rays of the glass stack;
writes docs/performance.md's "shadow kernel" section.

Whole renders in separate processes move by up to 1.5x on these shared cores from one
process to the next, more than most kernel changes; timing both kernels turn about in one
process takes that out. The other checkout's `core` is copied and imported under another
name (its imports are relative), so its kernels compile once into the copy's own cache.

    git worktree add --detach /tmp/old eefa683
    .venv/bin/python bench/performance/shadow_kernel_ab.py /tmp/old
"""
from __future__ import annotations

import argparse
import importlib
import shutil
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RAYS = 100_000
ROUNDS = 9
OTHER = "core_other"


def stages(package: str):
    """The compiled back end's stages of the glass stack, from `package`."""
    core = importlib.import_module(package)
    compiled = importlib.import_module(package + ".kernels.compiled")
    plan = importlib.import_module(package + ".wavefront.plan")
    scene = core.load_scene(ROOT / "scenes" / "glass_stack.json")
    scene.camera = scene.camera.with_resolution(40, 24)
    settings = core.RenderSettings(transmissive_shadows="filtered")
    geometry = compiled.CompiledGeometry(scene, settings.offset_epsilon)
    return compiled.NumbaStages(scene, settings, geometry, plan.make_plan(scene, settings),
                                (0, 0, 40, 24)), [np.asarray(light.position, float)
                                                  for light in scene.lights]


def shadow_rays(lights, behind_slabs: bool, seed=5):
    """Points over the floor and among the slabs, each towards one of the lights; or points
    behind the three slabs, towards the key light, through up to six glass faces."""
    rng = np.random.default_rng(seed)
    if behind_slabs:
        o = np.column_stack([rng.uniform(-1.3, 1.3, RAYS), np.full(RAYS, 0.5),
                             rng.uniform(0.05, 2.8, RAYS)])
        to_light = lights[0] - o
    else:
        o = np.column_stack([rng.uniform(-3, 3, RAYS), rng.uniform(-3, 2.9, RAYS),
                             rng.uniform(0.001, 2.8, RAYS)])
        to_light = np.array(lights)[rng.integers(0, len(lights), RAYS)] - o
    tmax = np.linalg.norm(to_light, axis=1)
    return o, to_light / tmax[:, None], tmax


def timed(sides: dict, rays) -> tuple[dict, np.ndarray, dict]:
    """Median ns a shadow ray per checkout, their shares turn about, ROUNDS rounds."""
    o, d, tmax = rays
    seconds = {name: [] for name in sides}
    shares = {}
    for name, (s, _) in sides.items():          # compile or load before timing
        s.geometry.transmittance(o[:8], d[:8], tmax[:8], s._shadow_filter(8), 64)
    for _ in range(ROUNDS):
        for name, (s, _) in sides.items():
            shadow = s._shadow_filter(RAYS)
            start = time.perf_counter()
            shares[name] = s.geometry.transmittance(o, d, tmax, shadow, 64)
            seconds[name].append(time.perf_counter() - start)
    return ({name: 1e9 * float(np.median(v)) / RAYS for name, v in seconds.items()},
            shares["this"], shares)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout's root folder")
    args = ap.parse_args()
    other = args.other.resolve()
    copy = Path(tempfile.gettempdir()) / "whitted-shadow-ab"
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(other / "core", copy / OTHER,
                    ignore=shutil.ignore_patterns("__pycache__"))
    sys.path[:0] = [str(ROOT), str(copy)]
    from bench.common.checkouts import checkout_label
    from bench.common.sections import update_section
    label = checkout_label(other)
    sides = {label: stages(OTHER), "this": stages("core")}
    lines = ["## The glass shadows' kernel against a checkout "
             "(bench/performance/shadow_kernel_ab.py)", "",
             f"`.venv/bin/python bench/performance/shadow_kernel_ab.py <checkout of {label}>` "
             f"on {date.today().isoformat()}: `Geometry.transmittance` (filtered glass "
             f"shadows, compiled) of both checkouts in one process, taking turns, "
             f"{ROUNDS} rounds, on the same {RAYS:,} shadow rays of the glass stack; median "
             f"of the rounds.", "",
             f"| shadow rays | blocked | through glass | {label} ns a ray | this ns a ray "
             f"| speed-up | rays apart |", "|---|---|---|---|---|---|---|"]
    apart_most = 0.0
    for behind, what in ((False, "over the floor and among the slabs, to either light"),
                         (True, "from behind the three slabs to the key light")):
        ns, mine, shares = timed(sides, shadow_rays(sides["this"][1], behind))
        gap = np.abs(mine - shares[label]).max(axis=1)
        apart_most = max(apart_most, float(gap.max()))
        lit = mine.max(axis=1)
        print(f"{what}: {label} {ns[label]:.0f} ns a shadow ray, this {ns['this']:.0f} ns "
              f"({ns[label] / ns['this']:.2f}x); rays apart {int((gap > 1e-9).sum())}")
        lines.append(f"| {what} | {100 * np.mean(lit == 0):.0f} % | "
                     f"{100 * np.mean((lit > 0) & (lit < 1)):.0f} % | {ns[label]:.0f} | "
                     f"{ns['this']:.0f} | {ns[label] / ns['this']:.2f}x | "
                     f"{int((gap > 1e-9).sum())} of {RAYS:,} |")
    lines += ["", f"Rays apart: their shares differ by more than 1e-9 (by {apart_most:.3g} at "
              f"most). They pass within float32 steps of a facet's edge, which one traversal "
              f"from the ray's first origin and a fresh query from each moved origin can see "
              f"on either side."]
    update_section(ROOT / "docs" / "performance.md", "shadow-kernel-ab", lines)
    print("wrote docs/performance.md (section: shadow-kernel-ab)")


if __name__ == "__main__":
    main()
