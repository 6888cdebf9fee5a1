"""The accuracy study's headline alone, at 640x360: time to each error, Whitted against Cycles
and LuxCore.

The demo scene built in Blender with materials both renderers model alike (as
bench/accuracy/demo_cycles.py builds it for the full study), a high-sample Whitted reference,
Whitted's sample counts, adaptive settings and presets, and Cycles in the Whitted domain at
1 to 512 samples, timed in one Blender process and interleaved (bench/accuracy/demo_cycles.py,
`headline_demo`). From the two error-against-time curves: for each error level the time each
renderer needs, their ratio, and the verdict against the target of issue 12 (Whitted in at
most a third of Cycles' time at every error down to RMSE 0.01). LuxCore (pyluxcore) renders
the same export in the Whitted domain, each render a whole process of its own, after its
image has been checked against Cycles' (bench/accuracy/headline_luxcore.py); with it, the
verdict against issue 21's target (a third of both peers' time down to RMSE 0.0025). Writes its own section of
docs/accuracy.md (bench/common/sections.py), docs/images/accuracy-demo-640.png and
docs/accuracy-demo-640.json; the per-knob sweeps of the bundled scenes are not redone.

    .venv/bin/python bench/accuracy/study.py --headline          # 10-14 min on 2 cores, at most 15
    .venv/bin/python bench/accuracy/study.py --headline --quick  # 160x90, a minute, under out/
    .venv/bin/python bench/accuracy/headline.py --report-only [--quick]   # re-report the last
"""
from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
from dataclasses import dataclass
from datetime import date, datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.accuracy.demo_process import demo_in_subprocess  # noqa: E402
from bench.accuracy.headline_peers import lux_floor, luxcore_paragraph  # noqa: E402
from bench.accuracy.report import save_figure, time_to_reach  # noqa: E402
from bench.common.metrics import pareto_front  # noqa: E402
from bench.common.sections import update_section  # noqa: E402

SECTION = "accuracy-demo-640"
PLOT = "accuracy-demo-640.png"
ANCHOR = "## Whitted against Cycles"      # the section goes above the 160x90 headline
TARGET_RATIO = 3.0
TARGET_RMSE = 0.01
# Cycles at its most samples must come this close to Whitted's reference, or the two do
# not compute the same light and the time ratios measure the disagreement (issue 25).
AGREEMENT_RMSE = 0.005


@dataclass(frozen=True)
class Headline:
    """How big the headline run is."""
    size: tuple
    reference_samples: int
    samples: tuple
    thresholds: tuple
    max_samples: int
    presets: tuple
    cycles_samples: tuple
    runs: int = 2                 # each setting timed this often (once if over long_run_s)...
    long_run_s: float = 4.0       # ...and the median taken
    levels: tuple = (0.05, 0.02, 0.01, 0.005)
    adaptive_cost: int = 24       # samples an adaptive run costs about (interleaving, budget)
    budget_s: float = 1080.0      # a setting that would end the Blender process past this is
                                  # skipped (estimated from the slowest seconds per sample yet)
    luxcore_samples: tuple = ()   # LuxCore's samples per pixel (headline_luxcore.py)
    luxcore_check_size: tuple = (160, 90)   # LuxCore against Cycles before any timing, at
    luxcore_check_spp: int = 512            # this size, these samples (LuxCore's over two
    luxcore_check_cycles: int = 512         # seeds), and no further apart than this RMSE
    luxcore_check_rmse: float = 0.015


# 256 reference samples and Cycles up to 512: what fits 18 minutes on the shared 2-core
# machine at a load average of 3-7 (Cycles at 1024 samples alone would take 8-10 minutes).
# LuxCore up to 256 samples per pixel (0.3-0.6 s a sample at 640x360 on 2 threads, by the
# load): with its check, the whole run stays under 15 minutes (budget_s bounds it).
HEADLINE = Headline((640, 360), 256, (1, 2, 4, 8, 16, 32, 64), (0.1,), 64,
                    ("draft", "preview", "final"), (1, 2, 4, 8, 16, 32, 64, 128, 256, 512),
                    runs=3, levels=(0.05, 0.02, 0.01, 0.005, 0.0025), budget_s=840.0,
                    luxcore_samples=(1, 2, 4, 8, 16, 32, 64, 128, 256))
