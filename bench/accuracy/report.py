"""docs/accuracy.md, docs/accuracy.json and the error-against-time plots of the accuracy
study (bench/accuracy/study.py)."""
from __future__ import annotations

import json
import math
from datetime import date
from pathlib import Path


KNOB_STYLE = {"samples": ("o", "tab:blue"), "adaptive": ("s", "tab:green"),
              "max_depth": ("^", "tab:orange"), "cutoff": ("v", "tab:purple"),
              "area_samples": ("D", "tab:brown"), "light_sampler": ("d", "tab:pink"),
              "fresnel": ("x", "tab:gray"), "offset": ("1", "tab:olive"),
              "glossy_samples": ("h", "tab:cyan"), "volume_steps": ("p", "teal"),
              "preset": ("*", "tab:red"), "cycles": ("P", "black")}
TABLE_HEAD = ["| knob | setting | time s | rays | RMSE | max abs | PSNR dB | pixels off > 1/255 "
              "| Pareto |", "|---|---|---|---|---|---|---|---|---|"]


def save_figure(fig, path: Path) -> None:
    """Lay out, write and close a matplotlib figure, making its folder if need be."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot(result: dict, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=100)
    rows = result["rows"]
    for knob, (marker, colour) in KNOB_STYLE.items():
        pts = [r for r in rows + result.get("cycles", []) if r["knob"] == knob]
        if not pts:
            continue
        label = "Cycles (Whitted domain)" if knob == "cycles" else knob.replace("_", " ")
        ax.scatter([r["seconds"] for r in pts], [max(r["rmse"], 1e-5) for r in pts],
                   marker=marker, color=colour, s=60 if knob == "preset" else 28, label=label,
                   zorder=3)
        if knob in ("cycles", "samples"):
            ax.plot([r["seconds"] for r in pts], [max(r["rmse"], 1e-5) for r in pts],
                    color=colour, lw=0.8, alpha=0.6)
    front = sorted((r for r in rows if r.get("pareto")), key=lambda r: r["seconds"])
    ax.step([r["seconds"] for r in front], [max(r["rmse"], 1e-5) for r in front], where="post",
            color="tab:red", lw=1.2, alpha=0.5, label="Whitted Pareto front")
    for r in rows:
        if r["knob"] == "preset":
            ax.annotate(r["setting"], (r["seconds"], r["rmse"]), textcoords="offset points",
                        xytext=(6, 4), fontsize=9, color="tab:red")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time, s (2 threads)")
    ax.set_ylabel("RMSE against the reference (sRGB)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="upper right")
    save_figure(fig, path)


def table(rows: list[dict]) -> list[str]:
    lines = list(TABLE_HEAD)
    for r in rows:
        lines.append(f"| {r['knob']} | {r['setting']} | {r['seconds']:.3f} | "
                     f"{r.get('rays', 0):,} | {r['rmse']:.4f} | {r['max_abs']:.3f} | "
                     f"{r['psnr']:.1f} | {100 * r['off_share']:.1f} % | "
                     f"{'yes' if r.get('pareto') else ''} |")
    return lines


def knob_summary(results: list[dict]) -> list[str]:
    """Per knob and scene: the span of error and of time across the knob's settings."""
    lines = ["| knob | scene | RMSE, first → last setting | time s, first → last | "
             "settings |", "|---|---|---|---|---|"]
    knobs = [k for k in KNOB_STYLE if k not in ("preset", "cycles")]
    for knob in knobs:
        for r in results:
            rows = [row for row in r["rows"] if row["knob"] == knob]
            if not rows:
                continue
            lines.append(f"| {knob} | {r['scene']} | {rows[0]['rmse']:.4f} → "
                         f"{rows[-1]['rmse']:.4f} | {rows[0]['seconds']:.2f} → "
                         f"{rows[-1]['seconds']:.2f} | "
                         f"{', '.join(row['setting'] for row in rows)} |")
    return lines


