"""Render to a target, measured (issue 25): predicted against measured time, target errors
reached, time budgets kept, and the picture's own error estimate against references.

    .venv/bin/python bench/accuracy/prediction.py           # about 10 min on 2 cores
    .venv/bin/python bench/accuracy/prediction.py --quick   # tiny frames, under out/
    .venv/bin/python bench/accuracy/prediction.py --estimate  # part 4 alone, one thread

1. Time: the prediction, then core.render of the same settings handed the pilot's BVH, as
   the CLI does, on every bundled scene and the peers' tessellated spheres, at 480x270,
   960x540 and 1920x1080 (target: within ±30 %). Seconds are the render call's
   (stats["seconds"]["total"]); the pilot's own time is reported beside.
2. Target error E in {0.05, 0.02, 0.01} at 240x135: RMSE against a 256-sample render of
   the same knobs (target: between 0.5 E and 1.3 E).
3. Time budget S: wall time of core.render (target ≤ 1.15 S) and its RMSE against the best
   any sample count of a sweep reached within S (target: within 1.3x).
4. stats["estimated_rmse"] of the sweep's renders against their measured RMSE (±30 %).
   `--estimate` reruns this part alone (the others kept from docs/prediction.json), on one
   thread: its renders are not timed.

Writes docs/prediction.json, docs/images/prediction.png and a section of docs/accuracy.md.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.accuracy.report import save_figure  # noqa: E402
from bench.common.metrics import rmse  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from bench.peers.scenes import load  # noqa: E402
from core.integrator import allocator  # noqa: E402
from core.integrator.calibration import load_calibration  # noqa: E402
from core.integrator.pilot import run_pilot  # noqa: E402
from core.integrator.predict import prediction  # noqa: E402

SCENES = ("three_spheres", "three_spheres_mesh", "glass_stack", "terrain")
TIME_SIZES = ((480, 270), (960, 540), (1920, 1080))
TARGET_SIZE = (240, 135)
TARGETS = (0.05, 0.02, 0.01)
BUDGETS = (0.5, 2.0)
SWEEP = (1, 2, 4, 8, 16, 32, 64)
REFERENCE_SAMPLES = 256
QUICK = dict(time_sizes=((96, 54), (192, 108)), target_size=(64, 36), sweep=(1, 4, 16),
             scenes=("three_spheres", "glass_stack"), reference=64, budgets=(0.5,))


def settings_of(defaults: dict, **changes) -> core.RenderSettings:
    known = set(core.RenderSettings.__dataclass_fields__)
    return replace(core.RenderSettings(**{k: v for k, v in defaults.items() if k in known}),
                   **changes)


def time_rows(scenes, sizes) -> list[dict]:
    rows = []
    for name in scenes:
        for w, h in sizes:
            scene, defaults = load(name, w, h)
            settings = settings_of(defaults)
            # As the CLI predicts and renders: the render is handed the pilot's BVH and
            # its freed memory.
            with allocator.held():
                start = time.perf_counter()
                pilot = run_pilot(scene, settings)
                predicted = prediction(scene, settings, pilot=pilot, built=True).as_dict()
                predict_seconds = time.perf_counter() - start
                measured = core.render(scene, settings, geometry=pilot.geometry
                                       ).stats["seconds"]["total"]
            del pilot
            rows.append(dict(scene=name, size=f"{w}x{h}", predicted=predicted["seconds"],
                             measured=measured, ratio=predicted["seconds"] / measured,
                             predict_seconds=predict_seconds))
            print(f"time {name} {w}x{h}: predicted {predicted['seconds']:.2f} s, measured "
                  f"{measured:.2f} s ({rows[-1]['ratio']:.2f}x)", flush=True)
    return rows


def target_rows(scenes, size, sweep, reference_samples, budgets) -> tuple[list, list, list]:
    targets, budget_rows, estimates = [], [], []
    for name in scenes:
        scene, defaults = load(name, *size)
        reference = core.render(scene, settings_of(defaults, samples=reference_samples)).image
        points = []
        for n in sweep:
            start = time.perf_counter()
            result = core.render(scene, settings_of(defaults, samples=n, seed=1))
            seconds = time.perf_counter() - start
            measured = rmse(result.image, reference)
            points.append((seconds, measured))
            estimates.append(estimate_row(name, n, result, measured))
        for target in TARGETS:
            result = core.render(scene, settings_of(defaults, target_error=target, seed=2))
            measured = rmse(result.image, reference)
            targets.append(dict(scene=name, target=target, measured=measured,
                                ratio=measured / target,
                                samples=sum(result.stats["target"]["passes"]),
                                seconds=result.stats["seconds"]["total"]))
            print(f"target {name} {target}: RMSE {measured:.4f} ({measured / target:.2f} E) "
                  f"with {targets[-1]['samples']} samples", flush=True)
        for budget in budgets:
            start = time.perf_counter()
            try:
                result = core.render(scene, settings_of(defaults, time_budget=budget, seed=3))
            except core.SettingsError as refused:      # shorter than one sample here
                print(f"budget {name} {budget} s: refused ({refused})", flush=True)
                budget_rows.append(dict(scene=name, budget=budget, refused=str(refused)))
                continue
            wall = time.perf_counter() - start
            measured = rmse(result.image, reference)
            best = min((e for s, e in points if s <= budget), default=None)
            budget_rows.append(dict(scene=name, budget=budget, wall=wall, measured=measured,
                                    best_in_budget=best,
                                    samples=sum(result.stats["target"]["passes"])))
            print(f"budget {name} {budget} s: wall {wall:.2f} s, RMSE {measured:.4f} "
                  f"(best sweep point in time {best})", flush=True)
    return targets, budget_rows, estimates


def estimate_row(name: str, n: int, result, measured: float) -> dict:
    """One render's estimate against its measured RMSE; the one-sample renders' error
    probes' camera samples (core/integrator/error_probes.py) beside."""
    return dict(scene=name, samples=n, measured=measured,
                estimated=result.stats["estimated_rmse"],
                probe_samples=result.stats["error_probes"]["samples"],
                pixels=result.stats["pixels"])