# Quick: Cycles up to 1024 samples, so that the agreement check means something at 160x90.
QUICK_HEADLINE = Headline((160, 90), 64, (1, 4, 8), (), 16, ("draft",), (1, 16, 1024), runs=1,
                          luxcore_samples=(1, 16), luxcore_check_spp=128,
                          luxcore_check_cycles=128, luxcore_check_rmse=0.02)
# Issue 21's target: Whitted in at most a third of both peers' time at every error from
# RMSE 0.05 down to this.
PEERS_TARGET_RMSE = 0.0025
PEERS = (("cycles", "Cycles"), ("luxcore", "LuxCore"))


def interleave(whitted: list[tuple], cycles: list[tuple],
               luxcore: list[tuple] = ()) -> list[tuple]:
    """The job lists, each cheapest first, merged so that each job runs when the same share
    of its own list's (estimated) cost has gone by: ('whitted' | 'cycles' | 'luxcore', job)
    pairs. A job is (knob, label, cost, what)."""
    def placed(kind, jobs):
        jobs = sorted(jobs, key=lambda j: j[2])
        total = sum(j[2] for j in jobs) or 1
        out, done = [], 0.0
        for job in jobs:
            out.append(((done + job[2] / 2) / total, kind, job))
            done += job[2]
        return out
    merged = sorted(placed("whitted", whitted) + placed("cycles", cycles)
                    + placed("luxcore", list(luxcore)),
                    key=lambda p: (p[0], p[1]))
    return [(kind, job) for _, kind, job in merged]


def front(rows: list[dict]) -> list[dict]:
    """The rows no other row beats on both time and error, fastest first."""
    return [rows[i] for i in pareto_front([(r["seconds"], r["rmse"]) for r in rows])]


def time_to_error(rows: list[dict], target: float) -> float | None:
    """Seconds to reach RMSE `target` along the Pareto front of `rows` (log-log between the
    two front points around it; the fastest point if it is already below; None if none
    reaches it). The same rule for both renderers."""
    return time_to_reach(front(rows), target)


def levels_of(result: dict, spec: Headline) -> list[tuple[str, float]]:
    """The table's error levels, and the lowest error both renderers reach."""
    lowest = max(min(r["rmse"] for r in result["rows"]), min(r["rmse"] for r in result["cycles"]))
    levels = [(f"{v:g}", v) for v in spec.levels]
    if all(abs(lowest - v) > 1e-9 for _, v in levels):
        levels.append((f"{lowest:.5f} (lowest both reach)", lowest))
    return sorted(levels, key=lambda lv: -lv[1])


def comparison(result: dict, spec: Headline) -> list[dict]:
    """Per level: each renderer's time to it, and each peer's over Whitted's (LuxCore's
    only where it was timed: `lux_s` None and `lux_ratio` None otherwise)."""
    rows = []
    for label, level in levels_of(result, spec):
        w = time_to_error(result["rows"], level)
        c = time_to_error(result["cycles"], level)
        x = time_to_error(result["luxcore"], level) if result.get("luxcore") else None
        rows.append({"level": label, "rmse": level, "whitted_s": w, "cycles_s": c,
                     "ratio": c / w if w and c else None, "lux_s": x,
                     "lux_ratio": x / w if w and x else None})
    return rows


def ratio_curve(result: dict, top: float = 0.05, bottom: float = TARGET_RMSE,
                n: int = 41, peer: str = "cycles") -> list[tuple[float, float]]:
    """(RMSE, the peer's time / Whitted time) on a log grid from `top` down to `bottom`,
    where both reach the error."""
    out = []
    for i in range(n):
        level = math.exp(math.log(top) + i / (n - 1) * (math.log(bottom) - math.log(top)))
        w = time_to_error(result["rows"], level)
        c = time_to_error(result.get(peer) or [], level) if result.get(peer) else None
        if w and c:
            out.append((level, c / w))
    return out