def time_to_reach(curve: list[dict], target: float) -> float | None:
    """Seconds a sample sweep needs to reach RMSE `target`, interpolated log-log between
    the two runs that bracket it; None if no run reached it."""
    pts = sorted((r["seconds"], r["rmse"]) for r in curve)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 >= target >= e1 and e0 > e1:
            f = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e1))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return pts[0][0] if pts and pts[0][1] <= target else None


def headline(demo: dict) -> tuple[list[str], list[dict]]:
    """Whitted's Pareto points on the demo against Cycles' time to the same error."""
    rows = []
    for r in sorted((r for r in demo["rows"] if r.get("pareto")), key=lambda r: r["seconds"]):
        cycles = time_to_reach(demo["cycles"], r["rmse"])
        rows.append({"setting": f"{r['knob']} {r['setting']}", "rmse": r["rmse"],
                     "whitted_s": r["seconds"], "cycles_s": cycles})
    lines = ["| Whitted setting (Pareto front) | RMSE | Whitted s | Cycles s to that RMSE "
             "| Cycles / Whitted |", "|---|---|---|---|---|"]
    for h in rows:
        c = h["cycles_s"]
        lines.append(f"| {h['setting']} | {h['rmse']:.4f} | {h['whitted_s']:.2f} | "
                     + (f"{c:.2f} | {c / h['whitted_s']:.2g}x |" if c else
                        f"not reached at {demo['cycles'][-1]['setting']} samples | — |"))
    return lines, rows


def kept_sections(path: Path) -> list[str]:
    """The marked sections (bench/common/sections.py) of an existing accuracy.md, whole."""
    import re
    text = path.read_text() if path.exists() else ""
    return [m.group(0) for m in
            re.finditer(r"<!-- begin ([\w.-]+) -->.*?<!-- end \1 -->", text, flags=re.S)]


def strip_images(results: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "reference_image"} for r in results]


