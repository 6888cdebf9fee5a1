"""What rough reflection costs: glossy_samples swept on the rough study scene (the effects
scene with its mirror and glass at roughness 0.3) against a reference, with the time and
rays of each setting. Writes the "glossy" sections of docs/accuracy.md and
docs/performance.md (bench/accuracy/study.py sweeps the same knob in the full study).

    .venv/bin/python bench/accuracy/glossy.py            # about three minutes on 2 cores
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.accuracy.sweeps import rough_scene  # noqa: E402
from bench.common.metrics import errors  # noqa: E402
from bench.common.sections import update_section  # noqa: E402

SIZE = (96, 54)
SAMPLES = 4
SWEEP = (1, 2, 4, 8, 16, 32)
REFERENCE = dict(samples=16, glossy_samples=64)


def timed(scene, settings):
    start = time.perf_counter()
    result = core.render(scene, settings)
    return time.perf_counter() - start, result


def main() -> None:
    scene = rough_scene(*SIZE)
    base = core.RenderSettings(samples=SAMPLES, threads=2)
    core.render(scene, replace(base, samples=1, glossy_samples=1))      # kernels loaded
    ref_s, ref = timed(scene, replace(base, **REFERENCE))
    rows = []
    for n in SWEEP:
        seconds, result = timed(scene, replace(base, glossy_samples=n))
        rays = result.stats["rays"]
        rows.append((n, seconds, rays["glossy"], result.stats["seconds"]["spawn"],
                     errors(result.image, ref.image)["rmse"]))
        print(f"glossy_samples {n}: {seconds:.2f} s, RMSE {rows[-1][-1]:.4f}", flush=True)
    head = (f"Rough study scene (effects scene, mirror and glass at roughness 0.3), "
            f"{SIZE[0]}x{SIZE[1]}, {SAMPLES} camera samples, 2 threads, against a reference "
            f"of {REFERENCE['samples']} samples × {REFERENCE['glossy_samples']} glossy "
            f"samples ({ref_s:.1f} s); `.venv/bin/python bench/accuracy/glossy.py` on the shared "
            f"2-core machine.")
    accuracy = ["## Glossy samples (bench/accuracy/glossy.py)", "", head, "",
                "| glossy_samples | time s | glossy rays | RMSE (sRGB) |", "|---|---|---|---|"]
    accuracy += [f"| {n} | {s:.2f} | {g:,} | {e:.4f} |" for n, s, g, _, e in rows]
    accuracy += ["", "What error is left at many lobe rays is the camera samples' (4 against "
                 "the reference's 16); the presets take the knee: Draft 2, Preview 4, Final 8 "
                 "(core/integrator/presets.py), where more camera samples average the lobe too."]
    (_, _, g0, sp0, _), (_, _, g1, sp1, _) = rows[0], rows[-1]
    marginal = 1e6 * (sp1 - sp0) / max(g1 - g0, 1)
    performance = ["## Rough reflection (bench/accuracy/glossy.py)", "", head, "",
                   "| glossy_samples | glossy rays | spawn stage s (all threads) |",
                   "|---|---|---|"]
    performance += [f"| {n} | {g:,} | {sp:.2f} |" for n, _, g, sp, _ in rows]
    performance += ["", f"Each glossy ray added costs the spawn stage {marginal:.1f} µs "
                    f"(first row to last); the load average was {os.getloadavg()[0]:.1f} at "
                    f"the end."]
    update_section(ROOT / "docs" / "accuracy.md", "glossy", accuracy,
                   title="# What accuracy costs in time")
    update_section(ROOT / "docs" / "performance.md", "glossy", performance)


if __name__ == "__main__":
    main()
