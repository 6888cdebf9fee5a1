"""Whitted against POV-Ray 3.7 on the bundled scenes: same scene, size, depth and
comparable anti-aliasing, rendered in the same run; wall time includes scene loading.
With --luxcore, LuxCore (pyluxcore, bench/peers/luxcore.py) in the Whitted domain too, at a
fixed number of samples per pixel, timed as a whole process as POV-Ray is.
Writes its section of docs/performance.md and side-by-side pictures.

    .venv/bin/python bench/peers/peers.py            # 1920x1080 and 960x540 (needs povray)
    .venv/bin/python bench/peers/peers.py --quick    # 480x270
    .venv/bin/python bench/peers/peers.py --luxcore  # and LuxCore (needs pyluxcore)
"""
from __future__ import annotations

import argparse
import os
import re
from datetime import date
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.scene.image import write_image  # noqa: E402
from bench.common.metrics import rmse  # noqa: E402
from bench.peers import luxcore  # noqa: E402  (pyluxcore itself only in its worker process)
from bench.peers.povray import scene_file  # noqa: E402
from bench.peers.scenes import MESH_SPHERE, SCENES, load  # noqa: E402,F401
from bench.common.sections import update_section  # noqa: E402

RAY_KINDS = ("camera", "shadow", "reflection", "refraction")
POV_AA = ["+A0.3", "+AM2", "+R3"]
WHY = ("Where the 4x target is missed: the rays per pixel are about POV-Ray's (table "
       "above), so the gap is time. Since issue 21 the kernels run without Numba's reference "
       "counting, which had cost most of their time (the direct-light loop 268 against 39 ns "
       "a shading point); the in-process column is what a ray tree costs now. The rest of "
       "the process column is fixed cost: Python, NumPy and Numba starting (0.3-0.45 s), "
       "Numba's first use in a process (0.15 s of loading its typing registries, whichever "
       "kernel comes first) and the kernels a scene uses loaded from its cache, the "
       "prediction printed before the render (core/integrator/pilot.py), a pilot of a few "
       "bands traced on one thread (`--no-predict` leaves it out), and writing the PNG. For "
       "a one-sample adaptive render the pilot traces about 49k pixels with their "
       "refinement, a tenth of a 960x540 frame. Since the run before this one the process "
       "no longer waits out its Ctrl-C watcher's 0.2 s period at the end, collects no "
       "garbage while its first render loads the kernels, writes PNGs at Blender's "
       "compression and times a scene's batches only where they matter "
       "(docs/performance.md, start-up): on the analytic spheres at 960x540 the process "
       "took 0.59 s more than the render in a run of 2026-12-25 afternoon, against 1.27 s "
       "in the run before. "
       "Fresh memory is the last part: a process's first render touches its pages for the "
       "first time, and on these virtual machines that took 0.5-2 s of system time at "
       "1920x1080 (80-158k page faults); chunks of 16,384 or 8,192 samples instead of "
       "65,536 took 118k and 115k faults and no less time, and transparent huge pages "
       "(glibc.malloc.hugetlb=1) halved the faults but took more system time. POV-Ray "
       "starts in milliseconds, which is most of the three analytic spheres' gap. On the "
       "glass stack a pixel sends 32 shadow rays, most through several glass layers; each "
       "shadow ray's triangles are listed in one Embree traversal (core/kernels/crossings.py), "
       "1.17-1.48x faster in the shadow kernel than one query from the BVH's root per layer "
       "(bench/performance/shadow_kernel_ab.py). What is left there is the walk of the "
       "whole segment (about twice an occlusion query, which stops at its first hit) and "
       "about 100 ns of work per layer crossed (the facet, Fresnel, the media stack, the "
       "offset). Both renderers shared the 2 cores with other work in this run (load "
       "averages above), so each ratio is one run's.")


def whitted(name: str, w: int, h: int, threads: int) -> tuple[float, dict, np.ndarray]:
    core.integrator.render.prepare_backend()     # the kernels' compile (once per install) is not timed here
    start = time.perf_counter()
    scene, defaults = load(name, w, h)
    settings = core.RenderSettings(**{**defaults, "samples": 1, "adaptive_threshold": 0.05,
                                      "max_samples": 16, "threads": threads})
    result = core.render(scene, settings)
    return time.perf_counter() - start, result.stats, result.image