def write_all(out: Path, results, demo, costs, study, quick: bool, elapsed: float) -> None:
    images = out / "images"
    for r in results:
        plot(r, images / f"accuracy-{r['scene']}.png",
             f"{r['scene']}, {r['size'][0]}x{r['size'][1]}: error against time")
    if demo:
        plot(demo, images / "accuracy-demo.png",
             f"demo (Blender), {demo['size'][0]}x{demo['size'][1]}: Whitted and Cycles")
    command = "bench/accuracy/study.py" + (" --quick" if quick else "")
    lines = ["# What accuracy costs in time", "",
             f"Measured by `.venv/bin/python {command}` on {date.today().isoformat()} on this "
             f"project's 2-core machine, 2 threads; the whole study took {elapsed / 60:.1f} "
             f"minutes. Errors are against a reference render of the same scene "
             "(samples per pixel as each table says, depth 16, cutoff 1e-4, 64 area-light "
             "samples, exact Fresnel; with no cutoff the glass stack's ray tree would double "
             "at each of the 16 levels, and a branch of weight 1e-4 adds a ten-thousandth of "
             "the radiance it brings back) and are measured after sRGB encoding, in [0, 1]: RMSE, "
             "the largest absolute error, PSNR, and the share of pixels that differ from the "
             "reference by more than one 8-bit step. Each knob is varied alone from the scene's "
             "own settings (4 samples, its depth, cutoff 1e-3, 16 area-light samples); times "
             "are medians of 3 runs (1 for runs over 2 s) and include building the scene.", ""]
    if demo:
        hl, hrows = headline(demo)
        lines += ["## Whitted against Cycles", "", "![error against time](images/accuracy-demo.png)",
                  "", f"The demo scene built in Blender with materials both renderers model "
                  f"alike (Lambert clay and checker floor, an ideal mirror, smooth glass; no world light, "
                  "which Whitted adds as unshadowed ambient, and a sun of no angular size), "
                  f"{demo['size'][0]}x{demo['size'][1]}. Whitted renders the add-on's export "
                  "through `core.render` (the add-on adds a few per cent on top, docs/performance.md); "
                  "Cycles runs in the Whitted domain (no diffuse bounces, no caustics, box "
                  "filter; tests/support/cycles_domain.py) at "
                  f"{', '.join(r['setting'] for r in demo['cycles'])} samples, timed around "
                  "`bpy.ops.render.render` (sync and BVH included). The reference is Whitted "
                  f"at {demo['reference']['samples']} samples: where the two models agree, "
                  "Cycles converges to it, and what error Cycles keeps at its most samples is "
                  "its noise plus whatever the models still disagree on.", ""] + hl + [""]
    if costs:
        studied = results + ([demo] if demo else [])
        lines += ["## Presets", "", "Draft, Preview and Final (core/integrator/presets.py, `--preset`, the "
                  "Blender Sampling panel) were chosen from the Pareto fronts below. Their time "
                  "relative to Final is the geometric mean over the core scenes of this study; "
                  "the last column names the scenes on whose front each preset lies.", "",
                  "| preset | time / Final | on the Pareto front of |", "|---|---|---|"]
        for name, cost in costs.items():
            on = [r["scene"] for r in studied for row in r["rows"]
                  if row["knob"] == "preset" and row["setting"] == name and row.get("pareto")]
            lines.append(f"| {name} | {cost:.2f} | {', '.join(on) or 'none'} |")
        lines.append("")
    lines += ["## What each knob buys", "", "Each knob alone, from its first setting to its "
              "last, on each scene (the full rows are in the scene sections below):", ""]
    lines += knob_summary(results + ([demo] if demo else [])) + [""]
    for r in results + ([demo] if demo else []):
        lines += [f"## {r['scene']} ({r['size'][0]}x{r['size'][1]})", "",
                  f"![{r['scene']}](images/accuracy-{r['scene']}.png)", "",
                  f"Reference: {r['reference']['samples']} samples, "
                  f"{r['reference']['seconds']:.1f} s.", ""] + table(r["rows"] + r.get("cycles", [])) + [""]
    lines += NOTES
    out.mkdir(parents=True, exist_ok=True)
    text = "\n".join(lines) + "\n"
    kept = kept_sections(out / "accuracy.md")
    if kept:       # sections other benchmarks own (bench/accuracy/headline.py): kept, on top
        anchor = "## Whitted against Cycles" if demo else "## Presets"
        block = "\n\n".join(kept) + "\n\n"
        text = text.replace(anchor, block + anchor, 1) if anchor in text else text + "\n" + block
    (out / "accuracy.md").write_text(text)
    doc = {"results": strip_images(results), "demo": strip_images([demo])[0] if demo else None,
           "preset_costs": costs}
    (out / "accuracy.json").write_text(json.dumps(doc, indent=1, default=float) + "\n")


NOTES = ["## Reading the tables", "",
         "- *samples* is the anti-aliasing knob, and the one that buys the most: the error of "
         "every other row is dominated by the edges that 4 samples leave.",
         "- *max depth* and *cutoff* cost little and matter only on scenes with mirrors facing "
         "each other or stacked glass; below the scene's own depth, interreflections go black.",
         "- *area samples* appears only for the scene with an area light: elsewhere the knob "
         "changes no ray (the effect plan skips it), so there is nothing to measure.",
         "- *light sampler*: where the area-light samples lie, Owen-scrambled Sobol points "
         "shared by a pixel's samples against the jittered grid of each shading point "
         "(docs/light-sampling.md), at the scene's sample counts.",
         "- *fresnel*: Schlick's approximation against the exact dielectric Fresnel terms.",
         "- *offset*: where secondary rays start, Wächter & Binder's robust float32 offset "
         "against the textbook fixed epsilon (in scene units); docs/robustness.md shows the "
         "acne and light leaks the epsilon gives at other scales.",
         "- A Pareto point is one that no other setting beats on both time and error."]