def verdict(result: dict, peer: str = "cycles", bottom: float = TARGET_RMSE) -> dict:
    """Against issue 12's target (and issue 21's with `bottom` 0.0025): at every error
    from RMSE 0.05 down to `bottom`, the peer takes at least 3x Whitted's time."""
    curve = ratio_curve(result, bottom=bottom, peer=peer)
    if not curve:
        return {"met": False, "min_ratio": None, "at": None}
    level, ratio = min(curve, key=lambda p: p[1])
    short, spans = [e for e, r in curve if r < TARGET_RATIO], []
    for e, r in curve:                  # the stretches of the grid under 3x, coarse first
        if r < TARGET_RATIO:
            if spans and spans[-1][2]:
                spans[-1][1] = e
            else:
                spans.append([e, e, True])
        elif spans:
            spans[-1][2] = False
    return {"met": ratio >= TARGET_RATIO and len(curve) == 41, "min_ratio": ratio, "at": level,
            "max_ratio": max(r for _, r in curve), "bottom": min(e for e, _ in curve),
            "short_from": max(short) if short else None,
            "short_to": min(short) if short else None,
            "short_spans": [(a, b) for a, b, _ in spans]}


def agreement(result: dict) -> dict:
    """How far Cycles at its most samples stays from Whitted's reference (RMSE)."""
    most = max(result["cycles"], key=lambda r: int(r["setting"]))
    return {"cycles_samples": int(most["setting"]), "rmse": most["rmse"],
            "agree": most["rmse"] <= AGREEMENT_RMSE}


def peers_verdict(result: dict) -> dict:
    """Issue 21's target: at least 3x less time than Cycles and than LuxCore at every error
    from RMSE 0.05 down to 0.0025 (not met where a peer was not timed)."""
    each = {peer: verdict(result, peer, PEERS_TARGET_RMSE) for peer, _ in PEERS}
    return {"met": all(v["met"] for v in each.values()), **each}