def whitted_process(name: str, w: int, h: int, threads: int, work: Path) -> float:
    """`python -m core render` of the same scene and settings, start to exit: what a user
    waits for, the kernels' loading from Numba's cache included (their compile, once per
    install, was done by `whitted()` before)."""
    scene, defaults = load(name, w, h)
    path = ROOT / "scenes" / f"{name}.json"
    if not path.exists():                   # a variant made here: saved for the CLI
        path = work / f"{name}.json"
        core.save_scene(scene, path)
    cmd = [sys.executable, "-m", "core", "render", str(path), "-o", str(work / f"{name}.png"),
           "--width", str(w), "--height", str(h), "--samples", "1", "--adaptive", "0.05",
           "--max-samples", "16", "--threads", str(threads), "--max-depth",
           str(defaults.get("max_depth", core.RenderSettings().max_depth)), "--quiet"]
    start = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, timeout=3600)
    return time.perf_counter() - start


def povray(name: str, w: int, h: int, threads: int, work: Path) -> tuple[float, float, Path, dict]:
    scene, defaults = load(name, w, h)
    pov = work / f"{name}.pov"
    pov.write_text(scene_file(scene, defaults.get("max_depth", core.RenderSettings().max_depth)))
    out = work / f"{name}-povray.png"
    cmd = ["povray", f"+I{pov}", f"+O{out}", f"+W{w}", f"+H{h}", *POV_AA, f"+WT{threads}",
           "-D", "+FN", "Display_Gamma=2.2", "File_Gamma=sRGB"]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    seconds = time.perf_counter() - start
    if done.returncode != 0 or not out.exists():
        raise RuntimeError(f"povray failed on {name}: {done.stderr[-2000:]}")
    parse = _parse_seconds(done.stderr)
    return seconds, parse, out, povray_rays(done.stderr)


def luxcore_run(name: str, w: int, h: int, threads: int,
                spp: int) -> tuple[float, dict, np.ndarray]:
    """LuxCore (bench/peers/luxcore.py's worker), start to exit as POV-Ray: Python, pyluxcore,
    the scene loaded and converted, LuxCore's parse, preprocessing and `spp` samples per
    pixel; its own timings of each part come back in the dict."""
    image, info, seconds = luxcore.render_process(name, size=(w, h), spp=spp, threads=threads,
                                                  shadows="filtered")
    return seconds, info, image


def timed_pair(name: str, w: int, h: int, work: Path) -> tuple:
    """(name, Whitted as a process, Whitted in-process, POV-Ray, its parsing) at w x h."""
    t_in, _, _ = whitted(name, w, h, 2)
    t_w = whitted_process(name, w, h, 2, work)
    t_p, parse, _, _ = povray(name, w, h, 2, work)
    print(f"{name} at {w}x{h}: Whitted {t_w:.2f} s as a process ({t_in:.2f} s in-process), "
          f"POV-Ray {t_p:.2f} s, POV-Ray/Whitted {t_p / t_w:.2f}", flush=True)
    return name, t_w, t_in, t_p, parse


def povray_rays(log: str) -> dict:
    """POV-Ray's own ray counts by kind, from its statistics. Its camera rays are the
    "Pixels" it traced (the corners of adaptive anti-aliasing's grid) plus the extra
    "Samples"; their sum and the reflected and refracted rays make up its "Rays" total."""
    def count(pattern: str) -> int:
        m = re.search(pattern, log)
        return int(m.group(1)) if m else 0
    return {"camera": count(r"Pixels:\s+(\d+)") + count(r"Samples:\s+(\d+)"),
            "shadow": count(r"Shadow Ray Tests:\s+(\d+)"),
            "reflection": count(r"Reflected Rays:\s+(\d+)"),
            "refraction": count(r"Refracted Rays:\s+(\d+)")}


def _parse_seconds(log: str) -> float:
    for line in log.splitlines():
        if line.strip().startswith("Parse Time:"):
            parts = line.split()
            hours, minutes, seconds = (int(parts[2]), int(parts[4]), int(parts[6]))
            return hours * 3600 + minutes * 60 + seconds
    return float("nan")


