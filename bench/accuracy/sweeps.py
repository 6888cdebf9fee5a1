"""The accuracy study's sweeps: its sizes (the full study and --quick), its scenes, and each
quality knob varied alone from a scene's settings, timed and measured against a reference
(bench/accuracy/study.py runs them on the core scenes, bench/accuracy/demo_cycles.py on the
demo scene inside Blender, bench/accuracy/glossy.py on the rough scene)."""
from __future__ import annotations

import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import core
from core.scene.emitters import scene_lights
from core.integrator.presets import PRESETS
from core.sampling import LIGHT_SAMPLERS
from core.io.scenefile import load_scene_with_settings
from core.wavefront.volume import MediumTable
from bench.common.effects_scene import scene_at     # the effects scene (area light: step 4)
from bench.common.metrics import errors, pareto_front

ROOT = Path(__file__).resolve().parents[2]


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
    volume_steps: tuple = (1, 2, 4, 8, 16, 32)


FULL = Study((160, 90), 256, (1, 2, 4, 8, 16, 64), 64, 3,
             (1, 4, 16, 64, 256, 1024, 4096), (160, 90), 512)
QUICK = Study((32, 18), 16, (1, 4), 16, 1, (1, 16), (48, 27), 16, thresholds=(0.05,),
              depths=(1, 8), cutoffs=(0.1, 0.0), area_samples=(1, 16), offsets=(0.0, 1e-2),
              glossy_samples=(1, 16), volume_steps=(1, 8))
SCENE_FILES = ("three_spheres", "glass_stack", "terrain", "fog_glass")
LONG_RUN_S = 2.0     # settings slower than this are timed once: noise matters less there


# Branches below this weight are left out of the reference: with no cutoff at all the glass
# stack's ray tree doubles at each of 16 levels; a branch of weight 1e-4 adds a ten-thousandth
# of the radiance it brings back (the swept cutoffs end there, ten times below the default).
REFERENCE_CUTOFF = 1e-4
# The glass stack's and the area light's references take a quarter of the samples: at 256
# either alone would take longer than the whole study may.
REFERENCE_SAMPLES = {"glass_stack": 64, "area_light": 64, "rough": 64, "fog_glass": 64}
REFERENCE_GLOSSY_SAMPLES = 64
REFERENCE_VOLUME_STEPS = 64     # fog_glass at 160×90: its reference took 22 s at 32 steps
ROUGHNESS = 0.3     # of the effects scene's mirror and glass in the "rough" study scene


def reference_settings(base: core.RenderSettings, study: Study) -> core.RenderSettings:
    return replace(base, samples=study.reference_samples, max_depth=16,
                   cutoff=REFERENCE_CUTOFF, area_samples=64, adaptive_threshold=0.0,
                   fresnel="exact", glossy_samples=REFERENCE_GLOSSY_SAMPLES,
                   volume_steps=REFERENCE_VOLUME_STEPS)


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
    if MediumTable(scene).scatters:
        rows += [("volume_steps", str(n), replace(base, volume_steps=n))
                 for n in study.volume_steps]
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
    scene = scene_at(3, width, height)
    for m in scene.materials:
        if m.is_specular:
            m.roughness = ROUGHNESS
    return scene
