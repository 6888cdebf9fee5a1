"""Robustness, measured: robust offsets against a fixed epsilon (pictures and time), every
kind of bad input in bench/robustness/bad_inputs.py through the CLI (exit status, message,
traceback, image written), and peak memory against the render budget's estimate
(bench/robustness/memory.py).
Writes docs/images/robustness-offsets.png and those sections of docs/robustness.md.

    .venv/bin/python bench/robustness/robustness.py [--only offsets,bad-input,memory]
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.scene.generators import box, uv_sphere  # noqa: E402
from core.scene.image import to_png_bytes  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from bench.common.timing import timed_render  # noqa: E402

EPSILON = 1e-4          # a common textbook choice, in scene units
WIDTH, HEIGHT = 320, 200


def still_life(scale: float, offset: float) -> core.Scene:
    """A sphere, a box standing a hair above the floor, a floor; scaled, then moved."""
    shift = np.array([offset, offset, offset])
    scene = core.Scene()
    v, t, n, _ = uv_sphere((0, 0, scale), scale, 48, 24)
    scene.add_mesh(v + shift, t, core.Material(diffuse=(0.8, 0.3, 0.2)), normals=n)
    v, t, _, _ = box((1.8 * scale, 0.4 * scale, 0.505 * scale), (scale, scale, scale))
    scene.add_mesh(v + shift, t, core.Material(diffuse=(0.2, 0.5, 0.8)))
    q = np.array([[-6, -6, 0], [6, -6, 0], [6, 6, 0], [-6, 6, 0]]) * scale
    scene.add_mesh(q + shift, np.array([[0, 1, 2], [0, 2, 3]]),
                   core.Material(diffuse=(0.7, 0.7, 0.7)))
    scene.add_light(core.SunLight(direction=(-1, 0.6, -0.8), strength=2.5))
    scene.camera = core.Camera.look_at(eye=np.array([0.3, -6, 2.5]) * scale + shift,
                                       target=np.array([0.6, 0, 0.6]) * scale + shift,
                                       width=WIDTH, height=HEIGHT)
    return scene


CASES = [("unit scale", 1.0, 0.0), ("far from the origin (1e4)", 1.0, 1e4),
         ("a thousandth of the size", 1e-3, 0.0)]


def render_with(scene, epsilon: float, runs: int = 3):
    return timed_render(scene, core.RenderSettings(samples=4, threads=2,
                                                   offset_epsilon=epsilon), runs)


def case_table() -> list[str]:
    """Every hard case with its docstring (what it guards against), read from the tests."""
    import ast
    lines = ["## The hard cases (tests/core/hard_cases)", "",
             "Each test's docstring, as written in the suite: what it asserts and the "
             "failure it guards against. `make test` runs them all.", "",
             "| test | what it guards against |", "|---|---|"]
    for path in sorted((ROOT / "tests" / "core" / "hard_cases").glob("test_*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                doc = " ".join((ast.get_docstring(node) or "").split())
                params = [d for d in node.decorator_list if isinstance(d, ast.Call)
                          and getattr(d.func, "attr", "") == "parametrize"]
                cases = f" ×{len(params[0].args[1].elts)}" if params else ""
                lines.append(f"| `{path.stem}::{node.name}`{cases} | {doc} |")
    return lines


def bad_input_section() -> list[str]:
    """Every case of bench/robustness/bad_inputs.py, bad_paths.py and bad_more.py through the
    CLI, as a table."""
    import tempfile
    from bench.robustness.bad_inputs import CASES, run_case
    from bench.robustness.bad_more import MORE_CASES
    from bench.robustness.bad_paths import PATH_CASES
    cases = CASES + PATH_CASES + MORE_CASES
    outcomes = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, case in enumerate(cases):
            outcomes.append(run_case(case, Path(tmp) / f"case{i}", ROOT))
            print(f"{case.category}: {case.label}: exit {outcomes[-1].code}, "
                  f"{outcomes[-1].verdict}", flush=True)
    counts = {kind: sum(o.verdict.startswith(kind) for o in outcomes)
              for kind in ("TRACEBACK", "SILENT WRONG IMAGE", "HANG", "DATA LOSS")}
    wrong = [o for o in outcomes if o.verdict != "as expected"]
    categories = sorted({c.category for c in cases}, key=[c.category for c in cases].index)
    lines = ["## Bad input through the CLI (bench/robustness/bad_inputs.py, bad_paths.py, "
             "bad_more.py)", "",
             f"Each kind of bad or extreme input below was put through `python -m core "
             f"render scene.json -o out.png` (or, where its table says so, `distributed` in "
             f"tiles or frames, or `core.save_bundle`) in a process of its own by "
             f"`bench/robustness/robustness.py --only bad-input`: {len(cases)} kinds in "
             f"{len(categories)} categories. Result: {counts['TRACEBACK']} tracebacks, "
             f"{counts['SILENT WRONG IMAGE']} silent wrong images, {counts['HANG']} hangs "
             f"(no answer in 120 s), {counts['DATA LOSS']} with a file that had to stay "
             f"unchanged changed, {len(wrong)} outcomes other than the one expected. "
             f"*Expected* is `error` (exit status 2 and an `error:` line, no image), `warning` "
             f"(an image, exit 0 and a `warning:` line) or `ok` (an image, exit 0); the "
             f"message is the first such line, as printed.", ""]
    for category in categories:
        lines += [f"### {category}", "", "| input | command | expected | exit | message | "
                  "verdict |", "|---|---|---|---|---|---|"]
        for o in outcomes:
            if o.case.category == category:
                text = o.message.replace("|", "\\|").replace("\n", " ")
                text = text if len(text) <= 170 else text[:167] + "…"
                lines.append(f"| {o.case.label} | {o.case.command} | {o.case.expect} | "
                             f"{o.code} | `{text}` | {o.verdict} |")
        lines.append("")
    return lines


def memory_section() -> list[str]:
    from bench.robustness.memory import CONFIGS, measure_in_child
    import os
    rows = []
    for backend in ("numba", "numpy"):
        for config in CONFIGS:
            rows.append(measure_in_child(config, backend))
            print(json.dumps(rows[-1]), flush=True)
    lines = ["## Peak memory against the render budget (bench/robustness/memory.py)", "",
             f"three_spheres.json (depth 8, samples 1) in a fresh process per row, peak RSS "
             f"from getrusage, beside core/integrator/budget.py's estimate before the render "
             f"({os.cpu_count()} cores here; `bench/robustness/robustness.py --only memory`).", "",
             "| back end | pixels | chunk size (used) | threads asked (used) | area light "
             "samples | memory limit | estimate MiB | peak RSS MiB | seconds |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        asked = r.get("chunk_size", 65536)
        chunk = f"{asked:,}" + (f" ({r['chunk_size_used']:,})" if r["chunk_size_used"] != asked
                                else "")
        limit = f"{r['memory_limit'] / 2**20:.0f} MiB" if r.get("memory_limit") else "default"
        area = r.get("area_samples", 16) if r.get("area_light") else "—"
        lines.append(f"| {r['backend']} | {r['width']}×{r['height']} | {chunk} | "
                     f"{r.get('threads', 1)} ({r['threads_used']}) | {area} | {limit} | "
                     f"{r['estimate_mib']:.0f} | {r['peak_mib']:.0f} | {r['seconds']:.1f} |")
    over = [r for r in rows if r["peak_mib"] > r["estimate_mib"]]
    lines += ["", f"The estimate is at or above the measured peak in "
              f"{len(rows) - len(over)} of {len(rows)} rows (it counts ~50 bytes a pixel for "
              f"the PNG encoder, which core.render alone does not use)."]
    for r in rows:
        if r.get("memory_limit"):
            lines.append(f"{r['backend']}: with a limit of {r['memory_limit'] / 2**20:.0f} MiB "
                         f"the chunk size went from {r.get('chunk_size', 65536):,} to "
                         f"{r['chunk_size_used']:,} rays, with a warning, and the peak was "
                         f"{r['peak_mib']:.0f} MiB.")
        if r.get("threads", 1) >= 1000:
            lines.append(f"{r['backend']}: `threads=1000` at {r['width']}×{r['height']} ran "
                         f"{r['threads_used']} threads (the cores) and peaked at "
                         f"{r['peak_mib']:.0f} MiB.")
    return lines


def offsets_section() -> list[str]:
    from PIL import Image, ImageDraw
    rows, tiles = [], []
    for label, scale, offset in CASES:
        scene = still_life(scale, offset)
        robust, t_robust = render_with(scene, 0.0)
        fixed, t_fixed = render_with(scene, EPSILON)
        diff = np.abs(robust.image[..., :3] - fixed.image[..., :3]).max(axis=2)
        changed = float(np.mean(diff > 1 / 255))
        rows.append((label, t_robust, t_fixed, changed))
        tiles.append([to_png_bytes(robust.image), to_png_bytes(fixed.image)])
        print(f"{label}: robust {t_robust:.2f} s, epsilon {t_fixed:.2f} s, "
              f"{100 * changed:.1f} % of pixels differ", flush=True)
    sheet = Image.new("RGB", (2 * WIDTH, len(CASES) * (HEIGHT + 18)), "white")
    draw = ImageDraw.Draw(sheet)
    for r, (pair, (label, *_)) in enumerate(zip(tiles, rows)):
        y = r * (HEIGHT + 18)
        for c, (pixels, name) in enumerate(zip(pair, ("Waechter & Binder", f"epsilon {EPSILON:g}"))):
            sheet.paste(Image.fromarray(pixels[..., :3]), (c * WIDTH, y + 18))
            draw.text((c * WIDTH + 4, y + 3), f"{label}: {name}", fill="black")
    out = ROOT / "docs" / "images" / "robustness-offsets.png"
    sheet.save(out)
    lines = ["## Robust offsets against a fixed epsilon (bench/robustness/robustness.py)", "",
             f"The same still life (a mesh sphere, a box standing 0.5 % of its size above "
             f"the floor, sun light; {WIDTH}×{HEIGHT}, 4 samples, 2 threads) rendered with "
             f"Wächter & Binder's offsets (left) and with a fixed epsilon of {EPSILON:g} "
             f"scene units (right), at unit scale, moved 1e4 from the origin, and shrunk "
             f"to a thousandth.", "",
             "![offsets against epsilon](images/robustness-offsets.png)", "",
             "| case | robust s | epsilon s | pixels that differ by > 1/255 |",
             "|---|---|---|---|"]
    for label, t_robust, t_fixed, changed in rows:
        lines.append(f"| {label} | {t_robust:.2f} | {t_fixed:.2f} | {100 * changed:.1f} % |")
    lines += ["", "Medians of three runs in one process. The epsilon that looks right at unit "
              "scale leaves acne (self-shadowed speckles) far from the origin, where float32 "
              "spacing exceeds it, and at a thousandth of the size it is as large as the "
              "gap under the box, so shadow rays start past the occluders: the contact "
              "shadows go and light leaks. The robust offset costs about the same time "
              "(a few integer operations per spawned ray)."]
    print(f"wrote {out.relative_to(ROOT)}")
    return lines


SECTIONS = {"offsets": offsets_section, "bad-input": bad_input_section,
            "memory": memory_section}


def main() -> None:
    import argparse
    parser = argparse.ArgumentParser()
    parser.add_argument("--only", default=",".join(SECTIONS),
                        help=f"comma-separated sections: {', '.join(SECTIONS)}")
    chosen = parser.parse_args().only.split(",")
    doc = ROOT / "docs" / "robustness.md"
    update_section(doc, "cases", case_table(), title="# Robustness")
    for name in chosen:
        update_section(doc, name, SECTIONS[name](), title="# Robustness")
    print(f"wrote docs/robustness.md ({', '.join(chosen)})")


if __name__ == "__main__":
    main()
