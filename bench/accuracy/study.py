"""What accuracy costs in time: every quality knob swept against a reference render.

For each study scene: a reference (many samples, deep recursion, no cutoff, many area-light
samples), then each knob varied alone from the scene's own settings, the presets, and
(on the demo scene, whose Blender materials Whitted and Cycles model alike) Cycles in the
Whitted domain from 1 to 4096 samples. Each setting: median wall time, rays traced, and
its error against the reference after sRGB encoding (bench/common/metrics.py). Writes
docs/accuracy.md, docs/accuracy.json, the plots in docs/images/accuracy-*.png, and
core/integrator/preset_costs.json (each preset's time relative to Final, which the Blender panel
quotes).

    .venv/bin/python bench/accuracy/study.py            # the study (about 12 minutes)
    .venv/bin/python bench/accuracy/study.py --quick    # tiny images, writes under out/ (CI)
    .venv/bin/python bench/accuracy/study.py --headline # only Whitted against Cycles at 640x360
                                                        # (bench/accuracy/headline.py, 13-18 min)

The sweeps themselves are in bench/accuracy/sweeps.py, the demo scene through Whitted and
Cycles in bench/accuracy/demo_cycles.py, the report in bench/accuracy/report.py.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from core.integrator.presets import COSTS_FILE, PRESETS  # noqa: E402
from bench.accuracy.demo_process import demo_in_subprocess  # noqa: E402
from bench.accuracy.headline import run as run_headline  # noqa: E402
from bench.accuracy.report import write_all  # noqa: E402
from bench.accuracy.sweeps import FULL, QUICK, study_scenes  # noqa: E402


def preset_costs(results: list[dict]) -> dict[str, float]:
    """Each preset's time over Final's, the geometric mean over the scenes."""
    costs = {}
    for name in PRESETS:
        ratios = []
        for r in results:
            t = {row["setting"]: row["seconds"] for row in r["rows"] if row["knob"] == "preset"}
            ratios.append(t[name] / t["final"])
        costs[name] = float(statistics.geometric_mean(ratios))
    return costs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-cycles", action="store_true", help="skip the Blender/Cycles part")
    ap.add_argument("--headline", action="store_true",
                    help="only the headline, Whitted against Cycles on the demo at 640x360, "
                         "into its own section of docs/accuracy.md (bench/accuracy/headline.py)")
    args = ap.parse_args()
    if args.headline:
        run_headline(args.quick)
        return
    study = QUICK if args.quick else FULL
    start = time.perf_counter()
    results = study_scenes(study)
    demo = None
    if not args.no_cycles:
        demo = demo_in_subprocess(args.quick)
    out = ROOT / ("out/accuracy-quick" if args.quick else "docs")
    costs = preset_costs(results)
    write_all(out, results, demo, costs, study, quick=args.quick,
              elapsed=time.perf_counter() - start)
    if not args.quick:
        COSTS_FILE.write_text(json.dumps(costs, indent=1) + "\n")
    print(f"study done in {time.perf_counter() - start:.0f} s; wrote {out}")


if __name__ == "__main__":
    main()