def estimate_rows(scenes, size, sweep, reference_samples) -> list[dict]:
    """Part 4 alone: the sweep's renders, on one thread, against the reference."""
    rows = []
    for name in scenes:
        scene, defaults = load(name, *size)
        reference = core.render(scene, settings_of(defaults, samples=reference_samples,
                                                   threads=1)).image
        for n in sweep:
            result = core.render(scene, settings_of(defaults, samples=n, seed=1, threads=1))
            rows.append(estimate_row(name, n, result, rmse(result.image, reference)))
            r = rows[-1]
            print(f"estimate {name} {n}: {r['estimated']} against {r['measured']:.4f}",
                  flush=True)
    return rows


def plot(result: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(13, 4.2), dpi=100)
    t = result["time"] or [dict(measured=1.0, predicted=1.0)]     # none: an empty panel
    a.loglog([r["measured"] for r in t], [r["predicted"] for r in t], "o")
    lo, hi = min(r["measured"] for r in t) / 2, max(r["measured"] for r in t) * 2
    a.plot([lo, hi], [lo, hi], "k-", lw=0.8)
    a.fill_between([lo, hi], [0.7 * lo, 0.7 * hi], [1.3 * lo, 1.3 * hi], alpha=0.15)
    a.set(xlabel="measured s", ylabel="predicted s", title="time (±30 % band)")
    for r in result["target"]:
        b.loglog(r["target"], r["measured"], "o")
    b.plot([0.008, 0.06], [0.008, 0.06], "k-", lw=0.8)
    b.fill_between([0.008, 0.06], [0.004, 0.03], [0.0104, 0.078], alpha=0.15)
    b.set(xlabel="target RMSE", ylabel="measured RMSE", title="target error (0.5-1.3 E)")
    # The targets themselves as the ticks: log minor labels of 2-6e-2 ran into each other.
    b.set_xticks(TARGETS, [f"{e:g}" for e in TARGETS])
    b.xaxis.set_minor_formatter(NullFormatter())
    e = [r for r in result["estimate"] if r["estimated"] is not None]
    c.loglog([r["measured"] for r in e], [r["estimated"] for r in e], "o")
    lo, hi = min(r["measured"] for r in e) / 2, max(r["measured"] for r in e) * 2
    c.plot([lo, hi], [lo, hi], "k-", lw=0.8)
    c.fill_between([lo, hi], [0.7 * lo, 0.7 * hi], [1.3 * lo, 1.3 * hi], alpha=0.15)
    c.set(xlabel="measured RMSE", ylabel="estimated_rmse", title="error estimate (±30 %)")
    save_figure(fig, path)


