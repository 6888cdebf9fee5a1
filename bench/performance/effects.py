"""What each effect costs: one scene with effects added one at a time, rays per kind and
time for each; adaptive against uniform anti-aliasing at equal error; a Rays-pass heat
map. Writes docs/effects.md and its pictures.

    .venv/bin/python bench/performance/effects.py            # about two minutes
    .venv/bin/python bench/performance/effects.py --quick    # smaller; writes nothing
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.scene.image import write_image  # noqa: E402
from bench.common.effects_scene import STEPS, scene_at  # noqa: E402
from bench.common.metrics import rmse  # noqa: E402
from bench.common.timing import timed_render  # noqa: E402

REF_SAMPLES = 128


def heat_map(rays: np.ndarray, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(rays.shape[1] / 100 + 1.4, rays.shape[0] / 100 + 0.3),
                           dpi=100)
    im = ax.imshow(rays, cmap="inferno")
    ax.set_axis_off()
    fig.colorbar(im, ax=ax, fraction=0.03, pad=0.02, label="rays per pixel")
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    w, h = (240, 135) if args.quick else (640, 360)
    runs = 1 if args.quick else 3
    images = ROOT / "docs" / "images"
    rows = []
    for step, name in enumerate(STEPS):
        settings = core.RenderSettings(samples=4, max_depth=8, threads=2)
        result, seconds = timed_render(scene_at(step, w, h), settings, runs)
        rows.append((name, seconds, result.stats["rays"], result.stats["plan"]))
        if not args.quick:
            write_image(result.image, images / f"effects-{step}.png")
        print(f"{name}: {seconds:.2f} s, rays {result.stats['rays']}", flush=True)
    # Anti-aliasing at equal error, on the glass step (the area light's noise would hide
    # the edges), against a uniform reference of REF_SAMPLES.
    aa_w, aa_h = (160, 90) if args.quick else (480, 270)
    final = scene_at(3, aa_w, aa_h)
    ref = core.render(final, core.RenderSettings(samples=32 if args.quick else REF_SAMPLES,
                                                 max_depth=8, threads=2)).image
    uniform = []
    for spp in (1, 2, 4, 8, 16, 32):
        res, sec = timed_render(final, core.RenderSettings(samples=spp, max_depth=8, threads=2), 1)
        uniform.append((spp, sec, rmse(res.image, ref), res.stats["samples_per_pixel"]))
    adaptive = []
    for base, threshold, top in ((1, 0.05, 16), (2, 0.05, 32), (4, 0.02, 64)):
        settings = core.RenderSettings(samples=base, max_depth=8, threads=2,
                                       adaptive_threshold=threshold, max_samples=top)
        res, sec = timed_render(final, settings, 1)
        adaptive.append((f"{base} → {top} at {threshold:g}", sec, rmse(res.image, ref),
                         res.stats["samples_per_pixel"], res))
    if args.quick:
        return
    best = adaptive[-1][4]
    write_image(best.image, images / "effects-adaptive.png")
    heat_map(best.passes["samples"], images / "effects-samples.png")
    heat_map(best.passes["rays"], images / "effects-rays.png")
    write_report(rows, uniform, adaptive, (w, h), (aa_w, aa_h))


def write_report(rows, uniform, adaptive, size, aa_size) -> None:
    w, h = size
    lines = ["# Effects: only what a scene calls for", "",
             "Measured by `.venv/bin/python bench/performance/effects.py` on this "
             "project's 2-core "
             f"machine: {w}×{h}, 4 samples, depth 8, 2 threads, medians of 3 runs.", "",
             "## One effect at a time", "",
             "The same three spheres over a checker floor, lit by a point light and the sun; "
             "each step adds one effect. The plan (`result.stats[\"plan\"]`) switches each "
             "stage on only when the scene calls for it, so the cost follows what is present.",
             "", "| step | time s | camera | shadow | reflection | refraction | plan |",
             "|---|---|---|---|---|---|---|"]
    for name, seconds, rays, plan in rows:
        summary = core.wavefront.plan.EffectPlan(**plan).summary()
        lines.append(f"| {name} | {seconds:.2f} | {rays['camera']:,} | {rays['shadow']:,} | "
                     f"{rays['reflection']:,} | {rays['refraction']:,} | {summary} |")
    lines += [""] + [f"![{name}](images/effects-{i}.png)" for i, name in enumerate(STEPS)]
    lines += ["", "## Adaptive against uniform anti-aliasing", "",
              f"On the glass step at {aa_size[0]}×{aa_size[1]}, one run each. Error is the "
              f"RMSE of the sRGB image against a {REF_SAMPLES}-sample uniform render. Adaptive: a first pass of *base* samples; pixels whose samples "
              "differ by more than the threshold, that differ from a neighbour by as much, "
              "that saw two objects, or that a sub-pixel object may cover get four times as "
              "many, and again while their samples still disagree, up to *max*.",
              "", "| uniform samples | time s | RMSE |", "|---|---|---|"]
    for spp, sec, err, _ in uniform:
        lines.append(f"| {spp} | {sec:.2f} | {err:.4f} |")
    lines += ["", "| adaptive (base → max at threshold) | time s | RMSE | mean samples |",
              "|---|---|---|---|"]
    for label, sec, err, mean, _ in adaptive:
        lines.append(f"| {label} | {sec:.2f} | {err:.4f} | {mean:.1f} |")
    lines += ["", equal_error_sentence(uniform, adaptive), "",
              "Samples per pixel of the last adaptive setting (left) and rays traced per "
              "pixel, every kind, the *Whitted Rays* pass (right):", "",
              "![samples](images/effects-samples.png) ![rays](images/effects-rays.png)", ""]
    (ROOT / "docs" / "effects.md").write_text("\n".join(lines))
    print("wrote docs/effects.md")


def equal_error_sentence(uniform, adaptive) -> str:
    """Compare each adaptive setting with the cheapest uniform one at least as accurate."""
    parts = []
    for label, sec, err, mean, _ in adaptive:
        better = [(s, t) for s, t, e, _ in uniform if e <= err]
        if better:
            spp, t = min(better, key=lambda st: st[1])
            parts.append(f"adaptive {label} reaches RMSE {err:.4f} in {sec:.2f} s; uniform "
                         f"needs {spp} samples and {t:.2f} s for as low an error "
                         f"({t / sec:.1f}× the time)")
        else:
            parts.append(f"adaptive {label} reaches RMSE {err:.4f} in {sec:.2f} s, lower than "
                         f"any uniform setting up to 32 samples")
    return "At equal error: " + "; ".join(parts) + "."


if __name__ == "__main__":
    main()