def side_by_side(ours: np.ndarray, theirs: Path, path: Path,
                 third: np.ndarray | None = None) -> None:
    from PIL import Image
    a = Path(tempfile.mkstemp(suffix=".png")[1])
    write_image(ours, a)
    panels = [Image.open(a).convert("RGB"), Image.open(theirs).convert("RGB")]
    if third is not None:
        write_image(np.concatenate([third, np.ones(third.shape[:2] + (1,), third.dtype)], -1), a)
        panels.append(Image.open(a).convert("RGB"))
    sheet = Image.new("RGB", (sum(p.width for p in panels), panels[0].height))
    for k, panel in enumerate(panels):
        sheet.paste(panel, (k * panels[0].width, 0))
    sheet.thumbnail((960 * len(panels), 540))
    sheet.save(path)
    a.unlink()


def luxcore_lines(rows: list, spp: int) -> list[str]:
    """The LuxCore table of the peers section (bench/peers/luxcore.py says how it is set up)."""
    lines = ["", f"LuxCore {rows[0][3].get('version', '')} (pyluxcore, PATHCPU) in the "
             f"Whitted domain, set up by `bench/peers/luxcore.py`: direct light at diffuse "
             f"surfaces, mirror and glass paths to the same depth, no diffuse interreflection, "
             f"no caustics of the lights, {spp} samples per pixel (Sobol, fixed, one-pixel "
             f"box), glass shadows one colour per crossing, timed as a whole process "
             f"(Python, pyluxcore, scene conversion, LuxCore's parse and BVH, render); its "
             f"highlights are left out (no LuxCore equivalent). RMSE is after sRGB, against "
             f"Whitted's image of this run; `bench/peers/luxcore_check.py` holds the set-up "
             f"to Whitted's converged image.", "",
             "| scene | Whitted s (process) | LuxCore s (process) | of which LuxCore "
             "rendering s | LuxCore spp | Whitted speed-up | RMSE LuxCore vs Whitted |",
             "|---|---|---|---|---|---|---|"]
    for name, t_w, t_l, info, err in rows:
        lines.append(f"| {name} | {t_w:.2f} | {t_l:.2f} | {info['seconds']['render']:.2f} | "
                     f"{info['spp']} | {t_l / t_w:.2f}× | {err:.4f} |")
    return lines