def plot(result: dict, spec: Headline, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8), dpi=100,
                                 gridspec_kw={"width_ratios": [1.35, 1]})
    w, c = result["rows"], result["cycles"]
    samples = [r for r in w if r["knob"] == "samples"]
    ax.plot([r["seconds"] for r in samples], [r["rmse"] for r in samples], "o-",
            color="tab:blue", ms=5, lw=1, label="Whitted, samples")
    for r in samples:
        ax.annotate(r["setting"], (r["seconds"], r["rmse"]), textcoords="offset points",
                    xytext=(-4, -12), fontsize=7, color="tab:blue")
    for knob, marker, colour in (("adaptive", "s", "tab:green"), ("preset", "*", "tab:red")):
        pts = [r for r in w if r["knob"] == knob]
        if pts:
            ax.scatter([r["seconds"] for r in pts], [r["rmse"] for r in pts], marker=marker,
                       color=colour, s=70 if knob == "preset" else 30, zorder=3,
                       label=f"Whitted, {knob}")
    for r in (r for r in w if r["knob"] == "preset"):
        ax.annotate(r["setting"], (r["seconds"], r["rmse"]), textcoords="offset points",
                    xytext=(6, 4), fontsize=8, color="tab:red")
    wf = front(w)
    ax.plot([r["seconds"] for r in wf], [r["rmse"] for r in wf], color="tab:cyan", lw=5,
            alpha=0.3, zorder=1, label="Whitted Pareto front")
    ax.plot([r["seconds"] for r in c], [r["rmse"] for r in c], "P-", color="black", ms=6,
            lw=1, label="Cycles (Whitted domain), samples")
    for r in c:
        ax.annotate(r["setting"], (r["seconds"], r["rmse"]), textcoords="offset points",
                    xytext=(5, 2), fontsize=7, color="black")
    lux = sorted(result.get("luxcore") or [], key=lambda r: int(r["setting"]))
    if lux:
        ax.plot([r["seconds"] for r in lux], [r["rmse"] for r in lux], "D-",
                color="tab:purple", ms=4, lw=1,
                label="LuxCore (Whitted domain), spp, whole process")
        for r in lux:
            ax.annotate(r["setting"], (r["seconds"], r["rmse"]), textcoords="offset points",
                        xytext=(5, -9), fontsize=7, color="tab:purple")
    for level in spec.levels:
        ax.axhline(level, color="gray", lw=0.6, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time, s (2 threads)")
    ax.set_ylabel(f"RMSE against Whitted at {result['reference']['samples']} samples (sRGB)")
    ax.set_title(f"demo (Blender), {result['size'][0]}x{result['size'][1]}: error against time")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="upper right")

    curve = ratio_curve(result, top=max(spec.levels), bottom=min(spec.levels) / 2, n=80)
    if curve:
        bx.plot([e for e, _ in curve], [r for _, r in curve], color="tab:blue", lw=1.5,
                label="Cycles time / Whitted time")
    lcurve = ratio_curve(result, top=max(spec.levels), bottom=min(spec.levels) / 2, n=80,
                         peer="luxcore")
    if lcurve:
        bx.plot([e for e, _ in lcurve], [r for _, r in lcurve], color="tab:purple", lw=1.5,
                label="LuxCore time / Whitted time")
    table = comparison(result, spec)
    for key, colour in (("ratio", "tab:blue"), ("lux_ratio", "tab:purple")):
        pts = [(t["rmse"], t[key]) for t in table if t[key]]
        bx.scatter([e for e, _ in pts], [r for _, r in pts], color=colour, zorder=3)
        for e, r in pts:
            bx.annotate(f"{r:.2g}x", (e, r), textcoords="offset points", xytext=(4, 6),
                        fontsize=8, color=colour)
    bx.axhline(TARGET_RATIO, color="tab:red", ls="--", lw=1, label="target: 3x")
    bx.axhline(1.0, color="gray", lw=0.8)
    bx.axvspan(TARGET_RMSE, max(spec.levels), color="tab:red", alpha=0.06,
               label="target range (RMSE 0.05 to 0.01)")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.invert_xaxis()
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator
    # 0.003 would print over a level of 0.0025
    extra = (0.002, 0.03) if any(abs(v - 0.0025) < 1e-9 for v in spec.levels) else (
        0.002, 0.003, 0.03)
    ticks = sorted({*spec.levels, *extra})
    bx.xaxis.set_major_locator(FixedLocator(ticks))
    bx.xaxis.set_minor_locator(NullLocator())
    bx.set_xticklabels([f"{t:g}" for t in ticks])
    lo, hi = bx.get_ylim()
    yt = [t for t in (0.25, 0.5, 1, 2, 3, 5, 10, 20, 50) if lo <= t <= hi] or [1, 3]
    bx.yaxis.set_major_locator(FixedLocator(yt))
    bx.yaxis.set_minor_formatter(NullFormatter())
    bx.set_yticklabels([f"{t:g}x" for t in yt])
    bx.set_xlabel("RMSE reached (lower: cleaner)")
    bx.set_ylabel("peer's time / Whitted time")
    bx.set_title("how much sooner Whitted gets there")
    bx.grid(True, which="both", alpha=0.25)
    bx.legend(fontsize=8, loc="best")
    save_figure(fig, path)


def fmt(v: float | None, spec: str = ".2f") -> str:
    return "—" if v is None else format(v, spec)