def spread(rows) -> str:
    ratios = [r["ratio"] for r in rows]
    return f"from {min(ratios):.2f} to {max(ratios):.2f}" if ratios else "not measured"


def share(rows, ok) -> str:
    return f"{sum(1 for r in rows if ok(r))}/{len(rows)}"


MISSES = (
    "Runs of this on 2026-12-25 put the time within ±30 % on 11, 10, 9 and 10 of 12 "
    "renders; this one is the last. The misses move from run to run: the glass stack at "
    "1920x1080 (1.89, then 1.03 in the next run: its pilot had run in a slow spell of the "
    "shared machine; 1.37 in the third), the terrain at 1920x1080 (1.32 here, 0.94 "
    "before), the tessellated spheres at 960x540 (0.55 in the third), and most often "
    "the three analytic spheres at 480x270 (0.61-0.68), a render well under a second: its "
    "chunks of 65,536 camera samples touch memory that the pilot's small bands never did, "
    "and on these virtual machines a fresh page costs 2-17 us (the first render of a "
    "process took 147k page faults at 1920x1080, the next 20k). The pilot's bands keep "
    "their freed memory for each other (core/integrator/allocator.py held), a one-sample "
    "adaptive render is piloted at one sample, so that it refines the pixels the render "
    "will, and past a budget's share of the pilot a batch is priced at a typical 70 us. "
    "The third run priced batches at the typical 70 us wherever the render's own batches "
    "were few, and the 2 s budgets planned a third to a half of the samples (3 on the "
    "glass stack, against 11 before and 8 here); a batch's cost is timed again wherever it "
    "moves the price of a ray in the pilot's short rows (core/integrator/pilot.py "
    "batches_matter). A refinement pass still running when a budget ends is now stopped "
    "and left out (core/integrator/target.py), so a wall time over the budget can come "
    "only from the first pass. Budgets of 0.5 s at 240x135 are mostly pilot: this run "
    "refused two as shorter than one sample after their pilots (the glass stack's took "
    "0.38 s, the terrain's 0.53 s with its BVH), and the two it rendered had time for "
    "few samples (RMSE 1.45x and 2.5x the best sweep point's).")


def report_lines(result: dict, image: str) -> list[str]:
    t, g, e = result["time"], result["target"], result["estimate"]
    refused = [r for r in result["budget"] if "refused" in r]
    b = [r for r in result["budget"] if "refused" not in r]
    all_e = e
    e = [r for r in e if r["estimated"] is not None]
    lines = [
        "## Render to a target (bench/accuracy/prediction.py)", "",
        f"Measured {result['date']} on this 2-core machine (shared with other work while it "
        f"ran{', ' + result['load'] if result.get('load') else ''}), costs: "
        f"{result['costs']}. `core.predict` traces a pilot of a few bands of the frame's "
        "rows, each a batch of the kind a render traces, and times in it what a batch costs "
        "besides its rays and what the threads give (core/integrator/pilot.py); targets "
        "pick the samples from it and refine in passes (core/integrator/target.py).", "",
        f"![predicted against measured]({image})", "",
        f"- **Time** within ±30 %: {share(t, lambda r: 0.7 <= r['ratio'] <= 1.3)} renders; "
        f"predicted/measured {spread(t)}.",
        f"- **Target error** reached within 0.5–1.3 E: "
        f"{share(g, lambda r: 0.5 <= r['ratio'] <= 1.3)}; measured/E {spread(g)}.",
        f"- **Time budget** kept (wall ≤ 1.15 S): {share(b, lambda r: r['wall'] <= 1.15 * r['budget'])}; "
        f"RMSE within 1.3x of the best sweep point in the budget: "
        f"{share([r for r in b if r['best_in_budget']], lambda r: r['measured'] <= 1.3 * r['best_in_budget'])}"
        f"; refused as shorter than one sample: {len(refused)}.",
        f"- **estimated_rmse** within ±30 % of the measured RMSE: "
        f"{share(e, lambda r: 0.7 <= r['estimated'] / r['measured'] <= 1.3)} renders"
        f"{estimate_note(result, all_e)}.", "", MISSES, "",
        "| scene | size | predicted s | measured s | ratio |", "|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['size']} | {r['predicted']:.2f} | {r['measured']:.2f} | "
              f"{r['ratio']:.2f} |" for r in t]
    lines += ["", "| scene | target E | samples | measured RMSE | measured / E |",
              "|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['target']} | {r['samples']} | {r['measured']:.4f} | "
              f"{r['ratio']:.2f} |" for r in g]
    lines += estimate_table(all_e)
    lines += ["", "| scene | budget s | wall s | samples | RMSE | best in budget |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['budget']} | {r['wall']:.2f} | {r['samples']} | "
              f"{r['measured']:.4f} | {r['best_in_budget'] if r['best_in_budget'] is None else round(r['best_in_budget'], 4)} |"
              for r in b]
    return lines


