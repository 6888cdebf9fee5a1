"""The gallery: every scene in bench/gallery/scenes/ rendered by Whitted and by Cycles (in
the Whitted domain, tests/support/cycles_domain.py) side by side, labelled with each one's
render time, into docs/images/gallery/<name>.png, and docs/gallery.md listing them all.

    .venv/bin/python bench/gallery/gallery.py                   # every scene (bpy 4.5 wheel)
    .venv/bin/python bench/gallery/gallery.py --only environment

A scene module has TITLE, CAPTION and build(sc), which fills a scene that has been reset
with read_factory_settings(use_empty=True) and given the engine and resolution; it may set
sc.whitted's settings, and CYCLES_SAMPLES if the default is not enough to be clean.
What the export could not map exactly is listed under each picture.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENES = Path(__file__).parent / "scenes"
IMAGES = ROOT / "docs" / "images" / "gallery"
sys.path.insert(0, str(ROOT))                         # bench.gallery.scenes share parts
sys.path.insert(0, str(ROOT / "scenes"))
sys.path.insert(0, str(ROOT / "tests" / "support"))   # cycles_domain

import bpy  # noqa: E402
import demo  # noqa: E402  (load_addon: this checkout as the package `whitted`)

WIDTH, HEIGHT = 320, 180
CYCLES_SAMPLES = 128
WHITTED_SAMPLES = 16
LABEL_HEIGHT = 18


def scene_modules(only: str | None = None) -> dict:
    """name → module, for every bench/gallery/scenes/*.py (or just `only`)."""
    paths = sorted(p for p in SCENES.glob("*.py") if not p.name.startswith("_"))
    if only is not None:
        paths = [p for p in paths if p.stem == only]
        if not paths:
            known = ", ".join(p.stem for p in SCENES.glob("*.py") if not p.name.startswith("_"))
            raise SystemExit(f"no gallery scene {only!r}; there are: {known}")
    modules = {}
    for path in paths:
        spec = importlib.util.spec_from_file_location(f"bench.gallery.scenes.{path.stem}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for needed in ("TITLE", "CAPTION", "build"):
            if not hasattr(module, needed):
                raise SystemExit(f"{path}: a gallery scene needs {needed}")
        modules[path.stem] = module
    return modules


def fresh_scene(width: int, height: int):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "WHITTED"
    sc.render.resolution_x, sc.render.resolution_y = width, height
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "PNG"
    sc.view_settings.view_transform = "Standard"
    sc.whitted.samples = WHITTED_SAMPLES
    return sc


def render_timed(sc, path: Path) -> float:
    sc.render.filepath = str(path)
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    return time.perf_counter() - start


def export_warnings() -> list[str]:
    """What the final render's export reports (its motion blur's time slices included)."""
    from whitted.addon.export import export_scene
    from whitted.core.integrator.shutter import slice_count
    sc = bpy.context.scene
    slices = slice_count(sc.whitted.render_settings(threads=0, chunk_size=65536))
    return export_scene(bpy.context.evaluated_depsgraph_get(), time_slices=slices).warnings


def render_scene(name: str, module, width: int, height: int, work: Path) -> dict:
    from cycles_domain import use_cycles_in_whitted_domain
    sc = fresh_scene(width, height)
    module.build(sc)
    warnings = export_warnings()
    whitted_samples = sc.whitted.samples
    whitted_s = render_timed(sc, work / f"{name}-whitted.png")
    cycles_samples = getattr(module, "CYCLES_SAMPLES", CYCLES_SAMPLES)
    use_cycles_in_whitted_domain(sc, cycles_samples)
    cycles_s = render_timed(sc, work / f"{name}-cycles.png")
    labels = (f"Whitted  {whitted_samples} spp  {whitted_s:.1f} s",
              f"Cycles  {cycles_samples} spp  {cycles_s:.1f} s")
    side_by_side(work / f"{name}-whitted.png", work / f"{name}-cycles.png", labels,
                 IMAGES / f"{name}.png")
    return {"name": name, "title": module.TITLE, "caption": module.CAPTION,
            "size": f"{width}x{height}", "whitted_samples": whitted_samples,
            "whitted_s": round(whitted_s, 2), "cycles_samples": cycles_samples,
            "cycles_s": round(cycles_s, 2), "warnings": warnings}


def side_by_side(left: Path, right: Path, labels: tuple[str, str], target: Path) -> None:
    """The two renders next to each other under a band that names each (Pillow)."""
    from PIL import Image, ImageDraw, ImageFont
    shots = [Image.open(p).convert("RGB") for p in (left, right)]
    w, h = shots[0].size
    out = Image.new("RGB", (2 * w, h + LABEL_HEIGHT), (24, 24, 24))
    draw = ImageDraw.Draw(out)
    font = ImageFont.load_default()
    for i, (shot, label) in enumerate(zip(shots, labels)):
        out.paste(shot, (i * w, LABEL_HEIGHT))
        draw.text((i * w + 6, 3), label, fill=(235, 235, 235), font=font)
    target.parent.mkdir(parents=True, exist_ok=True)
    out.save(target)


def write_markdown(records: list[dict]) -> None:
    lines = ["# Gallery: Whitted and Cycles side by side", "",
             "Each scene is a module in `bench/gallery/scenes/`, rendered by "
             "`.venv/bin/python bench/gallery/gallery.py` (bpy 4.5 wheel, this project's 2-core "
             "machine): Whitted on the left, Cycles on the right in the Whitted domain (no "
             "diffuse bounces or caustics, box filter, denoising off; "
             "tests/support/cycles_domain.py), Standard view transform. The labels give "
             "each engine's samples per pixel and render time.", ""]
    for r in records:
        lines += [f"## {r['title']}", "", f"![{r['title']}](images/gallery/{r['name']}.png)", "",
                  f"*{r['caption']}* ({r['size']}; `bench/gallery/scenes/{r['name']}.py`)", ""]
        if r["warnings"]:
            lines += ["What Whitted's render report says for this scene:", ""]
            lines += [f"- {w}" for w in r["warnings"]] + [""]
    (ROOT / "docs" / "gallery.md").write_text("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="render this one scene (a module name)")
    parser.add_argument("--width", type=int, default=WIDTH)
    parser.add_argument("--height", type=int, default=HEIGHT)
    args = parser.parse_args()
    modules = scene_modules(args.only)
    work = ROOT / "out" / "gallery"
    work.mkdir(parents=True, exist_ok=True)
    whitted = demo.load_addon()
    from whitted.core.integrator.render import prepare_backend
    prepare_backend()        # compiling the kernels is not part of any render's time
    try:
        for name, module in modules.items():
            record = render_scene(name, module, args.width, args.height, work)
            (IMAGES / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
            print(f"{name}: Whitted {record['whitted_s']:.1f} s, Cycles "
                  f"{record['cycles_s']:.1f} s", flush=True)
    finally:
        whitted.unregister()     # bpy 4.5 hangs at exit while an engine is registered
    # Every scene rendered so far, this run's and earlier ones' (--only keeps the rest).
    names = [p.stem for p in sorted(SCENES.glob("*.py")) if not p.name.startswith("_")]
    records = [json.loads((IMAGES / f"{n}.json").read_text()) for n in names
               if (IMAGES / f"{n}.json").exists()]
    write_markdown(records)
    print(f"wrote docs/gallery.md ({len(records)} scenes)")


if __name__ == "__main__":
    main()
