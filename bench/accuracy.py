"""What accuracy costs in time: every quality knob swept against a reference render.

For each study scene: a reference (many samples, deep recursion, no cutoff, many area-light
samples), then each knob varied alone from the scene's own settings, the presets, and
(on the demo scene, whose Blender materials Whitted and Cycles model alike) Cycles in the
Whitted domain from 1 to 4096 samples. Each setting: median wall time, rays traced, and
its error against the reference after sRGB encoding (bench/metrics.py). Writes
docs/accuracy.md, docs/accuracy.json, the plots in docs/images/accuracy-*.png, and
core/preset_costs.json (each preset's time relative to Final, which the Blender panel
quotes).

    .venv/bin/python bench/accuracy.py            # the study (about 12 minutes)
    .venv/bin/python bench/accuracy.py --quick    # tiny images, writes under out/ (CI)
    .venv/bin/python bench/accuracy.py --headline # only Whitted against Cycles at 640x360
                                                  # (bench/accuracy_headline.py, 13-18 minutes)
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).parent))

import core  # noqa: E402
from core.emitters import scene_lights  # noqa: E402
from core.presets import PRESETS  # noqa: E402
from core.sampling import LIGHT_SAMPLERS  # noqa: E402
from core.scenefile import load_scene_with_settings  # noqa: E402
from metrics import errors, pareto_front  # noqa: E402


@dataclass
class Study:
    """How big the study is: the full one, or --quick for CI."""
    size: tuple[int, int]
    reference_samples: int
    samples: tuple
    max_samples: int
    runs: int
    cycles_samples: tuple
    demo_size: tuple[int, int]
    demo_reference_samples: int
    thresholds: tuple = (0.1, 0.03, 0.01)
    depths: tuple = (1, 2, 3, 4, 8, 16)
    cutoffs: tuple = (0.1, 0.01, 1e-3, 1e-4)
    area_samples: tuple = (1, 4, 16, 64)
    glossy_samples: tuple = (1, 4, 16, 64)
    offsets: tuple = (0.0, 1e-4, 1e-2)


FULL = Study((160, 90), 256, (1, 2, 4, 8, 16, 64), 64, 3,
             (1, 4, 16, 64, 256, 1024, 4096), (160, 90), 512)
QUICK = Study((32, 18), 16, (1, 4), 16, 1, (1, 16), (48, 27), 16, thresholds=(0.05,),
              depths=(1, 8), cutoffs=(0.1, 0.0), area_samples=(1, 16), offsets=(0.0, 1e-2),
              glossy_samples=(1, 16))
SCENE_FILES = ("three_spheres", "glass_stack", "terrain")
LONG_RUN_S = 2.0     # settings slower than this are timed once: noise matters less there


# Branches below this weight are left out of the reference: with no cutoff at all the glass
# stack's ray tree doubles at each of 16 levels; a branch of weight 1e-4 adds a ten-thousandth
# of the radiance it brings back (the swept cutoffs end there, ten times below the default).
REFERENCE_CUTOFF = 1e-4
# The glass stack's and the area light's references take a quarter of the samples: at 256
# either alone would take longer than the whole study may.
REFERENCE_SAMPLES = {"glass_stack": 64, "area_light": 64, "rough": 64}
REFERENCE_GLOSSY_SAMPLES = 64
ROUGHNESS = 0.3     # of the effects scene's mirror and glass in the "rough" study scene


def reference_settings(base: core.RenderSettings, study: Study) -> core.RenderSettings:
    return replace(base, samples=study.reference_samples, max_depth=16,
                   cutoff=REFERENCE_CUTOFF, area_samples=64, adaptive_threshold=0.0,
                   fresnel="exact", glossy_samples=REFERENCE_GLOSSY_SAMPLES)


def sweep(base: core.RenderSettings, scene: core.Scene, study: Study) -> list[tuple]:
    """(knob, label, settings): each knob alone from `base`, then the presets. Knobs the
    scene gives no work to (area samples without an area light) are left out."""
    rows = [("samples", str(n), replace(base, samples=n)) for n in study.samples]
    for threshold in study.thresholds:
        rows.append(("adaptive", f"{base.samples} → {study.max_samples} at {threshold:g}",
                     replace(base, adaptive_threshold=threshold,
                             max_samples=study.max_samples)))
    rows += [("max_depth", str(d), replace(base, max_depth=d)) for d in study.depths]
    rows += [("cutoff", f"{c:g}", replace(base, cutoff=c)) for c in study.cutoffs]
    if any(light.has_extent for light in scene_lights(scene)):
        rows += [("area_samples", str(n), replace(base, area_samples=n))
                 for n in study.area_samples]
        # Where the area-light samples lie (docs/light-sampling.md), at the scene's count.
        rows += [("light_sampler", name, replace(base, light_sampler=name))
                 for name in LIGHT_SAMPLERS]
    if any(m.is_glossy for m in scene.materials):
        rows += [("glossy_samples", str(n), replace(base, glossy_samples=n))
                 for n in study.glossy_samples]
    rows += [("fresnel", f, replace(base, fresnel=f)) for f in ("exact", "schlick")]
    # The textbook fixed offset against the robust one (0), docs/robustness.md.
    rows += [("offset", "robust" if e == 0 else f"epsilon {e:g}",
              replace(base, offset_epsilon=e)) for e in study.offsets]
    rows += [("preset", name, core.preset_settings(name, base)) for name in PRESETS]
    return rows


def measure(scene, settings, reference, runs: int, render=core.render) -> dict:
    times, result = [], None
    for _ in range(runs):
        start = time.perf_counter()
        result = render(scene, settings)
        times.append(time.perf_counter() - start)
        if times[0] > LONG_RUN_S:
            break
    return {"seconds": statistics.median(times), "runs": len(times),
            "rays": int(sum(result.stats["rays"].values())),
            **errors(result.image, reference)}


def study_scene(name: str, scene, base, study: Study, render=core.render,
                reference_samples: int | None = None) -> dict:
    """Reference, sweep and Pareto front of one scene (`render`: the core to use)."""
    start = time.perf_counter()
    ref_settings = reference_settings(base, study)
    if reference_samples:
        ref_settings = replace(ref_settings, samples=reference_samples)
    ref = render(scene, ref_settings)
    rows = []
    for knob, label, settings in sweep(base, scene, study):
        row = {"knob": knob, "setting": label,
               **measure(scene, settings, ref.image, study.runs, render)}
        rows.append(row)
        print(f"  {name} {knob} {label}: {row['seconds']:.2f} s, RMSE {row['rmse']:.4f}",
              file=sys.stderr, flush=True)
    front = pareto_front([(r["seconds"], r["rmse"]) for r in rows])
    for i in front:
        rows[i]["pareto"] = True
    return {"scene": name, "size": [scene.camera.width, scene.camera.height], "rows": rows,
            "reference": {"samples": ref_settings.samples, "max_depth": 16,
                          "cutoff": REFERENCE_CUTOFF,
                          "area_samples": 64, "seconds": ref.stats["seconds"]["total"]},
            "reference_image": ref.image,
            "study_seconds": time.perf_counter() - start}


def study_scenes(study: Study) -> list[dict]:
    from effects import scene_at     # the effects scene with an area light
    results = []
    for name in SCENE_FILES:
        scene, defaults = load_scene_with_settings(ROOT / "scenes" / f"{name}.json")
        scene.camera = scene.camera.with_resolution(*study.size)
        results.append(study_scene(name, scene, core.RenderSettings(**defaults), study,
                                   reference_samples=REFERENCE_SAMPLES.get(name)
                                   if study is FULL else None))
    area = scene_at(4, *study.size)
    results.append(study_scene("area_light", area, core.RenderSettings(), study,
                               reference_samples=REFERENCE_SAMPLES["area_light"]
                               if study is FULL else None))
    results.append(study_scene("rough", rough_scene(*study.size), core.RenderSettings(), study,
                               reference_samples=REFERENCE_SAMPLES["rough"]
                               if study is FULL else None))
    return results


def rough_scene(width: int, height: int) -> core.Scene:
    """The effects scene with its mirror and glass made rough (glossy_samples' scene)."""
    from effects import scene_at
    scene = scene_at(3, width, height)
    for m in scene.materials:
        if m.is_specular:
            m.roughness = ROUGHNESS
    return scene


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
                         "into its own section of docs/accuracy.md (bench/accuracy_headline.py)")
    args = ap.parse_args()
    if args.headline:
        from accuracy_headline import run
        run(args.quick)
        return
    study = QUICK if args.quick else FULL
    start = time.perf_counter()
    results = study_scenes(study)
    demo = None
    if not args.no_cycles:
        from accuracy_cycles import demo_in_subprocess
        demo = demo_in_subprocess(args.quick)
    from accuracy_report import write_all
    out = ROOT / ("out/accuracy-quick" if args.quick else "docs")
    costs = preset_costs(results)
    write_all(out, results, demo, costs, study, quick=args.quick,
              elapsed=time.perf_counter() - start)
    if not args.quick:
        (ROOT / "core" / "preset_costs.json").write_text(json.dumps(costs, indent=1) + "\n")
    print(f"study done in {time.perf_counter() - start:.0f} s; wrote {out}")


if __name__ == "__main__":
    main()