def estimate_note(result: dict, rows: list[dict]) -> str:
    """When the estimate rows were rerun alone, and what the one-sample probes cost."""
    note = ""
    if result.get("estimate_date"):
        note += (f" (rerun {result['estimate_date']} with `--estimate`, "
                 f"{result.get('estimate_load', '')})")
    probed = [r for r in rows if r.get("probe_samples")]
    if probed:
        share_of = sorted({round(r["probe_samples"] / r["pixels"], 3) for r in probed})
        shares = " to ".join(f"{x:g}" for x in (share_of[0], share_of[-1])[:len(share_of)])
        note += (f"; a one-sample render's estimate comes from error probes, {shares} more "
                 "camera samples a pixel, kept out of the picture "
                 "(core/integrator/error_probes.py)")
    return note


def estimate_table(rows: list[dict]) -> list[str]:
    lines = ["", "| scene | samples | measured RMSE | estimated_rmse | estimated / measured |",
             "|---|---|---|---|---|"]
    for r in rows:
        est = r["estimated"]
        lines.append(f"| {r['scene']} | {r['samples']} | {r['measured']:.4f} | "
                     + ("none | – |" if est is None else
                        f"{est:.4f} | {est / r['measured']:.2f} |"))
    return lines


def rerun_estimates(q: dict, docs: Path) -> dict:
    """The result of the last full run with part 4 measured again."""
    path = docs / "prediction.json"
    result = (json.loads(path.read_text()) if path.exists() else
              {"date": date.today().isoformat(), "costs": load_calibration().source,
               "time": [], "target": [], "budget": []})
    before = os.getloadavg()[0]
    result["estimate"] = estimate_rows(q.get("scenes", SCENES), q.get("target_size", TARGET_SIZE),
                                       q.get("sweep", SWEEP),
                                       q.get("reference", REFERENCE_SAMPLES))
    result["estimate_date"] = date.today().isoformat()
    result["estimate_load"] = (f"load average {before:.1f} before, "
                               f"{os.getloadavg()[0]:.1f} after")
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--estimate", action="store_true", help="part 4 alone (module docstring)")
    ap.add_argument("--report", action="store_true",
                    help="rewrite the docs from docs/prediction.json, tracing nothing")
    args = ap.parse_args()
    q = QUICK if args.quick else {}
    docs = ROOT / ("out/prediction-quick" if args.quick else "docs")
    (docs / "images").mkdir(parents=True, exist_ok=True)
    if args.report:
        result = json.loads((docs / "prediction.json").read_text())
        update_section(docs / "accuracy.md", "prediction",
                       report_lines(result, "images/prediction.png"), title="# Accuracy")
        return
    core.render(load("three_spheres", 32, 18)[0])          # kernels loaded before any timing
    if args.estimate:
        result = rerun_estimates(q, docs)
    else:
        result = full_run(q)
    (docs / "prediction.json").write_text(json.dumps(result, indent=1) + "\n")
    plot(result, docs / "images" / "prediction.png")
    update_section(docs / "accuracy.md", "prediction",
                   report_lines(result, "images/prediction.png"), title="# Accuracy")
    print("\n".join(report_lines(result, "images/prediction.png")))


def full_run(q: dict) -> dict:
    before = os.getloadavg()[0]
    result = {"date": date.today().isoformat(), "costs": load_calibration().source,
              "time": time_rows(q.get("scenes", SCENES), q.get("time_sizes", TIME_SIZES))}
    result["target"], result["budget"], result["estimate"] = target_rows(
        q.get("scenes", SCENES), q.get("target_size", TARGET_SIZE), q.get("sweep", SWEEP),
        q.get("reference", REFERENCE_SAMPLES), q.get("budgets", BUDGETS))
    result["load"] = f"load average {before:.1f} before, {os.getloadavg()[0]:.1f} after"
    return result


if __name__ == "__main__":
    main()