def section(result: dict, spec: Headline, command: str, load: dict, elapsed: float) -> list[str]:
    table, v = comparison(result, spec), verdict(result)
    w, c = result["rows"], result["cycles"]
    width, height = result["size"]
    prep = result.get("prepare") or {}
    x = result.get("luxcore") or []
    loads = [r["load"] for r in w + c + x]
    lines = [f"## Headline: Whitted against Cycles and LuxCore at {width}x{height}", "",
             f"![error against time at {width}x{height}](images/{PLOT})", "",
             f"Measured by `{command}` on {date.today().isoformat()} on this project's "
             f"2-core machine (shared: load average {load['before']:.1f} before the run, "
             f"{load['mean']:.1f} on average while it rendered, {load['after']:.1f} after), "
             f"{result['threads']} threads for every renderer, Blender {result['blender']}; "
             f"the run took {elapsed / 60:.1f} minutes. Only this headline: the per-knob sweeps "
             "of the bundled scenes below are not redone by it.", "",
             f"The agreeing demo scene (as in the 160x90 section below) at {width}x{height}. "
             f"The reference is Whitted at {result['reference']['samples']} samples (depth 16, "
             f"cutoff 1e-4; {result['reference']['seconds']:.0f} s); Whitted renders the "
             "add-on's export (made once, untimed: docs/performance.md measures the add-on's "
             "overhead over `core.render`) through `core.render` on its "
             f"{prep.get('backend', '?')} back end, after `core.integrator.render.prepare_backend()` has compiled or loaded its kernels "
             f"({fmt(prep.get('kernel_seconds'), '.1f')} s, not in any figure), at "
             f"{', '.join(r['setting'] for r in w if r['knob'] == 'samples')} samples, "
             "adaptive anti-aliasing "
             + (", ".join(r["setting"] for r in w if r["knob"] == "adaptive") or "none")
             + " and the presets; Cycles runs in the Whitted domain (tests/support/"
             f"cycles_domain.py) at {', '.join(r['setting'] for r in c)} samples, "
             "timed around `bpy.ops.render.render` (sync, BVH and writing the EXR included), "
             "after one untimed render. Both run in one process, interleaved so that each "
             "renderer's cheap settings run beside the other's cheap ones and the dear beside "
             f"the dear; each setting is timed "
             + (f"{spec.runs} times (once if over {spec.long_run_s:g} s) and the median taken."
                if spec.runs > 1 else "once.") + " The time to an error is read off "
             "each renderer's Pareto front, log-log between the two points around it (the "
             "same rule for both). Whitted's error is its anti-aliasing alone; Cycles' is its "
             "noise plus what the two models still disagree on, which its most samples show. "
             f"The run is bounded: a setting that would end the Blender process past "
             f"{result['budget_s'] / 60:.0f} minutes (estimated from the seconds per sample of "
             "the renderer's dearest run so far) is skipped"
             + (": " + ", ".join(f"{'Cycles' if k['renderer'] == 'cycles' else 'Whitted'} "
                                 f"{k['knob']} {k['setting']} (about {k['estimate_s']:.0f} s)"
                                 for k in result["skipped"]) + " were."
                if result.get("skipped") else "; none was."),
             "", *luxcore_paragraph(result, spec),
             "", f"The load average moved between {min(loads):.1f} and {max(loads):.1f} while "
             "the timed renders ran (each row below gives the load it ran at); on this shared "
             "machine that alone moves a render's time by up to 2x, so single rows can be out "
             "of order (a setting with more samples timed faster than one with fewer).",
             "", "| RMSE | Whitted s | Cycles s | Cycles / Whitted | LuxCore s "
             "| LuxCore / Whitted |", "|---|---|---|---|---|---|"]
    most_x = max(x, key=lambda r: int(r["setting"])) if x else None
    for t in table:
        most_w = max((r for r in w if r["knob"] == "samples"), key=lambda r: int(r["setting"]))
        lux = (fmt(t["lux_s"]) if t["lux_s"] else
               f"not reached at {most_x['setting']} spp" if most_x else "not timed")
        lines.append(f"| {t['level']} | "
                     + (fmt(t["whitted_s"]) if t["whitted_s"] else
                        f"not reached at {most_w['setting']} samples") + " | "
                     + (fmt(t["cycles_s"]) if t["cycles_s"] else
                        f"not reached at {c[-1]['setting']} samples")
                     + f" | {fmt(t['ratio'], '.2f') + 'x' if t['ratio'] else '—'} | {lux} | "
                     + f"{fmt(t['lux_ratio'], '.2f') + 'x' if t['lux_ratio'] else '—'} |")
    lines.append("")
    if v["min_ratio"] is None:
        lines.append("**Target (≥ 3x less time than Cycles at every error down to RMSE 0.01): "
                     "not measurable** — the two curves do not overlap there.")
    else:
        lines.append(f"**Target (≥ 3x less time than Cycles at every error down to RMSE "
                     f"0.01): {'met' if v['met'] else 'not met'}.** Between RMSE 0.05 and "
                     f"{v['bottom']:.3g}{'' if v['bottom'] <= TARGET_RMSE * 1.001 else ' (the lowest error both reach)'} "
                     f"Cycles takes {v['min_ratio']:.2f}x to {v['max_ratio']:.2f}x Whitted's "
                     f"time, least at RMSE {v['at']:.3f}"
                     + ("; under 3x " + " and ".join(
                         f"at RMSE {a:.3f}" if abs(a - b) < 1e-12 else
                         f"from RMSE {a:.3f} to {b:.3f}" for a, b in v["short_spans"])
                        + " (on a log grid of 41 errors)." if v["short_spans"] else "."))
    lines += ["", peers_verdict_line(result)]
    lines += ["", "| renderer | setting | time s | runs | RMSE | max abs | PSNR dB "
              "| pixels off > 1/255 | load | Pareto |", "|---|---|---|---|---|---|---|---|---|---|"]
    wf, cf, xf = ({id(r) for r in front(w)}, {id(r) for r in front(c)},
                  {id(r) for r in front(x)} if x else set())
    for name, rows, f in (("Whitted", w, wf), ("Cycles", c, cf), ("LuxCore", x, xf)):
        for r in sorted(rows, key=lambda r: r["seconds"]):
            lines.append(f"| {name} | {r['knob']} {r['setting']} | {r['seconds']:.2f} | "
                         f"{r['runs']} | {r['rmse']:.4f} | {r['max_abs']:.3f} | "
                         f"{r['psnr']:.1f} | {100 * r['off_share']:.1f} % | {r['load']:.1f} | "
                         f"{'yes' if id(r) in f else ''} |")
    return lines