def load_text() -> str:
    """The machine's load averages: other work on these 2 cores slows both sides."""
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min) / {five:.1f} (5 min)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--luxcore", action="store_true",
                    help="time LuxCore too (bench/peers/luxcore.py; needs pyluxcore)")
    ap.add_argument("--luxcore-spp", type=int, default=16,
                    help="LuxCore's samples per pixel (16: Whitted's most per pixel)")
    ap.add_argument("--sizes", default="1920x1080,960x540",
                    help="frame sizes, the first one's pictures and rays kept (WxH,WxH)")
    args = ap.parse_args()
    if shutil.which("povray") is None:
        sys.exit("povray is not installed: apt-get install povray")
    if args.luxcore and not luxcore.available():
        sys.exit("pyluxcore is not installed: .venv/bin/python -m pip install pyluxcore")
    sizes = [(480, 270)] if args.quick else [
        tuple(int(v) for v in size.split("x")) for size in args.sizes.split(",")]
    w, h = sizes[0]
    rows, lux_rows, other_sizes = [], [], {}
    load_before = load_text()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for size in sizes[1:]:
            other_sizes[size] = [timed_pair(name, *size, work) for name in SCENES]
        for name in SCENES:
            t_in, stats, image = whitted(name, w, h, 2)
            t_w = whitted_process(name, w, h, 2, work)
            t_p, parse, png, pov_rays = povray(name, w, h, 2, work)
            rows.append((name, t_w, t_in, t_p, parse, stats, pov_rays))
            print(f"{name}: Whitted {t_w:.2f} s as a process ({t_in:.2f} s in-process), "
                  f"POV-Ray {t_p:.2f} s (parse {parse:.0f} s), POV-Ray/Whitted "
                  f"{t_p / t_w:.2f}", flush=True)
            lux_image = None
            if args.luxcore:
                t_l, info, lux_image = luxcore_run(name, w, h, 2, args.luxcore_spp)
                err = rmse(lux_image, image[..., :3])
                lux_rows.append((name, t_w, t_l, info, err))
                print(f"{name}: LuxCore {t_l:.2f} s as a process (render "
                      f"{info['seconds']['render']:.2f} s, {info['spp']} spp), LuxCore/Whitted "
                      f"{t_l / t_w:.2f}, RMSE against Whitted's image {err:.4f}", flush=True)
            pictures = ROOT / ("out" if args.quick else "docs/images")
            pictures.mkdir(parents=True, exist_ok=True)
            side_by_side(image, png, pictures / f"peers-{name}.png", lux_image)
    if args.quick:
        return
    lines = ["## Against POV-Ray 3.7 (bench/peers/peers.py)", "",
             f"`.venv/bin/python bench/peers/peers.py` on {date.today().isoformat()} on this "
             f"project's 2-core machine: {' and '.join(f'{a}×{b}' for a, b in sizes)}, 2 "
             f"threads, one run (the smaller size first). Both renderers are "
             f"timed as whole processes, start to exit, as a user waits for them: POV-Ray "
             f"{' '.join(POV_AA)} (adaptive anti-aliasing, threshold 0.3, up to 3 levels); "
             f"Whitted `python -m core render` adaptive 1 → 16 samples at threshold 0.05, "
             f"glass shadows filtered (its default), its kernels loaded from Numba's cache "
             f"(their compile, a one-off per install, is in the throughput section). The "
             f"in-process column is `core.render` alone, with scene loading. Same scene file "
             f"exported by `bench/peers/povray.py`, same depth. Machine: {load_before} "
             f"before, {load_text()} after (other work on these 2 cores slows both "
             f"renderers).", "",
             "| scene | size | Whitted s (process) | Whitted s (in-process) | POV-Ray s | of "
             "which POV-Ray parsing s | Whitted speed-up | target ≥ 4× (issue 21) |",
             "|---|---|---|---|---|---|---|---|"]
    for size, table in [((w, h), [r[:5] for r in rows]), *other_sizes.items()]:
        for name, t_w, t_in, t_p, parse in table:
            ratio = t_p / t_w
            lines.append(f"| {name} | {size[0]}×{size[1]} | {t_w:.2f} | {t_in:.2f} | "
                         f"{t_p:.2f} | {parse:.0f} | {ratio:.2f}× | "
                         f"{'met' if ratio >= 4 else f'not met ({4 / ratio:.1f}× short)'} |")
    lines += ["", "Mean rays per pixel by kind (POV-Ray's from its statistics: camera = the "
              "pixels and anti-aliasing samples it traced, shadow = shadow ray tests):", "",
              "| scene | renderer | " + " | ".join(RAY_KINDS) + " |",
              "|---|---|" + "---|" * len(RAY_KINDS)]
    for name, _, _, _, _, stats, pov_rays in rows:
        for who, rays in (("Whitted", stats["rays"]), ("POV-Ray", pov_rays)):
            lines.append(f"| {name} | {who} | "
                         + " | ".join(f"{rays[k] / (w * h):.2f}" for k in RAY_KINDS) + " |")
    if lux_rows:
        lines += luxcore_lines(lux_rows, args.luxcore_spp)
    lines += ["", ("Left to right: Whitted, POV-Ray, LuxCore:" if lux_rows
                   else "Left Whitted, right POV-Ray:"), ""]
    lines += [f"![{name}](images/peers-{name}.png)" for name in SCENES]
    lines += ["", "Where the pictures differ by model: both let shadow rays through glass, "
              "tinted and unbent (Whitted's Filtered glass shadows, POV-Ray's filtering "
              "objects); POV-Ray shades highlights on the inside faces of glass too; its highlight "
              "is Blinn's without Whitted's energy normalisation (matched at the peak); its "
              "spot falloff ramps between `radius` and `falloff` rather than Cycles' "
              "smoothstep.", "", WHY]
    update_section(ROOT / "docs" / "performance.md", "peers", lines)
    print("wrote docs/performance.md (section: peers)")


if __name__ == "__main__":
    main()