def peers_verdict_line(result: dict) -> str:
    pv = peers_verdict(result)
    parts = []
    for peer, name in PEERS:
        v = pv[peer]
        if v["min_ratio"] is None:
            parts.append(f"{name}: not measurable (no overlap)")
        else:
            parts.append(f"{name} takes {v['min_ratio']:.2f}x to {v['max_ratio']:.2f}x "
                         f"Whitted's time between RMSE 0.05 and {v['bottom']:.3g}, least at "
                         f"{v['at']:.3f}" + ("" if v["bottom"] <= PEERS_TARGET_RMSE * 1.001
                                             else f" (the grid stops where {name} or Whitted "
                                                  "stops reaching)"))
    return (f"**Issue 21's target (≥ 3x less time than both Cycles and LuxCore at every RMSE "
            f"from 0.05 down to {PEERS_TARGET_RMSE}): {'met' if pv['met'] else 'not met'}.** "
            + "; ".join(parts) + ".")


def place_section(path: Path, lines: list[str]) -> None:
    """Write the section; the first time, put it above the 160x90 headline."""
    begin, end = f"<!-- begin {SECTION} -->", f"<!-- end {SECTION} -->"
    text = path.read_text() if path.exists() else "# What accuracy costs in time\n"
    if begin not in text and ANCHOR in text:
        path.write_text(text.replace(ANCHOR, f"{begin}\n{end}\n\n{ANCHOR}", 1))
    update_section(path, SECTION, lines, title="# What accuracy costs in time")


def run(quick: bool) -> dict:
    before = os.getloadavg()[0]
    start = time.perf_counter()
    result = demo_in_subprocess(quick, headline=True)
    elapsed = time.perf_counter() - start
    loads = [r["load"] for r in result["rows"] + result["cycles"] + result.get("luxcore", [])]
    load = {"before": before, "mean": sum(loads) / len(loads), "after": os.getloadavg()[0]}
    finished = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M")
    raw = ROOT / "out" / f"accuracy-headline{'-quick' if quick else ''}.pickle"
    raw.parent.mkdir(parents=True, exist_ok=True)
    raw.write_bytes(pickle.dumps({"result": result, "load": load, "elapsed": elapsed,
                                  "finished": finished}))
    return report(result, quick, load, elapsed, finished)


def summary(result: dict, spec: Headline, load: dict, elapsed: float, finished: str) -> dict:
    """One run in a line of the repeats table."""
    v = verdict(result)
    return {"finished": finished, "reference_samples": result["reference"]["samples"],
            "cycles_max": max(int(r["setting"]) for r in result["cycles"]),
            "load_mean": load["mean"], "elapsed_s": elapsed, "min_ratio": v["min_ratio"],
            "ratios": {t["level"].split()[0]: t["ratio"] for t in comparison(result, spec)
                       if "lowest" not in t["level"]}}


def repeats(history: list[dict], spec: Headline) -> list[str]:
    levels = [f"{v:g}" for v in spec.levels]
    lines = ["Every run of this headline so far (the table and plot above are the last one's): "
             "Cycles' time over Whitted's at each error, and the least of it between RMSE 0.05 "
             "and 0.01.", "",
             "| run finished (UTC) | reference samples | Cycles up to | mean load | "
             + " | ".join(f"RMSE {lv}" for lv in levels) + " | least, 0.05 to 0.01 | met |",
             "|---|---|---|---|" + "---|" * len(levels) + "---|---|"]
    for h in history:
        m = h["min_ratio"]
        lines.append(f"| {h['finished']} | {h['reference_samples']} | {h['cycles_max']} | "
                     f"{h['load_mean']:.1f} | "
                     + " | ".join(fmt(h["ratios"].get(lv)) + ("x" if h["ratios"].get(lv) else "")
                                  for lv in levels)
                     + f" | {fmt(m)}x | {'yes' if m and m >= TARGET_RATIO else 'no'} |")
    return lines


def report(result: dict, quick: bool, load: dict, elapsed: float, finished: str) -> dict:
    """The plot, the section, the JSON of one run (`report_again` redoes them from out/).
    The JSON keeps a line for every run (`history`), which the section tabulates."""
    spec = QUICK_HEADLINE if quick else HEADLINE
    out = ROOT / ("out/accuracy-headline-quick" if quick else "docs")
    command = ".venv/bin/python bench/accuracy/study.py --headline" + (" --quick" if quick else "")
    path = out / "accuracy-demo-640.json"
    try:
        history = json.loads(path.read_text()).get("history", [])
    except (OSError, ValueError):
        history = []
    history = sorted([h for h in history if h["finished"] != finished]
                     + [summary(result, spec, load, elapsed, finished)],
                     key=lambda h: h["finished"])
    plot(result, spec, out / "images" / PLOT)
    place_section(out / "accuracy.md", section(result, spec, command, load, elapsed)
                  + [""] + repeats(history, spec))
    doc = {k: v for k, v in result.items() if k != "reference_image"}
    doc.update(load=load, elapsed_s=elapsed, command=command, finished=finished,
               comparison=comparison(result, spec), verdict=verdict(result), history=history,
               agreement=agreement(result), luxcore_floor=lux_floor(result, spec),
               peers_verdict=peers_verdict(result))
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1, default=float) + "\n")
    for t in doc["comparison"]:
        print(f"RMSE {t['level']}: Whitted {fmt(t['whitted_s'])} s, Cycles "
              f"{fmt(t['cycles_s'])} s, ratio {fmt(t['ratio'])}; LuxCore "
              f"{fmt(t['lux_s'])} s, ratio {fmt(t['lux_ratio'])}")
    print(f"verdict: {doc['verdict']}; headline done in {elapsed:.0f} s; wrote {out}")
    if not doc["agreement"]["agree"]:
        raise SystemExit(f"headline: Cycles at {doc['agreement']['cycles_samples']} samples "
                         f"is RMSE {doc['agreement']['rmse']:.4f} from Whitted's reference, "
                         f"more than {AGREEMENT_RMSE}: the two do not compute the same light "
                         f"(set both up alike: scenes/demo.py's build(agree=True))")
    return doc


def report_again(quick: bool) -> dict:
    """The report of the last run, from the raw results it kept under out/."""
    path = ROOT / "out" / f"accuracy-headline{'-quick' if quick else ''}.pickle"
    raw = pickle.loads(path.read_bytes())
    finished = raw.get("finished") or datetime.fromtimestamp(
        path.stat().st_mtime, timezone.utc).strftime("%Y-%m-%d %H:%M")
    return report(raw["result"], quick, raw["load"], raw["elapsed"], finished)


if __name__ == "__main__":
    (report_again if "--report-only" in sys.argv else run)("--quick" in sys.argv)
